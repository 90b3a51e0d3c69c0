"""The counted objective: what costs an evaluation, the budget, the best feasible point, the trace."""
import numpy as np
import pytest

from roverbench.bench.objective import CountedObjective, ObjectiveError
from roverbench.solvers import BudgetExhausted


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
    evals, _, times, best = map(np.array, zip(*objective.trace))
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
    assert [(nfev, ngev) for nfev, ngev, _, _ in objective.trace][0] == (1, 0)
    assert objective.nfev == 3 and objective.ngev == 1
    assert all(ngev <= 1 for _, ngev, _, _ in objective.trace)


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
