"""Local executor: long-lived worker processes fed one cell at a time over pipes, with hard per-cell timeouts.

Each worker first checks its environment fingerprint against the client's (one that differs ends the run:
the code changed under it), warms up and reports ready. The parent sends a cell, waits on every worker's
pipe until the nearest deadline, and on a deadline kills the worker (SIGKILL) and starts a fresh one; a
worker that ran out of its memory limit is replaced too; a worker that dies mid-cell gets the cell once
more, then the cell is an "error" (or, killed by SIGKILL from outside both times, an environment failure,
not stored). Workers are forked from a forkserver, a clean process started (with the thread variables set to
1, so numpy and numba are single-threaded) as early as possible, which imports the worker's libraries, loads
the kernels and times the calibration kernel once (bench/execution/preload.py): a worker, first or replacement, starts
warm in milliseconds. Each worker takes the client's sys.path and environment from its first message, and
exits when the client disappears.
"""
import json
import multiprocessing
import multiprocessing.forkserver
import os
import signal
import sys
import threading
import time
from collections import deque
from multiprocessing.connection import wait

from roverbench.bench.execution import fingerprint, memory
from roverbench.bench.execution.jobs import Retries, lost, take
from roverbench.bench.execution.worker import THREAD_VARS, worker_state

STARTUP_LIMIT = 120.0       # s for a worker to import, warm up and calibrate
WARMUP_LIMIT = 30.0         # s at most per warm-up solve: a cold numba cache compiles there, slowly on a loaded machine
MAX_START_FAILURES = 3      # per worker slot, before the run gives up
STOP_GRACE = 2.0            # s for the idle workers to exit on request, together, before they are killed
PRELOAD = "roverbench.bench.execution.preload"
PRELOAD_PATH = "ROVERBENCH_PRELOAD_PATH"    # the client's sys.path for the preload (execution/preload.py reads it)


class ExecutorError(ValueError):
    """The executor cannot run the grid: an unreachable scheduler, or workers whose environment differs."""


def limit_threads():
    """Set BLAS / OpenMP / numba thread counts to 1 for every process started after this call."""
    for var in THREAD_VARS:
        os.environ[var] = "1"


def start_forkserver():
    """Start the process the local workers are forked from, warming in the background (returns at once; does
    nothing when it runs already)."""
    limit_threads()
    multiprocessing.set_forkserver_preload([PRELOAD])
    os.environ[PRELOAD_PATH] = json.dumps(sys.path)
    try:
        multiprocessing.forkserver.ensure_running()
    finally:
        del os.environ[PRELOAD_PATH]


class LocalExecutor:
    """start() starts the forkserver; run(jobs, warmup, environment) forks the workers and yields (job, result)
    as jobs finish, and None about every `tick` seconds; close() stops the workers. `memory` is each cell's
    limit in bytes (None: the machine's default share)."""

    def __init__(self, workers, timeout, memory=None, tick=0.5):
        self.workers, self.timeout, self.memory, self.tick = workers, timeout, memory, tick
        self.slots = workers
        self._context = multiprocessing.get_context("forkserver")
        self._workers, self._hello = [], None
        self._pending, self._retries, self._start_failures = deque(), Retries(), 0

    def start(self):
        start_forkserver()

    def hello(self, fingerprint, warmup):
        """A worker's first message: the client's fingerprint, the warm-up cells, the memory limit, and the
        client's sys.path and environment, which a forked worker adopts."""
        return {"fingerprint": fingerprint, "warmup": list(warmup), "memory": self.memory, "path": list(sys.path),
                "environ": dict(os.environ)}

    def close(self):
        """Stop the workers together: ask every idle one to exit, give them STOP_GRACE s in all, kill the rest."""
        asked = [slot.ask_to_stop() for slot in self._workers]
        deadline = time.monotonic() + STOP_GRACE
        for slot, waiting in zip(self._workers, asked):
            if waiting:
                slot.process.join(max(0.0, deadline - time.monotonic()))
            slot.kill()
        self._workers = []

    def run(self, jobs, warmup, environment):
        self.start()
        self._hello = self.hello(environment.fingerprint, warmup)
        self._workers = [self._spawn() for _ in range(self.workers)]
        self._pending, self._retries, self._start_failures = deque(jobs), Retries(), 0
        slots, last_tick = self._workers, time.monotonic()
        while self._pending or _in_flight(slots):
            for slot in slots:
                if slot.ready and slot.job is None and (job := take(self._pending, _in_flight(slots))) is not None:
                    slot.dispatch(job, self.timeout)
            timeout = min([last_tick + self.tick, *(s.deadline for s in slots)]) - time.monotonic()
            wait([s.conn for s in slots], timeout=max(0.0, timeout))
            for i, slot in enumerate(slots):
                message = slot.poll()
                if message == "died":
                    yield from self._died(i)
                elif message is not None and message[0] == "refused":
                    raise ExecutorError(f"a worker's environment differs from this process's: "
                                        f"{environment.mismatch(message[1])}")
                elif message is not None and message[0] == "result":
                    yield self._finished(i, message[1])
            for i, slot in enumerate(slots):      # the clock read per slot: handling a yielded row takes time
                if (now := time.monotonic()) >= slot.deadline:
                    yield from self._overran(i, now)
            if (now := time.monotonic()) - last_tick >= self.tick:
                last_tick = now
                yield None

    def _died(self, i):
        """A worker's process is gone: replace it; its job runs once more, then is an error row (killed by
        SIGKILL from outside both times, an environment failure: not stored)."""
        slot = self._workers[i]
        job, code = slot.job, slot.process.exitcode
        if job is None:
            self._start_failed(f"died (exit code {code})")
        self._workers[i] = self._spawn()
        if job is None:
            return
        if self._retries.again(job):
            self._pending.appendleft(job)
        elif code == -signal.SIGKILL:
            yield job, lost(job, "error", "worker process killed by SIGKILL from outside twice while running "
                            "the cell (the OOM killer or an operator)", environment=True)
        else:
            yield job, lost(job, "error", f"worker process died (exit code {code}) while running the cell",
                            started_at=slot.started_at, calibration=slot.calibration)

    def _finished(self, i, result):
        """A job's result: the worker gets its next job before the row is made (or is replaced, when the
        job ran out of its memory limit)."""
        slot = self._workers[i]
        job, slot.job = slot.job, None
        if result.replace_worker:
            slot.kill()
            self._workers[i] = self._spawn()
        elif (after := take(self._pending, _in_flight(self._workers))) is not None:
            slot.dispatch(after, self.timeout)
        return job, result

    def _overran(self, i, now):
        """A deadline passed: a busy worker timed out its job (a timeout row), a starting one its start-up."""
        slot = self._workers[i]
        job = slot.job
        slot.kill()
        if job is None:
            self._start_failed(f"overran the {STARTUP_LIMIT:g} s start-up")
        self._workers[i] = self._spawn()
        if job is not None:
            yield job, lost(job, "timeout", f"exceeded the {self.timeout:g} s cell timeout; worker killed",
                            wall_time=now - slot.sent, started_at=slot.started_at, calibration=slot.calibration)

    def _start_failed(self, what):
        """A worker failed before it was ready: the next workers start cold (no warm-up solves, which may be
        what kills them: the cells then record the failure); give up only when even cold workers keep failing."""
        self._start_failures += 1
        if self._hello["warmup"]:
            print(f"roverbench: a worker {what} while warming up; starting workers without warm-up", file=sys.stderr)
            self._hello = {**self._hello, "warmup": []}
        if self._start_failures > MAX_START_FAILURES * self.workers:
            raise RuntimeError(f"worker processes keep failing before they start (last: {what})")

    def _spawn(self):
        parent, child = self._context.Pipe()
        process = self._context.Process(target=_worker_main, args=(child, min(self.timeout, WARMUP_LIMIT)),
                                        daemon=True, name="roverbench-worker")
        try:
            process.start()
        except (EOFError, OSError) as exc:     # the forkserver died (its preload crashed): spawn from now on
            if self._context.get_start_method() != "forkserver":
                raise
            print(f"roverbench: the forkserver failed ({type(exc).__name__}: {exc}); spawning workers instead",
                  file=sys.stderr)
            self._context = multiprocessing.get_context("spawn")
            parent.close()
            child.close()
            return self._spawn()
        child.close()
        slot = _Slot(process, parent)
        if self._hello is not None:
            slot.send(self._hello)
        return slot


class _Slot:
    """The parent's view of one worker process: its pipe, its current job and deadline."""

    def __init__(self, process, conn):
        self.process, self.conn = process, conn
        self.ready, self.job, self.calibration = False, None, float("nan")
        self.sent = self.started_at = 0.0
        self.deadline = time.monotonic() + STARTUP_LIMIT

    def send(self, message):
        self.conn.send(message)

    def dispatch(self, job, timeout):
        self.job, self.sent, self.started_at = job, time.monotonic(), time.time()
        self.deadline = self.sent + timeout
        self.conn.send(job)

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
            self.ready, self.calibration = True, message[1]
        self.deadline = float("inf")
        return message

    def kill(self):
        if self.process.is_alive():
            self.process.kill()
        self.process.join(5)
        self.conn.close()

    def ask_to_stop(self):
        """Tell an idle worker to exit: True when told (a busy or starting one is to be killed)."""
        if self.ready and self.job is None:
            try:
                self.conn.send(None)
                return True
            except (OSError, ValueError):
                pass
        return False


def _in_flight(slots):
    """The jobs the workers are running."""
    return [slot.job for slot in slots if slot.job is not None]


def _worker_main(conn, warmup_limit):
    """Worker loop: receive the client's fingerprint, warm-up cells, memory limit, sys.path and environment;
    adopt the path and environment, discover the plugins; refuse (sending its own fingerprint) if the
    environment differs, else warm up, report ready (with the calibration time), then run jobs until told to
    stop."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _release_forkserver()
    _exit_with_parent()
    state = worker_state()
    try:
        hello = conn.recv()
        if hello is None:
            return
        state.adopt(hello["path"], hello["environ"])
        state.import_all()
        actual = fingerprint.compute()
        if actual != hello["fingerprint"]:
            conn.send(("refused", actual))
            return
        state.memory = memory.resolve(hello["memory"])
        state.warm_up(hello["warmup"], limit=warmup_limit)
        conn.send(("ready", state.calibration))
        while (job := conn.recv()) is not None:
            conn.send(("result", state.run(job)))
    except (EOFError, BrokenPipeError):
        return


def _release_forkserver():
    """Close this worker's copy of the client's "alive" pipe, which Python 3.11 hands every forked process:
    the forkserver exits when the client dies only once no process holds it (its workers then exit too)."""
    alive = getattr(getattr(multiprocessing.forkserver, "_forkserver", None), "_forkserver_alive_fd", None)
    if alive is not None:
        try:
            os.close(alive)
        except OSError:
            pass
        multiprocessing.forkserver._forkserver._forkserver_alive_fd = None


def _exit_with_parent():
    """A daemon thread that ends this process when its parent (the forkserver, which exits with the client) is
    gone, e.g. the client was SIGKILLed."""
    parent = os.getppid()

    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(3)
    threading.Thread(target=watch, daemon=True).start()
