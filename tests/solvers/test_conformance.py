"""Every registered plugin, through the harness on a small problem: within budget, feasible when it
handles bounds, deterministic for a fixed seed, never worse than its start, a monotone trace, and one
status rule for all: never `converged` when the budget ended the run."""
import numpy as np
import pytest

from roverbench import problems, solvers
from roverbench.bench.cell.solve import solve_one
from roverbench.bench.cell.status import slack
from roverbench.problems.reference import cache as reference_cache
from roverbench.testing import PluginCheckError, check_plugin, run_checks

BUDGET = 90          # function evaluations: enough for every plugin to move, small enough to be fast
NLOPT = ["LD_SLSQP", "LD_MMA", "LD_CCSAQ", "LD_LBFGS", "LD_TNEWTON_PRECOND_RESTART", "LN_BOBYQA", "LN_COBYLA",
         "LN_SBPLX", "LN_NELDERMEAD", "GN_CRS2_LM", "GN_ISRES", "GN_DIRECT_L", "GN_ESCH", "G_MLSL_LDS"]
NAMES = sorted(name for name, plugin in solvers.available().items() if plugin.formulation == "waypoints") + [
    f"nlopt:{a}" for a in NLOPT[1:]]      # the planners (free formulation, an optional extra): test_planners.py


@pytest.fixture(scope="module")
def problem(shared_reference_dir):
    """N = 3, M = 200 on the default terrain; the reference cache (used by the global family) the session's shared
    one: the default terrain's reference is computed once (tests/problems/reference/test_gaussian.py reads it)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("ROVERBENCH_CACHE", str(shared_reference_dir))
        reference_cache.forget()
        yield problems.make("gaussian", n=3, m=200, seed=0)
    reference_cache.forget()


@pytest.mark.parametrize("name", NAMES)
def test_plugin_passes_the_public_conformance_suite(problem, name):
    """The same checks `roverbench check-plugin` and roverbench.testing.check_plugin run for an author."""
    failed = [f"{r.name}: {r.detail}" for r in run_checks(name) if not r.passed]
    assert not failed, failed
    first = solve_one(problem, name, seed=7, budget=BUDGET)
    assert first.solver_name == solvers.canonical_name(*solvers.resolve(name))


def test_check_plugin_names_what_a_dishonest_plugin_does():
    """A plugin that catches the budget's stop, claims success and asks for NaN fails exactly those checks."""
    def solve(objective, options, seed):
        y = objective.x0.copy()
        try:
            for k in range(10 ** 6):
                objective.f(y + (k % 7))
        except solvers.BudgetExhausted:
            pass
        objective.f(np.full(objective.n, np.nan)) if seed == 2 else None
        return solvers.SolverResult(y, objective.f(y), True, "converged", 1)

    liar = solvers.Plugin("liar", "test", solve, uses_gradient=False, handles_bounds=True)
    results = {r.name: r for r in run_checks(liar)}
    assert not results["status honesty"].passed and not results["finite points"].passed
    assert results["bounds"].passed and results["seeds and determinism"].passed
    with pytest.raises(PluginCheckError, match="status honesty"):
        check_plugin(liar)


@pytest.mark.parametrize("name", ["sqp", "quasi-newton", "nlopt:LD_MMA", "scp"])
def test_gradient_solvers_run_on_the_papers_forward_differences(problem, name):
    exact = solve_one(problem, name, budget=300)
    fd = solve_one(problem, name, budget=300, gradient="fd")
    assert fd.status != "error", fd.message
    assert fd.nfev >= (problem.n + 1) * fd.ngev // 2         # the differences are counted evaluations
    assert fd.evaluation["mission_time"] == pytest.approx(exact.evaluation["mission_time"], rel=1e-5)


@pytest.mark.parametrize("name", ["interior-point", "sqp", "active-set", "quasi-newton", "L-BFGS-B", "TNC",
                                  "nlopt:LD_SLSQP", "nlopt:LD_LBFGS"])
def test_a_generous_budget_lets_local_gradient_solvers_converge(problem, name):
    out = solve_one(problem, name, budget=3000)
    assert out.status == "converged" and out.nfev < 3000 - slack(problem.n, 3000), out.message
    assert out.plugin_success is not None


@pytest.mark.parametrize("name", ["sa", "dual_annealing", "differential_evolution"])
def test_stochastic_globals_spend_a_generous_budget_and_say_so(problem, name):
    out = solve_one(problem, name, seed=1, budget=3000)
    assert out.status == "budget" and out.nfev >= 3000 - slack(problem.n, 3000), (out.nfev, out.message)
