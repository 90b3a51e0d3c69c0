"""The paper's claim on the default problem (gaussian seeds 0-4, N = 6): the five schemes agree to 0.1 %.

Finding (solvers/README.md): it holds on seeds 1-4; on seed 0 the four gradient schemes, started from the
straight line as in the paper, stop in its basin (681.58 s) while `sa` finds a route 8.4 % faster (624.05 s).
"""
import pytest

from roverbench import problems
from roverbench.bench.cell.solve import solve_one

PAPER = ["interior-point", "sqp", "active-set", "quasi-newton", "sa"]
LOCAL = PAPER[:-1]


@pytest.fixture(scope="module")
def results():
    """result(seed, name): each solve runs once per module, when a test first asks for it."""
    found = {}

    def result(seed, name):
        if (seed, name) not in found:
            budget = 3000 * 6 if name == "dual_annealing" else None       # SA's budget, for an equal match
            found[seed, name] = solve_one(problems.make("gaussian", n=6, seed=seed), name, budget=budget)
        return found[seed, name]
    return result


def mission(results, seed, name):
    return results(seed, name).evaluation["mission_time"]


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_all_five_schemes_reach_the_best_within_0_1_percent(results, seed):
    best = min(mission(results, seed, name) for name in PAPER)
    for name in PAPER:
        assert results(seed, name).status in ("converged", "budget"), results(seed, name).message
        assert mission(results, seed, name) <= best * 1.001, name


def test_on_seed_0_the_local_schemes_agree_but_stop_in_the_straight_lines_basin(results):
    local = [mission(results, 0, name) for name in LOCAL]
    assert max(local) <= min(local) * 1.001
    assert mission(results, 0, "sa") == pytest.approx(624.0521, abs=1e-3)
    assert min(local) == pytest.approx(681.5801, abs=1e-3)                  # 9.2 % slower than sa's route


def within_budget(out, name):
    assert out.nfev <= out.budget == (3000 if name in ("sa", "dual_annealing") else 500) * 6
    assert out.evaluation["bound_violation"] == 0.0


def test_paper_schemes_use_table_1_budgets_and_stay_in_bounds(results):
    for seed in range(5):
        for name in PAPER:
            within_budget(results(seed, name), name)
    within_budget(results(0, "dual_annealing"), "dual_annealing")   # the other seeds': the test below


# dual_annealing takes 3-4 s a seed: seed 0 (where sa leaves the straight line's basin) in every run, all five in CI
@pytest.mark.parametrize("seed", [0, *(pytest.param(seed, marks=pytest.mark.slow) for seed in range(1, 5))])
def test_sa_at_least_matches_dual_annealing_at_equal_budget(results, seed):
    within_budget(results(seed, "dual_annealing"), "dual_annealing")
    assert mission(results, seed, "sa") <= mission(results, seed, "dual_annealing") * (1 + 1e-9)
