"""The penalty mode: plugins without native constraints reach the derived optimum around a circle, feasible."""
import pytest

from roverbench import problems, solvers
from roverbench.bench.cell.solve import solve_one
from roverbench.problems.zones.shapes import FEASIBLE_VIOLATION
from roverbench.solvers import penalty
from support.terrains import one_circle_case


@pytest.fixture(scope="module")
def circle():
    return one_circle_case()


@pytest.mark.parametrize("name", ["quasi-newton", "active-set", "Nelder-Mead", "L-BFGS-B", "dual_annealing"])
def test_penalty_rounds_reach_the_derived_optimum_feasible(circle, name):
    problem, y_star, t_star = circle
    out = solve_one(problem, name, seed=0, budget=3000)
    assert out.constraint_mode == "penalty" and out.status in ("converged", "budget"), out.message
    assert out.evaluation["max_violation"] <= FEASIBLE_VIOLATION
    assert out.evaluation["mission_time"] == pytest.approx(t_star, rel=1e-6)
    assert out.y[0] == pytest.approx(y_star, abs=0.05)
    assert out.ncev > 0 and "quadratic penalty" in out.message


def test_without_zones_the_wrapper_changes_nothing(small_default_problem):
    plugin, options = solvers.resolve("quasi-newton")
    assert not plugin.handles_constraints
    wrapped = solve_one(small_default_problem, "quasi-newton")
    assert wrapped.constraint_mode == "" and wrapped.ncev == 0 and "penalty" not in wrapped.message


def test_weights_reach_the_tolerance_within_the_rounds():
    """A quadratic penalty leaves lambda / (2 w) of violation; the last weight must make that 1e-3 m for a
    multiplier of up to 1 s/m (10x the ~0.1 s/m seen here)."""
    last = penalty.W0 * penalty.GROWTH ** (penalty.ROUNDS - 1)
    assert 1.0 / (2 * last) <= FEASIBLE_VIOLATION


@pytest.mark.parametrize("solver", ["L-BFGS-B", pytest.param("multistart", marks=pytest.mark.slow)])
def test_a_slope_limited_polish_comes_back_within_the_limit(solver):
    """Steep relief against a 12 degree limit: an unshifted quadratic penalty stops 0.08 degrees over it; the
    margin and the further rounds end at a feasible point."""
    problem = problems.make("gaussian", n=6, seed=3, size_x=2000.0, size_y=1000.0, relief=120.0,
                            vehicle={"model": "slope-limited", "theta_max_deg": 12.0})
    assert not problem.feasible(problem.straight_line())
    out = solve_one(problem, solver, seed=0, budget=20000)
    assert out.evaluation["feasible"] and out.evaluation["max_slope_deg"] <= 12.0
