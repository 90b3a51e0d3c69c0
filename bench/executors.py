"""Local executor: long-lived worker processes fed one cell at a time over pipes, with hard per-cell timeouts.

The parent sends a cell, waits on every worker's pipe until the nearest deadline, and on a deadline kills
the worker (SIGKILL) and starts a fresh one; a worker that dies mid-cell gets the cell once more, then the
cell is an "error". Workers are spawned (not forked) after the thread variables are set to 1, so numpy and
numba import single-threaded in them; each exits when its parent disappears.
"""
import multiprocessing
import os
import signal
import threading
import time
from collections import deque
from multiprocessing.connection import wait

from bench.worker import THREAD_VARS, WorkerState, failure

STARTUP_LIMIT = 120.0       # s for a worker to import, warm up and calibrate
WARMUP_LIMIT = 10.0         # s at most per warm-up solve
MAX_START_FAILURES = 3


def limit_threads():
    """Set BLAS / OpenMP / numba thread counts to 1 for every process started after this call."""
    for var in THREAD_VARS:
        os.environ[var] = "1"


class LocalExecutor:
    """`run(cells)` yields (cell, result) as cells finish, and None about every `tick` seconds."""

    name = "local"

    def __init__(self, workers, timeout, warmup, tick=0.5):
        self.workers, self.timeout, self.warmup, self.tick = workers, timeout, list(warmup), tick
        self.slots = workers
        self._context = multiprocessing.get_context("spawn")

    def run(self, cells):
        limit_threads()
        pending = deque(cells)
        slots = [self._spawn() for _ in range(self.workers)]
        retried, start_failures = set(), 0
        last_tick = time.monotonic()
        try:
            while pending or any(s.cell is not None for s in slots):
                for slot in slots:
                    if slot.ready and slot.cell is None and pending:
                        slot.dispatch(pending.popleft(), self.timeout)
                now = time.monotonic()
                deadlines = [s.deadline for s in slots]
                wait([s.conn for s in slots], timeout=max(0.0, min([last_tick + self.tick, *deadlines]) - now))
                for i, slot in enumerate(slots):
                    message = slot.poll()
                    if message is None:
                        continue
                    if message == "died":
                        cell, code = slot.cell, slot.process.exitcode
                        slots[i] = self._spawn()
                        if cell is None:
                            start_failures += 1
                            if start_failures > MAX_START_FAILURES * self.workers:
                                raise RuntimeError(f"worker processes keep dying before they start (exit code {code})")
                        elif cell.key in retried:
                            yield cell, failure("error", f"worker process died (exit code {code}) while running the cell",
                                                started_at=slot.started_at, calibration=slot.calibration)
                        else:
                            retried.add(cell.key)
                            pending.appendleft(cell)
                    elif message[0] == "result":
                        cell, result = slot.cell, message[1]
                        slot.cell = None
                        yield cell, result
                now = time.monotonic()
                for i, slot in enumerate(slots):
                    if now >= slot.deadline:
                        cell, elapsed = slot.cell, now - slot.sent
                        slot.kill()
                        slots[i] = self._spawn()
                        if cell is None:
                            start_failures += 1
                        else:
                            yield cell, failure("timeout", f"exceeded the {self.timeout:g} s cell timeout; worker killed",
                                                wall_time=elapsed, started_at=slot.started_at,
                                                calibration=slot.calibration)
                if now - last_tick >= self.tick:
                    last_tick = now
                    yield None
        finally:
            for slot in slots:
                slot.stop()

    def _spawn(self):
        parent, child = self._context.Pipe()
        process = self._context.Process(target=_worker_main, args=(child, self.warmup, min(self.timeout, WARMUP_LIMIT)),
                                        daemon=True, name="roverbench-worker")
        process.start()
        child.close()
        return _Slot(process, parent)


class _Slot:
    """The parent's view of one worker process: its pipe, its current cell and deadline."""

    def __init__(self, process, conn):
        self.process, self.conn = process, conn
        self.ready, self.cell, self.calibration = False, None, float("nan")
        self.sent = self.started_at = 0.0
        self.deadline = time.monotonic() + STARTUP_LIMIT

    def dispatch(self, cell, timeout):
        self.cell, self.sent, self.started_at = cell, time.monotonic(), time.time()
        self.deadline = self.sent + timeout
        self.conn.send(cell)

    def poll(self):
        """The next message, "died" if the worker is gone, or None if nothing arrived."""
        try:
            if not self.conn.poll():
                return None
            message = self.conn.recv()
        except (EOFError, OSError):
            self.kill()
            return "died"
        if message[0] == "ready":
            self.ready, self.calibration, self.deadline = True, message[1], float("inf")
        else:
            self.deadline = float("inf")
        return message

    def kill(self):
        if self.process.is_alive():
            self.process.kill()
        self.process.join(5)
        self.conn.close()

    def stop(self):
        try:
            self.conn.send(None)
        except (OSError, ValueError):
            pass
        self.process.join(2)
        self.kill()


def _worker_main(conn, warmup, warmup_limit):
    """Worker loop: warm up, report ready (with the calibration time), then run cells until told to stop."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _exit_with_parent()
    state = WorkerState()
    state.warm_up(warmup, limit=warmup_limit)
    conn.send(("ready", state.calibration))
    while True:
        try:
            cell = conn.recv()
        except EOFError:
            return
        if cell is None:
            return
        conn.send(("result", state.run(cell)))


def _exit_with_parent():
    """A daemon thread that ends this process when its parent is gone (e.g. the parent was SIGKILLed)."""
    parent = os.getppid()

    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(3)
    threading.Thread(target=watch, daemon=True).start()
