"""The executor protocol: what every job declares, the result an executor makes for a job it lost (a timeout, a
dead worker), which job runs next, and the one retry policy of both executors."""
from typing import ClassVar, Protocol


class Job(Protocol):
    """A unit of work an executor runs on a worker: a grid cell, a reference, the gradient-cost measurement."""
    kind: ClassVar[str]             # the worker's and the client's handler of it: "cell", "reference", "grad-cost"
    alone: ClassVar[bool]           # runs only while no other job runs (a measurement)
    apart: ClassVar[bool]           # never runs beside a job of another kind (one that would slow a timed cell)
    result_type: ClassVar[type]     # the JobResult subclass it returns
    key: str
    recipe: tuple                   # rebuilds its problem's terrain in a worker
    n: int
    problem_key: str
    cost: float                     # rough seconds, for longest-first scheduling and the ETA

    @property
    def warm_up_as(self) -> tuple | None:
        """What a worker warms up before running it ((solver, gradient) of a cell), or None."""


def lost(job, status, message, **fields):
    """The result of a job its worker never finished (status "timeout" or "error"), of the job's own type."""
    return job.result_type(status=status, message=message, **fields)


def take(pending, running):
    """The next job for an idle worker, or None. A job marked `alone` waits until no job runs, so that nothing
    else runs on the machine while it times; one marked `apart` waits until only jobs of its kind run, and no
    job starts beside a running `apart` job of another kind (a cell is timed beside what it is timed beside on
    a rerun: other cells). `running` holds the jobs in flight."""
    if not pending:
        return None
    job = pending[0]
    if job.alone and running:
        return None
    if any(other.kind != job.kind and (other.apart or job.apart) for other in running):
        return None
    return pending.popleft()


class Retries:
    """A job lost with its worker runs once more; lost a second time, it fails (a row, not a dead grid)."""

    def __init__(self):
        self._retried = set()

    def again(self, job):
        """True the first time `job` is lost (send it again), False afterwards (record its failure)."""
        if job.key in self._retried:
            return False
        self._retried.add(job.key)
        return True
