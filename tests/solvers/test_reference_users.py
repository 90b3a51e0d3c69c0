"""The global family through the harness: multistart and reference-polish, counted and budgeted."""
import pytest

from roverbench import problems, solvers
from roverbench.bench.cell.solve import solve_one
from roverbench.problems.reference.compute import reference_seeded_optimum


@pytest.fixture(autouse=True)
def cache_shared(reference_cache_shared):
    """The trap's reference, computed once for the session (no test here counts computations)."""


@pytest.fixture(scope="module")
def trap():
    """A map where L-BFGS-B from the straight line stops in a worse basin (checked below)."""
    return problems.make("gaussian", n=6, seed=19, size_x=2500.0, size_y=1250.0, smoothing=200.0)


def test_local_solver_from_the_straight_line_misses_the_best_basin(trap):
    local = solve_one(trap, "L-BFGS-B")
    _, best = reference_seeded_optimum(trap)
    assert local.evaluation["mission_time"] > best * 1.02          # 2.7 % slower (measured)


@pytest.mark.parametrize("name", ["reference-polish", "multistart", "multistart[local=quasi-newton,k=4]"])
def test_global_solvers_reach_the_reference_seeded_optimum(trap, name):
    outcome = solve_one(trap, name)
    _, best = reference_seeded_optimum(trap)
    assert outcome.status == "converged", outcome.message
    assert outcome.evaluation["mission_time"] == pytest.approx(best, rel=1e-6)
    assert 0 < outcome.nfev <= outcome.budget
    assert outcome.solver_family == "global"


def test_multistart_shares_its_budget_between_starts(trap):
    outcome = solve_one(trap, "multistart[k=5]", budget=60)
    assert outcome.nfev <= 60
    assert "starts" in outcome.message


def test_multistart_shares_count_forward_differences_as_evaluations(trap):
    """With gradient=fd a gradient costs n + 1 evaluations; every start still gets its turn."""
    outcome = solve_one(trap, "multistart[local=TNC,k=4,reference=false]", gradient="fd", budget=1400)
    assert outcome.nfev <= 1400 and outcome.message.startswith("best of 4/4 starts")


def test_multistart_out_of_budget_before_any_point_returns_the_harness_best(trap):
    outcome = solve_one(trap, "multistart[local=quasi-newton,k=4,reference=false]", gradient="fd", budget=3)
    assert outcome.status == "budget" and outcome.y is not None
    assert outcome.evaluation["mission_time"] == pytest.approx(trap.straight_time)


def test_multistart_default_budget_is_k_local_budgets():
    plugin, options = solvers.resolve("multistart[local=sqp,k=3]")
    local, _ = solvers.resolve("sqp")
    assert plugin.default_budget(6) == 3 * local.default_budget(6)
    assert plugin.version.endswith(f"sqp/{local.version}")


@pytest.mark.parametrize("name, message", [
    ("multistart[local=reference-polish]", "local solver"),
    ("multistart[k=1]", "k >= 2"),
    ("multistart[local=no-such-solver]", "unknown solver"),
])
def test_bad_multistart_options_are_value_errors(name, message):
    with pytest.raises(ValueError, match=message):
        solvers.resolve(name)


def test_solvers_that_use_the_reference_declare_it_and_carry_its_cost(trap):
    polish = solve_one(trap, "reference-polish")
    assert polish.uses_reference and polish.reference_time > 0
    plain = solve_one(trap, "multistart[k=3,reference=false]")
    assert not plain.uses_reference and plain.reference_time == 0.0
    assert solvers.resolve("multistart")[0].uses_reference
