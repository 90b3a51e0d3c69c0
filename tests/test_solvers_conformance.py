"""Every registered plugin, through the harness on a small problem: within budget, feasible when it
handles bounds, deterministic for a fixed seed, never worse than its start, a monotone trace, and one
status rule for all: never `converged` when the budget ended the run."""
import numpy as np
import pytest

from roverbench import problems
from roverbench import solvers
from roverbench.bench.solve import solve_one
from roverbench.bench.status import slack
from roverbench.problems import reference_cache

BUDGET = 90          # function evaluations: enough for every plugin to move, small enough to be fast
TINY = 10            # too few for any plugin to finish: each must end as `budget`, whatever it reports
NLOPT = ["LD_SLSQP", "LD_MMA", "LD_CCSAQ", "LD_LBFGS", "LD_TNEWTON_PRECOND_RESTART", "LN_BOBYQA", "LN_COBYLA",
         "LN_SBPLX", "LN_NELDERMEAD", "GN_CRS2_LM", "GN_ISRES", "GN_DIRECT_L", "GN_ESCH", "G_MLSL_LDS"]
NAMES = sorted(solvers.available()) + [f"nlopt:{a}" for a in NLOPT[1:]]


@pytest.fixture(scope="module")
def problem(tmp_path_factory):
    """N = 3, M = 200 on the default terrain; the reference cache (used by the global family) in tmp."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("ROVERBENCH_CACHE", str(tmp_path_factory.mktemp("cache")))
        reference_cache.forget()
        yield problems.make("gaussian", n=3, m=200, seed=0)
    reference_cache.forget()


@pytest.mark.parametrize("name", NAMES)
def test_plugin_conforms(problem, name):
    plugin, _ = solvers.resolve(name)
    first = solve_one(problem, name, seed=7, budget=BUDGET)
    again = solve_one(problem, name, seed=7, budget=BUDGET)
    assert first.status in ("converged", "budget"), first.message
    _assert_status_rule(first, problem.n)
    assert 0 < first.nfev <= BUDGET and first.ngev <= BUDGET
    assert first.evaluation["mission_time"] <= problem.straight_time
    if plugin.handles_bounds:
        assert first.evaluation["bound_violation"] == 0.0
    assert again.y == first.y and again.nfev == first.nfev
    best = [t for *_, t in first.trace]
    assert best[0] == problem.straight_time and all(np.diff(best) < 0)
    assert first.solver_name == solvers.canonical_name(*solvers.resolve(name))


@pytest.mark.parametrize("name", ["sqp", "quasi-newton", "nlopt:LD_MMA", "scp"])
def test_gradient_solvers_run_on_the_papers_forward_differences(problem, name):
    exact = solve_one(problem, name, budget=300)
    fd = solve_one(problem, name, budget=300, gradient="fd")
    assert fd.status != "error", fd.message
    assert fd.nfev >= (problem.n + 1) * fd.ngev // 2         # the differences are counted evaluations
    assert fd.evaluation["mission_time"] == pytest.approx(exact.evaluation["mission_time"], rel=1e-5)


def _assert_status_rule(outcome, n):
    """converged only with budget to spare; at or near the budget, `budget` whatever the plugin said."""
    near = outcome.budget - outcome.nfev < slack(n, outcome.budget)
    assert outcome.status == "budget" or not near, (outcome.status, outcome.nfev)


@pytest.mark.parametrize("name", NAMES)
def test_a_tiny_budget_is_never_converged(problem, name):
    out = solve_one(problem, name, seed=3, budget=TINY)
    assert out.nfev <= TINY and out.status in ("budget", "converged"), out.message
    _assert_status_rule(out, problem.n)
    if out.status == "converged":            # only a run that stopped by its own test with budget to spare
        assert out.nfev < TINY - slack(problem.n, TINY)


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
