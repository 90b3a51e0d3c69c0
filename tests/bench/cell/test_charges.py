"""One budget in one unit: every call charged at its declared cost, the budget enforced on the charged total,
a library cap judged `limit`, a returned point nobody evaluated charged as one value."""
import math

import pytest

from roverbench import problems, solvers
from roverbench.bench.cell.charges import DECLARED, RANGES, charges, range_index
from roverbench.bench.cell.objective import CountedObjective
from roverbench.bench.cell.solve import solve_one
from roverbench.problems.vehicle import VEHICLES
from roverbench.problems.zones.placement import place_circles
from roverbench.solvers import Plugin, SolverResult

BUDGET = 1200


@pytest.fixture(scope="module")
def problem():
    return problems.make("gaussian", n=6, seed=0)


@pytest.fixture(scope="module")
def zoned(problem):
    return problem.with_zones(place_circles(problem, count=3, radius=150.0, seed=1, on="straight"))


def gradient_plugins():
    names = [name for name, plugin in solvers.available().items() if plugin.uses_gradient and not name.startswith("t-")]
    names += ["nlopt:LD_MMA", "nlopt:LD_SLSQP", "nlopt:G_MLSL_LDS"]
    return sorted(set(names) - {"nlopt"})


def test_every_n_and_model_has_one_declared_row():
    assert [range_index(n) for n in (1, 10, 11, 30, 31, 400)] == [0, 0, 1, 1, 2, 2]
    assert all(len(rows) == len(RANGES) for rows in DECLARED.values())
    assert set(DECLARED) == set(VEHICLES)
    assert charges("seed", 6, "fd").gradient == 0.0 and charges("seed", 6, "fd").jacobian == 0.0


@pytest.mark.parametrize("name", gradient_plugins())
def test_a_gradient_plugin_spends_at_most_its_budget_plus_one_call(problem, name):
    out = solve_one(problem, name, budget=BUDGET)
    g = charges("seed", problem.n).gradient
    assert out.charged == pytest.approx(out.nfev + g * out.ngev, rel=1e-12)
    assert out.charged <= BUDGET + 1 + g, (name, out.nfev, out.ngev)


def test_constraint_calls_are_charged_and_end_the_budget(zoned):
    objective = CountedObjective(zoned, 30)
    objective.start()
    c = charges("seed", zoned.n)
    objective.constraints.c(objective.x0)
    objective.constraints.jac(objective.x0)
    assert objective.charged == pytest.approx(1 + c.constraint + c.jacobian)
    with pytest.raises(solvers.BudgetExhausted):
        while True:
            objective.constraints.c(objective.x0)
    assert 30 <= objective.charged <= 30 + c.constraint and objective.exhausted


def test_a_value_only_budget_is_the_value_count(problem):
    out = solve_one(problem, "sa", budget=600, seed=1)
    assert out.nfev == out.charged == 600 and out.status == "budget"


def test_a_library_iteration_cap_is_limit_not_converged(problem):
    out = solve_one(problem, "sqp[maxiter=3]", budget=BUDGET)
    assert out.status == "limit" and out.charged < BUDGET / 2


def test_a_budget_driven_method_in_penalty_mode_spends_the_whole_budget(zoned):
    out = solve_one(zoned, "dual_annealing", budget=3000, seed=0)
    assert out.constraint_mode == "penalty" and out.status in ("budget", "infeasible")
    assert 3000 - out.charged < 0.01 * 3000 + zoned.n + 1


def test_a_returned_point_better_than_every_evaluated_one_is_charged(problem, monkeypatch):
    from scipy.optimize import minimize

    lo, hi = problem.bounds
    found = minimize(problem.value_and_grad, problem.straight_line(), jac=True, method="L-BFGS-B",
                     bounds=list(zip(lo, hi))).x      # outside the harness: no counted call gives its value

    def clever(objective, options, seed):
        objective.f(objective.x0 + 1.0)
        return SolverResult(found, 0.0, True, "", 1)
    plugin = Plugin("t-clever", "test", clever, uses_gradient=False, handles_bounds=True)
    monkeypatch.setattr(solvers, "resolve", lambda name: (plugin, {}))
    out = solve_one(problem, "t-clever", budget=100)
    assert problem.mission_time(found) < problem.mission_time(problem.straight_line() + 1.0)
    assert out.nfev == 3 and out.charged == 3 and out.y == found.tolist()
    assert math.isclose(out.trace[-1].best, problem.mission_time(found))
