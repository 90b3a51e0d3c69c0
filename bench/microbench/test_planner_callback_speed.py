"""What a planner's Python motion-cost callback costs against the compiled segment kernel, on RRT* at M = 1000: the
crossing from C++ into Python (a Python hypot objective less OMPL's C++ path length, same seed and iterations),
the counted segments inside the callback, and the kernel's own time per sample (bench/MEASUREMENTS.md "Planners")."""
import math
import time

import pytest

from roverbench import problems
from roverbench.bench.cell.segments import CountedSegments
from roverbench.problems import free
from roverbench.problems.reference.continuous import segment

ob = pytest.importorskip("ompl.base")
og = pytest.importorskip("ompl.geometric")
ou = pytest.importorskip("ompl.util")
ITERATIONS = 3000


@pytest.fixture(scope="module")
def problem():
    return problems.make("gaussian", n=6, seed=0)


def least_seconds(call, repeats=5, calls=2000):
    """The least mean time of `calls` calls over `repeats` rounds."""
    call()
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            call()
        best = min(best, (time.perf_counter() - start) / calls)
    return best


def rrtstar_seconds(cost_of, seed=5):
    """Wall time of ITERATIONS RRT* iterations on the map with the objective cost_of(si) builds."""
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(seed)
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, 0.0), bounds.setHigh(0, 5000.0), bounds.setLow(1, 0.0), bounds.setHigh(1, 2500.0)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: True)
    si.setup()
    objective = cost_of(si)
    definition = ob.ProblemDefinition(si)
    start, goal = si.allocState(), si.allocState()
    start[0], start[1], goal[0], goal[1] = 0.0, 1250.0, 5000.0, 1250.0
    definition.setStartAndGoalStates(start, goal, 1e-9)
    definition.setOptimizationObjective(objective)
    planner = og.RRTstar(si)
    planner.setProblemDefinition(definition)
    planner.setup()
    checks = [0]

    def done():
        checks[0] += 1
        return checks[0] > ITERATIONS

    entered = time.perf_counter()
    planner.solve(ob.PlannerTerminationCondition(done))
    seconds = time.perf_counter() - entered
    del planner         # before the space it frees its states through
    return seconds


def python_objective(si, cost, calls):
    class Cost(ob.OptimizationObjective):
        def motionCost(self, a, b):
            calls[0] += 1
            return ob.Cost(cost(a[0], a[1], b[0], b[1]))
    return Cost(si)


def test_the_kernel_not_the_callback_is_most_of_a_motion_cost(problem):
    reading = free.Segments(problem)
    args = (*reading.table, reading.kind, reading.params)
    per_sample = least_seconds(lambda: segment(0.0, 1250.0, 5000.0, 1300.0, 999, *args)) / 999
    compiled = rrtstar_seconds(ob.PathLengthOptimizationObjective)
    hypot_calls, counted_calls = [0], [0]
    crossing = rrtstar_seconds(lambda si: python_objective(si, lambda ax, ay, bx, by: math.hypot(bx - ax, by - ay),
                                                           hypot_calls))
    counted = CountedSegments(problem, 10 ** 9)
    whole = rrtstar_seconds(lambda si: python_objective(si, lambda *ab: counted.segment(*ab)[0], counted_calls))
    samples = counted.charged * (problem.m - 1) / counted.nseg
    per_crossing = (crossing - compiled) / hypot_calls[0]
    per_call = (whole - compiled) / counted_calls[0]
    print(f"\nsegment kernel {per_sample * 1e9:.1f} ns per sample; a callback's crossing {per_crossing * 1e6:.2f} us; "
          f"a counted call {per_call * 1e6:.2f} us over {counted_calls[0]} calls, {samples:.0f} samples a segment "
          f"({samples * per_sample * 1e6:.2f} us of kernel)")
    assert per_crossing < samples * per_sample < per_call
