"""Dask executor: cells as tasks on a distributed cluster (an existing scheduler, or a LocalCluster here).

Each worker process keeps one WorkerState (problems cached, warmed up on its first task). At most one
task per worker thread is in flight, so a task starts about when it is submitted; a cell that runs past
the timeout is recorded as "timeout", its task is cancelled and its worker restarted (best effort: this
needs a nanny, which `dask worker` and LocalCluster have; a worker that cannot be restarted keeps running
the solve to its end).
"""
import logging
import time

from distributed import Client, LocalCluster, WorkerPlugin, wait

from roverbench.bench.executors import limit_threads
from roverbench.bench.worker import dask_task, failure


class DaskExecutor:
    """start() connects (or starts a LocalCluster); run(jobs, warmup) yields (job, result) as tasks
    finish, and None about every `tick` seconds; close() disconnects."""

    def __init__(self, workers, timeout, scheduler=None, tick=0.5):
        self.workers, self.timeout, self.scheduler, self.tick = workers, timeout, scheduler, tick
        self.slots = workers
        self._cluster = self._client = None

    def start(self):
        limit_threads()
        if self.scheduler is None:
            self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                         dashboard_address=None, silence_logs=logging.CRITICAL)
        self._client = Client(self.scheduler or self._cluster)
        self._client.register_plugin(_ImportPlugins(), name="roverbench-imports")

    def close(self):
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    def run(self, jobs, warmup):
        if self._client is None:
            self.start()
        client, warmup = self._client, list(warmup)
        client.wait_for_workers(1)
        pending, running = list(jobs), {}
        while pending or running:
            self.slots = max(1, sum(client.nthreads().values()))
            while pending and len(running) < self.slots:
                job = pending.pop(0)
                future = client.submit(dask_task, job, warmup, pure=False, key=f"cell-{job.key}-{time.time_ns()}")
                running[future] = (job, time.monotonic(), time.time())
            try:
                done = wait(list(running), timeout=self.tick, return_when="FIRST_COMPLETED").done
            except TimeoutError:
                done = ()
            for future in done:
                job, _, started = running.pop(future)
                yield job, _result(future, started)
            now = time.monotonic()
            for future, (job, sent, started) in list(running.items()):
                if now - sent > self.timeout:
                    running.pop(future)
                    _cancel_and_restart(client, future)
                    yield job, failure("timeout", f"exceeded the {self.timeout:g} s cell timeout (dask, best effort)",
                                       wall_time=now - sent, started_at=started)
            yield None


class _ImportPlugins(WorkerPlugin):
    """A Dask worker plugin: import the libraries and discover the solvers when a worker starts
    (restarted ones included), so that no task's deadline pays for it."""

    idempotent = True

    def setup(self, worker):
        from roverbench.bench.worker import WorkerState

        WorkerState().import_all()


def _result(future, started):
    """The task's result, or an "error" result when the task itself failed (e.g. its worker died)."""
    try:
        return future.result()
    except Exception as exc:  # noqa: BLE001 - a lost task is a failed cell, the grid goes on
        return failure("error", f"dask task failed: {type(exc).__name__}: {exc}", started_at=started)


def _cancel_and_restart(client, future):
    """Cancel a task that overran and restart the worker running it, so the solve stops."""
    workers = [w for w, keys in client.processing().items() if future.key in keys]
    future.cancel()
    if workers:
        try:
            client.restart_workers(workers, raise_for_error=False)
        except Exception:  # noqa: BLE001 - best effort, documented
            pass
