"""`sa` compiled on the harness's counted objective: conformance, determinism, honest counts, the Python fallback."""
import pytest

from roverbench import problems
from roverbench.bench.cell.objective import CountedObjective
from roverbench.bench.cell.solve import solve_one
from roverbench.solvers.builtin import annealing
from roverbench.testing import check_plugin


@pytest.fixture(scope="module")
def problem(small_default_problem):
    return small_default_problem


def test_sa_passes_the_plugin_conformance_suite():
    assert all(check.passed for check in check_plugin("sa"))


def _untimed(trace):
    return [(point.nfev, point.ngev, point.best) for point in trace]


def test_same_seed_same_run_other_seed_other_run(problem):
    first, again, other = (solve_one(problem, "sa", seed=seed, budget=600) for seed in (5, 5, 6))
    assert (first.y, first.nfev, first.message) == (again.y, again.nfev, again.message)
    assert _untimed(first.trace) == _untimed(again.trace) != _untimed(other.trace)


def test_the_compiled_run_spends_the_budget_through_the_harness(problem):
    out = solve_one(problem, "sa", seed=0, budget=900)
    assert out.nfev == 900 and out.status == "budget" and out.exhausted
    assert out.evaluation["mission_time"] == out.trace[-1][-1] < problem.straight_time
    assert 0 < out.objective_time < out.wall_time


def test_the_compiled_run_is_the_one_that_ran(problem, monkeypatch):
    def no_python(*args):
        raise AssertionError("the Python path ran")
    monkeypatch.setattr(annealing, "_Anneal", no_python)
    assert solve_one(problem, "sa", seed=0, budget=300).status == "budget"


def test_constraints_fall_back_to_the_python_path():
    zoned = problems.make("gaussian", n=3, m=200, seed=0, zones=[{"circle": [2500.0, 1250.0, 150.0]}])
    objective = CountedObjective(zoned, 300)
    objective.start()
    assert objective.compiled() is None
    out = solve_one(zoned, "sa", seed=0, budget=300)
    assert out.status == "budget" and out.evaluation["feasible"]


def test_a_plain_objective_without_compiled_runs_in_python(problem):
    class Plain:
        def __init__(self, inner):
            self._inner = inner
            self.n, self.bounds, self.x0, self.max_evals = inner.n, inner.bounds, inner.x0, inner.max_evals
            self.constraints = None

        def f(self, y):
            return self._inner.f(y)

    inner = CountedObjective(problem, 200)
    inner.start()
    result = annealing._solve(Plain(inner), dict(annealing.DEFAULTS), 0)
    assert inner.nfev == 200 and result.mission_time <= problem.straight_time
