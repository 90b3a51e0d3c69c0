"""Dask executor: cells as tasks pinned to checked workers of a cluster (an existing scheduler, or a LocalCluster
listening on 127.0.0.1 only).

The client builds each terrain once and sends it to every worker (scattered), so that no worker builds one.

A worker that joins (restarted ones included) first runs a check task: its environment fingerprint, which the
client compares with its own; a worker that differs is refused (one line on stderr) and gets no cell. A checked
worker gets one cell at a time whatever its threads (pinned to one, said once on stderr): concurrent cells in one
interpreter would share its lock and time each other. A cell task warms up its solver, logs a start event and runs the
cell; the cell's deadline is `timeout` after the client receives that event. At its deadline a cell is
recorded as "timeout" at once, and its worker is restarted by its nanny (which starts a fresh one) in a
background thread, so the loop never waits; a worker past its memory limit is replaced the same way.
"""
import collections
import contextlib
import logging
import os
import sys
import threading
import time
from collections import deque
from dataclasses import dataclass, field

import dask
from distributed import Client, LocalCluster, wait
from distributed.client import FuturesCancelledError

from roverbench.bench.execution.jobs import Retries, lost, take
from roverbench.bench.execution.local import STARTUP_LIMIT, WARMUP_LIMIT, ExecutorError, limit_threads
from roverbench.bench.execution.worker import START_TOPIC, dask_cell, dask_check
from roverbench.bench.grid.recipe import rebuild
from roverbench.problems.memory import TERRAIN_BYTES_PER_NODE

WARMUP_SLACK = 1.0          # s beyond the warm-up limit before a cell that never started is sent again, cold
MEMBERSHIP_EVERY = 0.2      # s between polls of the scheduler's worker list
SCATTER_BATCH_BYTES = 256 * 2**20   # terrains built and sent per scatter call (the client holds a batch at once)
STATES = ("ready", "checking", "replacing", "refused")     # a worker's states, in the progress line's order
KEEP_NANNIES = {"distributed.deploy.lost-worker-timeout": "3650 days"}  # a LocalCluster otherwise closes a nanny
                                            # whose worker is restarting 15 s after an earlier restart


@dataclass
class _Worker:
    """The client's view of one Dask worker."""
    address: str
    threads: int
    state: str = "checking"         # one of STATES
    check: object = None            # the check task's future
    since: float = field(default_factory=time.monotonic)
    nanny: str | None = None
    why: str = ""                   # why it was refused
    killer: object = None           # the thread replacing it
    holds: set = field(default_factory=set)     # recipes whose terrain a task of it carried (its state keeps them)


@dataclass
class _Task:
    job: object
    worker: _Worker
    sent: float             # monotonic, for the warm-up deadline
    sent_at: float          # wall clock, the row's started_at
    warm_up: bool           # sent with a warm-up solve


class DaskExecutor:
    """start() connects to `scheduler`, or starts the cluster of a `recipe` (bench/execution/recipes.py), or a
    LocalCluster; run(jobs, warmup, environment) yields (job, result) as tasks finish, and None about every
    `tick` seconds; close() disconnects (and ends a cluster it started)."""

    def __init__(self, workers, timeout, scheduler=None, connect_timeout=10.0, memory=None, tick=0.5, recipe=None):
        self.workers, self.timeout, self.scheduler, self.tick = workers, timeout, scheduler, tick
        self.connect_timeout, self.memory, self.recipe = connect_timeout, memory, recipe
        self.startup_limit = recipe.startup_limit if recipe is not None else STARTUP_LIMIT
        self.slots = workers
        self._cluster = self._client = None
        self._workers, self._starts, self._killers = {}, {}, []
        self._pending, self._running, self._retries, self._cold, self._warm = deque(), {}, Retries(), set(), {}
        self._ever_ready, self._shipped = False, False
        self._terrains = {}             # recipe -> its terrain, built here once and scattered (a Future)
        self._config = contextlib.ExitStack()

    def start(self):
        limit_threads()
        if self.recipe is not None:
            from roverbench.bench.execution import recipes

            self._cluster = recipes.start(self.recipe)
        elif self.scheduler is None:
            self._config.enter_context(dask.config.set(KEEP_NANNIES))
            self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                         host="127.0.0.1", dashboard_address=None, memory_limit=0,
                                         silence_logs=logging.CRITICAL)
        address = self.scheduler or self._cluster.scheduler_address
        try:
            self._client = Client(address, timeout=self.connect_timeout)
        except (OSError, TimeoutError) as exc:
            self.close()
            raise ExecutorError(f"cannot reach the Dask scheduler {address} within {self.connect_timeout:g} s "
                                f"({str(exc).splitlines()[0]})") from None
        self._client.subscribe_topic(START_TOPIC, self._started)

    def close(self):
        for thread in self._killers:
            thread.join(10)
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None
        self._config.close()

    def workers_state(self):
        """The cluster's workers by state, for the progress line: 'workers 3 ready, 1 replacing'."""
        counts = collections.Counter(worker.state for worker in self._workers.values())
        states = [f"{counts[state]} {state}" for state in STATES if counts[state]]
        return "workers " + (", ".join(states) if states else "none yet")

    def _started(self, event):
        """Event handler (the client's loop thread): a cell task finished its warm-up."""
        self._starts[event[1]] = time.monotonic()

    def run(self, jobs, warmup, environment):
        if self._client is None:
            self.start()
        self._warm = {w.warm_up_as: w for w in warmup}
        self._pending, self._running, self._retries, self._cold = deque(jobs), {}, Retries(), set()
        self._shipped = False
        self.slots = 1
        last_tick = last_poll = time.monotonic() - self.tick
        none_since = time.monotonic()
        while self._pending or self._running:
            now = time.monotonic()
            if now - last_poll >= MEMBERSHIP_EVERY:
                last_poll = now
                yield from self._membership(environment, warmup)
            self._checked(environment, warmup)
            none_since = self._give_up_when_none(none_since)
            self._submit()
            self._wait(self._running, last_tick)
            yield from self._collect()
            yield from self._expire()
            if time.monotonic() - last_tick >= self.tick:
                last_tick = time.monotonic()
                yield None

    def _submit(self):
        """Give each ready worker jobs up to its threads; a job's warm-up goes with it unless its kind runs
        cold (a warm-up of it overran). Once a worker is ready, every pending job's terrain is sent first: sent
        beside a running solve, a terrain slowed it (and before any worker joins, a scatter would wait)."""
        if not self._shipped and any(worker.state == "ready" for worker in self._workers.values()):
            self._scattered(self._pending)
            self._shipped = True
        for worker in self._workers.values():
            used = len(_tasks_of(worker, self._running))
            while (worker.state == "ready" and used < worker.threads
                   and (job := take(self._pending, [t.job for t in self._running.values()])) is not None):
                start = None if job.warm_up_as in self._cold else self._warm.get(job.warm_up_as)
                terrains = [(recipe, t) for recipe, t in self._scattered([job]) if recipe not in worker.holds]
                future = self._client.submit(dask_cell, job, start, terrains, pure=False, workers=[worker.address],
                                             allow_other_workers=False, key=f"cell-{job.key}-{time.time_ns()}")
                worker.holds.update(recipe for recipe, _ in terrains)   # later tasks carry no dependency on it
                self._running[future] = _Task(job, worker, time.monotonic(), time.time(), start is not None)
                used += 1

    def _scattered(self, jobs):
        """(recipe, terrain Future) of the jobs' terrains: each built here once and sent to every worker, so that
        no worker builds it and a DEM file only this machine can read still reaches the cluster. Sent to all at
        once (a worker joining later copies it from another): a copy fetched from a busy worker would wait on
        that worker's solve. Each worker holds every terrain of the grid, as one that had built them would.
        Sent SCATTER_BATCH_BYTES at a time: one scatter per terrain cost ~0.1 s each (a fifth of a 1 300-cell
        run of 10 ms terrains), one per batch 0.1-0.2 s for 50 of them."""
        wanted = {job.recipe: job.n for job in jobs if getattr(job, "recipe", None) is not None}
        batch, size = {}, 0
        for recipe, n in wanted.items():
            if recipe in self._terrains and not self._lost(recipe):
                continue
            try:
                batch[recipe] = rebuild(recipe, n, {})
            except Exception:  # the worker builds it again, and its error becomes the job's row
                self._terrains[recipe] = None
                continue
            size += batch[recipe].terrain.z.size * TERRAIN_BYTES_PER_NODE
            if size >= SCATTER_BATCH_BYTES:
                self._scatter(batch)
                batch, size = {}, 0
        self._scatter(batch)
        return [(recipe, self._terrains[recipe]) for recipe in wanted if self._terrains[recipe] is not None]

    def _scatter(self, built):
        """Send the built terrains ({recipe: problem}) to every worker in one call; None for each on failure."""
        if not built:
            return
        try:
            futures = self._client.scatter(list(built.values()), hash=False, broadcast=True)
        except Exception:  # the workers build them, as above
            futures = [None] * len(built)
        self._terrains.update(zip(built, futures))

    def _lost(self, recipe):
        """The recipe's scattered terrain is gone from the cluster (every worker holding it was lost)."""
        terrain = self._terrains.get(recipe)
        return terrain is not None and terrain.status != "finished"

    def _collect(self):
        """The finished tasks' results (a worker past its memory limit is replaced); a task that failed because
        its terrain was lost with a worker is sent again (with the terrain scattered again)."""
        for future in [f for f in self._running if f.done()]:
            if future not in self._running:             # sent again: its worker was replaced meanwhile
                continue
            task = self._running.pop(future)
            if future.status in ("error", "cancelled") and self._lost(getattr(task.job, "recipe", None)):
                self._pending.appendleft(task.job)
                continue
            result = _result(future, task)
            self._starts.pop(future.key, None)
            if result.replace_worker:
                self._replace(task.worker)
            yield task.job, result

    def _expire(self):
        """Tasks past their deadline: a started cell is a timeout row, one that never started (its warm-up
        overran) is sent again; their workers are replaced. The clock is read per task: the client's handling
        of a yielded row takes time (its first lost row loads the kernels), and a deadline passes meanwhile."""
        for future, task in list(self._running.items()):
            if future not in self._running:
                continue
            now = time.monotonic()
            started = self._starts.get(future.key)      # None: still warming up
            deadline = (task.sent + min(self.timeout, WARMUP_LIMIT) + WARMUP_SLACK if started is None
                        else started + self.timeout)
            if now < deadline:
                continue
            self._drop(future)
            self._replace(task.worker)
            if started is not None:
                yield task.job, lost(task.job, "timeout", f"exceeded the {self.timeout:g} s cell timeout; Dask "
                                     f"worker {task.worker.address} replaced", wall_time=now - started,
                                     started_at=task.sent_at)
                continue
            if task.warm_up:
                print(f"roverbench: a warm-up overran on Dask worker {task.worker.address} ({task.job.key});"
                      f" worker replaced, the cells of its solver run without warm-up", file=sys.stderr)
            yield from self._again(task, f"the cell never started on Dask worker {task.worker.address} (twice)")

    def _wait(self, running, last_tick):
        """Block until a task or check finishes, the nearest known deadline, or the next tick."""
        deadlines = [last_tick + self.tick]
        deadlines += [self._starts[f.key] + self.timeout for f in running if f.key in self._starts]
        timeout = max(0.0, min(deadlines) - time.monotonic())
        futures = [*running, *(w.check for w in self._workers.values() if w.state == "checking")]
        if not futures:
            time.sleep(min(timeout, MEMBERSHIP_EVERY))
            return
        try:
            wait(futures, timeout=timeout, return_when="FIRST_COMPLETED")
        except (TimeoutError, FuturesCancelledError):      # a cancelled one is done: collected next
            pass

    def _membership(self, environment, warmup):
        """Check workers that joined; for workers that left, yield or resend the cells they were running. A
        replaced worker is forgotten once its restart returns (if its address stays, it is checked as a new one)."""
        for address in [a for a, w in self._workers.items() if w.killer is not None and not w.killer.is_alive()]:
            del self._workers[address]
        present = self._client.nthreads()
        for address, threads in present.items():
            if address not in self._workers:
                if threads > 1:
                    print(f"roverbench: Dask worker {address} has {threads} threads: it runs one cell at a time (a "
                          "cell is timed single-threaded, and threads of one process share its interpreter); for "
                          "more cells at once start more worker processes with --nthreads 1", file=sys.stderr)
                self._workers[address] = _Worker(address, 1)
                self._check(self._workers[address], environment, warmup)
        for address in [a for a in self._workers if a not in present]:
            worker = self._workers.pop(address)
            if worker.state == "checking":
                worker.check.cancel()
            for future, task in _tasks_of(worker, self._running):
                if self._drop(future) is not None:
                    task.warm_up = False                    # it had started the cell: its warm-up is not to blame
                yield from self._again(task, f"Dask worker {address} died while running the cell (twice)")
        self.slots = max(self.slots, sum(w.threads for w in self._workers.values() if w.state == "ready"))

    def _check(self, worker, environment, warmup):
        """Send a worker its check task, with the warm-up cells' terrains."""
        worker.check = self._client.submit(dask_check, environment.fingerprint, list(warmup), self.memory,
                                           self._scattered(warmup), pure=False, workers=[worker.address],
                                           allow_other_workers=False, key=f"check-{worker.address}-{time.time_ns()}")

    def _checked(self, environment, warmup):
        """Turn finished check tasks into ready or refused workers; a check that failed for want of a terrain lost
        with the other workers is sent again."""
        for worker in self._workers.values():
            if worker.state != "checking":
                continue
            if worker.check.status in ("error", "cancelled") and any(self._lost(w.recipe) for w in warmup):
                self._check(worker, environment, warmup)
                continue
            if not worker.check.done():
                if time.monotonic() - worker.since > STARTUP_LIMIT:
                    self._refuse(worker, f"no answer to the environment check within {STARTUP_LIMIT:g} s")
                continue
            try:
                answer = worker.check.result()
            except Exception as exc:  # e.g. roverbench cannot be imported on the worker
                self._refuse(worker, f"the environment check failed ({type(exc).__name__}: {exc})")
                continue
            mismatch = environment.mismatch(answer["fingerprint"])
            if mismatch:
                self._refuse(worker, mismatch)
                continue
            worker.state, worker.nanny, self._ever_ready = "ready", answer["nanny"], True

    def _refuse(self, worker, why):
        worker.state, worker.why = "refused", why
        print(f"roverbench: refused Dask worker {worker.address}: {why}", file=sys.stderr)

    def _give_up_when_none(self, none_since):
        """Raise when every worker is refused before any was accepted, or when no usable worker has existed for
        the startup limit (replaced workers take a few seconds to come back; a recipe's jobs may queue)."""
        refused = [w for w in self._workers.values() if w.state == "refused"]
        if len(refused) < len(self._workers):
            return time.monotonic()
        if refused and not self._ever_ready:
            raise ExecutorError(f"every Dask worker was refused; {refused[0].address}: {refused[0].why}")
        if time.monotonic() - none_since > self.startup_limit:
            raise ExecutorError(f"no usable Dask worker for {self.startup_limit:g} s ({len(refused)} refused)")
        return none_since

    def _replace(self, worker):
        """Restart a worker in a background thread (the fresh one is checked when it joins); the other cells it
        was running are sent again."""
        if worker.state == "replacing":
            return
        worker.state = "replacing"
        for future, task in _tasks_of(worker, self._running):
            self._drop(future)
            self._pending.appendleft(task.job)
        worker.killer = threading.Thread(target=_kill, args=(self._client, worker), daemon=True,
                                         name=f"roverbench-replace-{worker.address}")
        worker.killer.start()
        self._killers = [t for t in self._killers if t.is_alive()] + [worker.killer]

    def _again(self, task, message):
        """A cell lost with its worker: sent again without warm-up if the warm-up may be to blame, else by the
        retry policy (once more, then an error row)."""
        if task.warm_up:
            self._cold.add(task.job.warm_up_as)
            self._pending.appendleft(task.job)
        elif self._retries.again(task.job):
            self._pending.appendleft(task.job)
        else:
            yield task.job, lost(task.job, "error", message, started_at=task.sent_at)

    def _drop(self, future):
        """Forget a task that will not be collected (cancelled on the cluster); its start time, or None."""
        self._running.pop(future)
        future.cancel()
        return self._starts.pop(future.key, None)


def _tasks_of(worker, running):
    """(future, task) of the tasks running on a worker."""
    return [(f, t) for f, t in running.items() if t.worker is worker]


def _kill(client, worker):
    """Restart a worker through its nanny (which kills it after a short grace and starts a fresh one, safely
    even while it is still starting); a worker without a nanny is ended."""
    try:
        if worker.nanny is not None:
            client.restart_workers([worker.address], raise_for_error=False)
        else:
            client.run(os._exit, 1, workers=[worker.address], on_error="return")
    except Exception:  # the worker may be gone already; membership notices either way
        pass


def _result(future, task):
    """The task's result; a task that failed in Dask itself is the environment's failure, not stored."""
    try:
        return future.result()
    except Exception as exc:  # a lost task is not the solver's failure
        return lost(task.job, "error", f"dask task failed: {type(exc).__name__}: {exc}", started_at=task.sent_at,
                    environment=True)
