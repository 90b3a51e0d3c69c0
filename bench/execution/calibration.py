"""Timings that normalize a run across machines: a fixed small numpy + numba kernel every worker's rows carry
(measure), and the declared cost of an exact gradient in value evaluations (grad_cost), which a worker measures
on one of the grid's problems as the run's last job (GradCostJob). numba is imported on first use only."""
import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from roverbench.bench.cell.result import GradCostResult

SAMPLES = 1000      # like a path sampled at M = 1000 points
PASSES = 800        # kernel passes per timing (about 10 ms on one core here)


@dataclass(frozen=True)
class GradCostJob:
    """Measure grad_cost on the problem of a cell (its recipe and N): a harness job, neither a cell nor a
    reference, run last and alone (the executors hold it until no other job runs: the other cores idle, as
    when the client measured it at the start)."""
    kind: ClassVar[str] = "grad-cost"
    alone: ClassVar[bool] = True
    apart: ClassVar[bool] = True
    result_type: ClassVar[type] = GradCostResult
    warm_up_as: ClassVar[None] = None
    key: str
    recipe: tuple
    n: int
    problem_key: str
    cost: float = 0.0

    @classmethod
    def of(cls, cell):
        return cls(key=f"grad-cost-{cell.problem_key}", recipe=cell.recipe, n=cell.n, problem_key=cell.problem_key)


def _kernel(h, ds):
    from roverbench.bench.execution.calibration_kernel import slowness_integral

    acc = 0.0
    for _ in range(PASSES):
        acc += slowness_integral(h, ds, 10.0, 3.71)
        step = np.hypot(np.diff(h), ds[1:]).sum()       # small-array numpy work, as in a solver step
        acc += step * 1e-12
    return acc


def measure(repeats=11):
    """Least CPU seconds of one kernel call over `repeats` timings (compilation excluded).

    CPU time and the minimum, not the wall-clock median: another process on the same core (or a
    second worker calibrating at the same moment) stretches wall time, not the kernel's own cost."""
    rng = np.random.default_rng(12345)
    h = np.cumsum(rng.normal(0.0, 0.5, SAMPLES))
    ds = np.full(SAMPLES, 5.0)
    _kernel(h, ds)
    times = []
    for _ in range(repeats):
        start = time.process_time()
        _kernel(h, ds)
        times.append(time.process_time() - start)
    return min(times)


def grad_cost(problem, calls=200, repeats=5):
    """The declared cost of an exact gradient evaluation, in value evaluations: what a gradient adds to its
    value, least time of value_and_grad over that of mission_time on `problem`, minus 1 (the harness counts
    an fg call as one value and one gradient, so the call is charged its measured ratio); CPU time, fixed
    calls, compilation excluded."""
    y = problem.straight_line()
    problem.value_and_grad(y)

    def least(call):
        times = []
        for _ in range(repeats):
            start = time.process_time()
            for _ in range(calls):
                call(y)
            times.append(time.process_time() - start)
        return min(times)
    return max(0.0, least(problem.value_and_grad) / least(problem.mission_time) - 1.0)
