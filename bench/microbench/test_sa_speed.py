"""`sa`'s time per evaluation, compiled and on the Python path, against the kernel's value time in the same run
(the limit: compiled `sa` at most 1.3x the kernel's value time per evaluation). A whole solve takes
0.3-1 s, so on a shared machine its wall time counts the time slices other processes took; its CPU time
(the harness's cpu_time) does not, and the kernel's short calls are timed by their median."""
import statistics

import numpy as np
import pytest

from roverbench import problems
from roverbench.bench.cell.objective import CountedObjective
from roverbench.bench.cell.solve import solve_one

LIMIT = 1.3
PER_EVAL = {}
CPU_PER_EVAL = {}


@pytest.fixture(scope="module")
def case():
    problem = problems.make("gaussian", n=6, seed=0)
    y = problem.straight_line() + np.random.default_rng(0).uniform(-300, 300, problem.n)
    problem.mission_time(y)
    solve_one(problem, "sa", seed=0, budget=100)        # compiled (or loaded from numba's cache) before any clock
    return problem, y


def record(benchmark, name, evaluations):
    if benchmark.stats is not None:
        PER_EVAL[name] = benchmark.stats.stats.median / evaluations


def test_kernel_value(benchmark, case):
    problem, y = case
    benchmark(problem.mission_time, y)
    record(benchmark, "kernel", 1)


def solve_rounds(benchmark, problem, name, rounds):
    """Benchmark whole solves; record wall time and CPU time per evaluation under `name`."""
    cpu = []

    def solve():
        out = solve_one(problem, "sa", seed=0)
        cpu.append(out.cpu_time / out.nfev)
        return out
    out = benchmark.pedantic(solve, rounds=rounds, iterations=1)
    assert out.nfev == 3000 * problem.n
    record(benchmark, name, out.nfev)
    CPU_PER_EVAL[name] = statistics.median(cpu)


def test_sa_compiled(benchmark, case):
    solve_rounds(benchmark, case[0], "sa", 5)


def test_sa_python_path(benchmark, case, monkeypatch):
    monkeypatch.setattr(CountedObjective, "compiled", lambda self: None)
    solve_rounds(benchmark, case[0], "sa_python", 3)


def test_report_sa_ratio():
    """Print sa's time per evaluation (whole solve_one / nfev: wall, and the solve's CPU time) against the
    kernel's value time, same run."""
    if len(PER_EVAL) < 3:
        pytest.skip("benchmarks disabled")
    kernel = PER_EVAL["kernel"]
    print(f"\nkernel value median {kernel * 1e6:.2f} us; per evaluation (wall, CPU):")
    for name, text in (("sa", "sa compiled"), ("sa_python", "sa Python path")):
        wall, cpu = PER_EVAL[name], CPU_PER_EVAL[name]
        print(f"{text}: {wall * 1e6:.2f} us, {cpu * 1e6:.2f} us: {wall / kernel:.2f}x, {cpu / kernel:.2f}x the kernel")
    ratio = CPU_PER_EVAL["sa"] / kernel
    print(f"sa compiled, CPU: {ratio:.2f}x the kernel, {'within' if ratio <= LIMIT else 'ABOVE'} the {LIMIT}x limit "
          f"(its wall time is {PER_EVAL['sa'] / CPU_PER_EVAL['sa']:.2f}x its CPU time: 1 on a quiet machine)")
