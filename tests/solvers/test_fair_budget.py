"""Equal rules: the budget, not a library's default stop, ends the global methods; sa says how it ended."""
import re

import pytest

from roverbench import solvers
from roverbench.bench.cell.objective import CountedObjective
from roverbench.bench.cell.solve import solve_one

BUDGET = 3000
POPULATION = 15 * 3                     # differential_evolution's popsize * n: it evaluates whole generations
SA_LAST = re.compile(r"^(\d+) anneals, .*\banneal \1 of \1 ")        # the message names the last anneal


@pytest.fixture(scope="module")
def problem(small_default_problem):
    return small_default_problem


def run_plugin(problem, name, budget):
    """(SolverResult, counted objective) of the plugin called directly, as solve_one calls it."""
    plugin, options = solvers.resolve(name)
    objective = CountedObjective(problem, budget)
    objective.start()
    return plugin.solve(objective, dict(options), 0), objective


@pytest.mark.parametrize("name", ["differential_evolution", "direct", "nlopt:GN_DIRECT_L", "nlopt:GN_CRS2_LM", "sa"])
def test_a_global_method_spends_the_whole_budget(problem, name):
    out = solve_one(problem, name, budget=BUDGET)      # DE with scipy's tol=0.01 stopped at 540-900 here
    assert (out.nfev, out.status) == (BUDGET, "budget"), out.message


def test_differential_evolution_runs_every_generation_the_budget_holds(problem):
    whole = BUDGET // POPULATION * POPULATION
    result, objective = run_plugin(problem, "differential_evolution", whole)
    assert objective.nfev == whole and "Maximum number of iterations" in result.message


def test_dual_annealing_runs_to_its_budget_not_its_1000_iterations(problem):
    out = solve_one(problem, "dual_annealing")         # 3000 N = 9000; maxiter=1000 stopped it at 6045-6217
    # It stops when its own count reaches maxfun = the budget. That count includes a local search's first
    # value at the start point when no visit improved on it, which the harness counted once already (start()).
    assert 0 <= out.budget - out.nfev <= 1 and out.status == "budget", out.message
    assert "iteration" not in str(out.message)


@pytest.mark.parametrize("name", ["sa", "sa[quench=false]"])
@pytest.mark.parametrize("budget", [BUDGET, 9000])
def test_sa_says_the_budget_cut_it_and_claims_no_success(problem, name, budget):
    result, objective = run_plugin(problem, name, budget)
    assert objective.nfev == budget and not result.success
    assert SA_LAST.match(result.message) and "the budget cut" in result.message, result.message


def test_sa_through_the_harness_keeps_its_flag_and_message(problem):
    out = solve_one(problem, "sa[quench=false]", budget=BUDGET)
    assert (out.status, out.plugin_success) == ("budget", False)
    assert SA_LAST.match(out.message) and out.message.split("; ")[-1].startswith("the budget cut anneal")
