"""solve_one's guarantees: failures are results, the budget is the harness's, never worse than start."""
import math

import numpy as np
import pytest

from roverbench import solvers
from roverbench.bench.cell.solve import solve_one
from roverbench.solvers import Plugin, SolverResult


@pytest.fixture(scope="module")
def problem(small_default_problem):
    return small_default_problem


@pytest.fixture
def plugin_as(monkeypatch):
    """Make solve_one resolve any name to the given throwaway solve function."""
    def install(solve):
        plugin = Plugin("t-plugin", "test", solve, uses_gradient=False, handles_bounds=True)
        monkeypatch.setattr(solvers, "resolve", lambda name: (plugin, {}))
    return install


def test_a_raising_plugin_is_an_error_result(problem, plugin_as):
    def boom(objective, options, seed):
        objective.f(objective.x0 + 1.0)
        raise RuntimeError("planted failure")
    plugin_as(boom)
    out = solve_one(problem, "t-plugin")
    assert (out.status, out.message) == ("error", "RuntimeError: planted failure")
    assert out.y is None and out.evaluation == {} and out.nfev == 2


@pytest.mark.parametrize("y, value", [([math.nan] * 3, math.nan), ([1.0, 2.0, 3.0], math.inf)])
def test_a_non_finite_result_is_an_error(problem, plugin_as, y, value):
    plugin_as(lambda objective, options, seed: SolverResult(np.array(y), value, True, "", 1))
    out = solve_one(problem, "t-plugin")
    assert out.status == "error" and "non-finite" in out.message


@pytest.mark.parametrize("fields", [
    dict(y="abc", mission_time=500.0, nit=1), dict(y=[1.0, 2.0, 3.0], mission_time=None, nit=1),
    dict(y=[1.0, 2.0, 3.0], mission_time=500.0, nit=math.inf), dict(y=[1.0, 2.0], mission_time=500.0, nit=1),
])
def test_a_malformed_result_is_an_error_not_a_crash(problem, plugin_as, fields):
    plugin_as(lambda objective, options, seed: SolverResult(success=True, message="", **fields))
    out = solve_one(problem, "t-plugin")
    assert out.status == "error" and out.y is None


def test_asking_for_a_nan_point_is_an_error(problem, plugin_as):
    plugin_as(lambda objective, options, seed: objective.f(np.full(objective.n, math.nan)))
    out = solve_one(problem, "t-plugin")
    assert out.status == "error" and "bad point" in out.message


def test_a_solver_that_overruns_is_stopped_with_its_best_point(problem, plugin_as):
    def forever(objective, options, seed):
        rng = np.random.default_rng(seed)
        while True:
            objective.f(np.clip(objective.x0 + rng.normal(0, 300, objective.n), *objective.bounds))
    plugin_as(forever)
    out = solve_one(problem, "t-plugin", budget=40)
    assert (out.status, out.plugin_success) == ("budget", None) and "budget of 40" in out.message
    assert out.nfev == 40 and out.evaluation["mission_time"] == out.trace[-1][-1]


def test_a_final_point_worse_than_the_best_evaluated_is_replaced(problem, plugin_as):
    good, worse = problem.straight_line() + 600.0, problem.straight_line() - np.array([0.0, 200.0, 0.0])
    assert problem.mission_time(good) < problem.mission_time(worse) < problem.straight_time   # 721 < 777 < 786 s

    def regress(objective, options, seed):
        objective.f(good)
        return SolverResult(worse, objective.f(worse), True, "done", 2)
    plugin_as(regress)
    out = solve_one(problem, "t-plugin")
    assert (out.status, out.plugin_success) == ("converged", True) and "best evaluated point" in out.message
    assert out.y == good.tolist() and out.evaluation["mission_time"] == out.trace[-1][-1]


def test_outcome_carries_what_the_store_needs(problem):
    out = solve_one(problem, "sa[t0=0.05]", seed=3, budget=200, record_iterates=True)
    assert (out.solver_name, out.solver_family, out.stochastic, out.budget) == ("sa[t0=0.05]", "roverbench", True, 200)
    assert out.solver_options["t0"] == 0.05 and out.solver_version == solvers.available()["sa"].version
    assert len(out.iterates) == out.nfev and out.wall_time > 0 and out.cpu_time >= 0
    assert out.evaluation["mission_time"] == pytest.approx(problem.mission_time(out.y), rel=0, abs=0)


@pytest.mark.parametrize("name", ["nlopt:LD_LBFGS", "nlopt:G_MLSL_LDS"])
def test_nlopt_is_stopped_cleanly_when_the_harness_budget_runs_out_first(problem, name):
    out = solve_one(problem, name, gradient="fd", budget=10)   # NLopt counts calls, the harness n + 1 per gradient
    assert out.status == "budget" and "stopped by the harness" in out.message
    assert out.nfev == 10 and out.evaluation["mission_time"] <= problem.straight_time


def test_a_budget_spent_without_a_feasible_point_is_infeasible_not_an_error(plugin_as):
    """A 30 degree plane under slope-limited (theta_max 25): every x-monotone path is too steep, so the
    plugin's evaluations never find a feasible point; the cell is the start point, judged infeasible."""
    from roverbench import problems
    x, y = np.linspace(0, 5000, 11), np.linspace(0, 2500, 6)
    terrain = problems.Terrain(x, y, np.tan(np.radians(30)) * x[:, None] + 0 * y[None, :])
    steep = problems.Problem(terrain, 3, vehicle={"model": "slope-limited"})

    def wander(objective, options, seed):
        while True:
            objective.f(objective.x0 + np.random.default_rng(seed).uniform(-100, 100, objective.n))
    plugin_as(wander)
    out = solve_one(steep, "t-plugin", budget=20)
    assert out.status == "infeasible" and out.nfev == 20 and out.exhausted
    assert out.y == steep.straight_line().tolist() and "no feasible point evaluated" in out.message


def test_a_plugins_warnings_go_into_its_message(problem, plugin_as):
    import warnings

    def noisy(objective, options, seed):
        for _ in range(3):
            warnings.warn("planted warning\nsecond line", RuntimeWarning, stacklevel=2)
        return SolverResult(objective.x0, objective.f(objective.x0), True, "done", 1)
    plugin_as(noisy)
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # none escapes to the caller
        out = solve_one(problem, "t-plugin")
    assert out.message == "done; 1 warning(s), first: RuntimeWarning: planted warning"
