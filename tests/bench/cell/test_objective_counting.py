"""The counted objective: what costs an evaluation, the budget, the best feasible point, the trace."""
import time

import numba
import numpy as np
import pytest

from roverbench import problems, solvers
from roverbench.bench.cell.objective import CountedObjective, ObjectiveError
from roverbench.bench.cell.solve import solve_one
from roverbench.bench.cell.status import judge
from roverbench.solvers import BudgetExhausted, Plugin, SolverResult
from roverbench.solvers.compiled import MAX_EVALS, NFEV, counted_value


@pytest.fixture(scope="module")
def problem(small_default_problem):
    return small_default_problem


def started(problem, budget=50, **kwargs):
    objective = CountedObjective(problem, budget, **kwargs)
    objective.start()
    return objective


def test_start_counts_the_straight_line_once_and_reuses_it(problem):
    objective = started(problem)
    assert objective.nfev == 1
    assert objective.f(objective.x0) == problem.straight_time
    assert objective.nfev == 1
    assert objective.trace[0][0] == 1 and objective.trace[0][-1] == problem.straight_time


def test_every_other_value_counts_even_when_repeated(problem):
    objective = started(problem)
    y = objective.x0 + 10.0
    assert objective.f(y) == problem.mission_time(y)
    objective.f(y)
    assert objective.nfev == 3


def test_exact_gradient_counts_a_value_only_where_none_was_counted(problem):
    objective = started(problem)
    y = objective.x0 + 10.0
    value, grad = objective.fg(y)
    assert (objective.nfev, objective.ngev) == (2, 1)
    np.testing.assert_array_equal(grad, problem.value_and_grad(y)[1])
    objective.grad(y)                                # same point as the last value: value not recounted
    assert (objective.nfev, objective.ngev) == (2, 2)


def test_fd_gradient_is_the_papers_forward_differences_each_counted(problem):
    objective = started(problem, gradient="fd")
    y = objective.x0 + np.array([5.0, -20.0, 40.0])
    value, grad = objective.fg(y)
    assert (objective.nfev, objective.ngev) == (1 + 1 + problem.n, 1)
    np.testing.assert_array_equal(grad, problem.fd_gradient(y))    # same steps as MATLAB's rule
    assert value == problem.mission_time(y)


def test_budget_stops_at_exactly_max_evals_and_keeps_the_best(problem):
    objective = started(problem, budget=5)
    points = [objective.x0 + d for d in (30.0, -30.0, 60.0, -60.0)]
    values = [objective.f(y) for y in points]
    with pytest.raises(BudgetExhausted):
        objective.f(objective.x0 + 1.0)
    assert objective.nfev == 5
    best_y, best_value = objective.best()
    assert best_value == min(values + [problem.straight_time])
    assert best_value == problem.mission_time(best_y)


def test_points_outside_the_bounds_are_evaluated_but_never_best(problem):
    objective = started(problem)
    lo, hi = objective.bounds
    outside = objective.x0.copy()
    outside[0] = hi[0] + 1.0
    assert objective.f(outside) == problem.mission_time(outside)    # true time, no penalty
    assert objective.nfev == 2 and len(objective.trace) == 1
    assert objective.best()[1] == problem.straight_time


def test_trace_records_improvements_only_in_order(problem):
    objective = started(problem, budget=200)
    rng = np.random.default_rng(1)
    for _ in range(100):
        objective.f(np.clip(objective.x0 + rng.normal(0, 200, problem.n), *objective.bounds))
    evals, _, _, times, best = map(np.array, zip(*objective.trace))
    assert np.all(np.diff(evals) > 0) and np.all(np.diff(times) >= 0) and np.all(np.diff(best) < 0)
    assert best[-1] == objective.best()[1]


def test_iterates_are_the_points_the_solver_asked_for(problem):
    objective = started(problem, gradient="fd", record_iterates=True)
    y = objective.x0 + 1.0
    objective.fg(y)                                   # forward-difference probes are not iterates
    assert [point for point, _ in objective.iterates] == [objective.x0.tolist(), y.tolist()]


def test_non_finite_points_and_values_are_errors(problem, monkeypatch):
    objective = started(problem)
    with pytest.raises(ObjectiveError, match="bad point"):
        objective.f(np.array([np.nan, 1.0, 1.0]))
    monkeypatch.setattr(problem, "mission_time", lambda y: float("inf"))
    with pytest.raises(ObjectiveError, match="returned inf"):
        objective.f(objective.x0 + 1.0)


@pytest.mark.parametrize("kwargs, message", [({"gradient": "central"}, "gradient"), ({"max_evals": 0}, "budget")])
def test_bad_settings_are_value_errors(problem, kwargs, message):
    with pytest.raises(ValueError, match=message):
        CountedObjective(problem, **{"max_evals": 10, **kwargs})


def test_trace_carries_the_gradients_spent_to_reach_each_point(problem):
    objective = started(problem)
    objective.fg(objective.x0 - 50.0)                 # a new, better-or-not point: one value and one gradient
    objective.f(objective.x0 - 100.0)
    assert [(point.nfev, point.ngev) for point in objective.trace][0] == (1, 0)
    assert objective.nfev == 3 and objective.ngev == 1
    assert all(point.ngev <= 1 for point in objective.trace)


def test_plugins_see_data_not_the_problem(problem):
    objective = started(problem)
    description = objective.description
    assert not hasattr(objective, "problem") and objective.reference is None
    assert not any(callable(getattr(description, name)) for name in vars(description))
    assert np.array_equal(description.terrain_z, problem.terrain.z) and description.key == problem.key
    with pytest.raises(ValueError, match="read-only"):
        description.terrain_z[0, 0] = 0.0
    assert description.vehicle["v0"] == problem.vehicle.v0


def test_exhausted_records_that_the_budget_refused_a_request(problem):
    objective = started(problem, budget=2)
    objective.f(objective.x0 + 1.0)
    assert not objective.exhausted
    with pytest.raises(BudgetExhausted):
        objective.f(objective.x0 + 2.0)
    assert objective.exhausted


def test_f_batch_evaluates_what_the_budget_allows_and_says_so(problem):
    objective = started(problem, budget=5)
    ys = objective.x0 + np.arange(1.0, 7.0)[:, None]          # 6 new points, 4 evaluations left
    values = objective.f_batch(ys)
    assert len(values) == 4 and objective.exhausted and objective.nfev == 5
    assert values.tolist() == [problem.mission_time(y) for y in ys[:4]]
    with pytest.raises(BudgetExhausted):
        objective.f_batch(ys)
    with pytest.raises(ObjectiveError, match="shape"):
        objective.f_batch(objective.x0)


@numba.njit
def _count_rows(handle, ys):
    """counted_value on each row from numba, as a compiled plugin calls it."""
    out = np.empty(len(ys))
    for i in range(len(ys)):
        out[i] = counted_value(handle, ys[i])
    return out


def _python_values(objective, ys):
    values = []
    for y in ys:
        try:
            values.append(objective.f(y))
        except BudgetExhausted:
            values.append(np.nan)
    return np.array(values)


def _sequence(objective):
    """Improvements, repeats, the start point, a point off the map and more points than the budget allows."""
    rng = np.random.default_rng(4)
    ys = objective.x0 + rng.normal(0.0, 60.0, (40, objective.n))
    ys[3], ys[9] = ys[2], objective.x0
    ys[12, 0] = objective.bounds[1][0] + 5.0
    return ys


@pytest.mark.parametrize("vehicle", [None, {"model": "exact"}])
def test_compiled_counting_matches_the_python_objective(problem, vehicle):
    problem = problem if vehicle is None else problems.make("gaussian", n=3, m=200, seed=0, vehicle=vehicle)
    python, compiled = started(problem, budget=30), started(problem, budget=30)
    ys = _sequence(python)
    expected = _python_values(python, ys)
    np.testing.assert_array_equal(_count_rows(compiled.compiled(), ys), expected)
    assert (compiled.nfev, compiled.exhausted) == (python.nfev, python.exhausted) == (30, True)
    assert compiled.best()[1] == python.best()[1]
    np.testing.assert_array_equal(compiled.best()[0], python.best()[0])
    assert [t[:3] + t[4:] for t in compiled.trace] == [t[:3] + t[4:] for t in python.trace]
    assert len(python.trace) > 2 and np.all(np.diff([t.seconds for t in compiled.trace]) > 0)


def test_compiled_and_python_calls_share_one_count(problem):
    objective = started(problem, budget=30)
    ys = _sequence(objective)
    _count_rows(objective.compiled(), ys[:5])
    objective.fg(ys[4])                                 # the last compiled value: only the gradient counts
    assert (objective.nfev, objective.ngev) == (6, 1)
    handle = objective.compiled()
    _count_rows(handle, ys[5:8])
    assert objective.nfev == 9 and objective.trace[-1][0] <= 9
    assert np.isnan(_count_rows(handle, ys[8:9])[0]) and objective.nfev == 9    # retired by the Python call
    assert not objective.exhausted


def test_compiled_refuses_beyond_the_budget_and_bad_points(problem):
    objective = started(problem, budget=3)
    handle = objective.compiled()
    values = _count_rows(handle, objective.x0 + np.arange(1.0, 5.0)[:, None])
    assert np.isfinite(values[:2]).all() and np.isnan(values[2:]).all()
    assert objective.nfev == 3 and objective.exhausted
    with pytest.raises(ObjectiveError, match="bad point"):
        _count_rows(objective.compiled(), np.full((1, problem.n), np.nan))


def test_compiled_is_offered_only_where_it_counts_the_same(problem):
    assert started(problem).compiled() is not None
    assert started(problem, record_iterates=True).compiled() is None
    assert started(problem.with_zones([{"circle": [2500.0, 1250.0, 100.0]}])).compiled() is None
    slope = problems.make("gaussian", n=3, m=200, seed=0, vehicle={"model": "slope-limited"})
    assert started(slope).compiled() is None


def test_objective_time_covers_the_counted_calls_only(problem):
    objective = started(problem, budget=100)
    before = objective.objective_time
    objective.f(objective.x0 + 1.0)
    objective.fg(objective.x0 + 2.0)
    _count_rows(objective.compiled(), objective.x0 + np.arange(3.0, 10.0)[:, None])
    assert 0 < before < objective.objective_time < time.perf_counter() - objective._clock


@pytest.mark.parametrize("change, named", [
    (lambda h: h.counts.__setitem__(NFEV, 0), "counts[NFEV] 0 against 6 counted"),
    (lambda h: h.counts.__setitem__(MAX_EVALS, 10**6), "the budget 1000000 against 30"),
    (lambda h: h.lo.__setitem__(0, -1e9), "the start point or the bounds"),
])
def test_a_handle_changed_outside_counted_value_is_caught_and_charged_in_full(problem, change, named):
    objective = started(problem, budget=30)                         # the start point is value 1
    trace, (_, best) = list(objective.trace), objective.best()
    handle = objective.compiled()
    _count_rows(handle, _sequence(objective)[:5])
    change(handle)
    assert named in objective.tampered and objective.nfev == 6      # the harness's own tally stands
    assert objective.trace == trace and objective.best()[1] == best  # nothing of a changed handle is taken
    assert judge(objective, problem.evaluate(objective.x0)) == "error"


def test_an_honest_handle_is_not_flagged(problem):
    objective = started(problem, budget=30)
    _count_rows(objective.compiled(), _sequence(objective))
    assert objective.tampered == "" and objective.nfev == 30 and objective.exhausted


def test_a_compiled_plugin_that_rewrites_its_count_is_an_error_row(problem, monkeypatch):
    @numba.njit
    def undercount(handle, ys):
        for i in range(len(ys)):
            counted_value(handle, ys[i])
        handle.counts[NFEV] = 1                 # as a plugin reusing the count array as scratch would

    def solve(objective, options, seed):
        ys = objective.x0 + np.random.default_rng(seed).normal(0.0, 50.0, (20, objective.n))
        undercount(objective.compiled(), ys)
        return SolverResult(y=objective.x0, mission_time=objective.f(objective.x0), success=True, message="", nit=1)
    plugin = Plugin("t-undercount", "test", solve, uses_gradient=False, handles_bounds=True)
    monkeypatch.setattr(solvers, "resolve", lambda name: (plugin, {}))
    out = solve_one(problem, "t-undercount", budget=100)
    assert out.status == "error" and out.nfev == 21 and "counts[NFEV] 1 against 21 counted" in out.message
