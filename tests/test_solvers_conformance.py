"""Every registered plugin, through the harness on a small problem: within budget, feasible when it
handles bounds, deterministic for a fixed seed, never worse than its start, a monotone trace."""
import numpy as np
import pytest

from roverbench import problems
from roverbench import solvers
from roverbench.bench.solve import solve_one
from roverbench.problems import reference_cache

BUDGET = 90          # function evaluations: enough for every plugin to move, small enough to be fast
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
    assert first.status in ("ok", "failed"), first.message
    assert 0 < first.nfev <= BUDGET and first.ngev <= BUDGET
    assert first.evaluation["mission_time"] <= problem.straight_time
    if plugin.handles_bounds:
        assert first.evaluation["bound_violation"] == 0.0
    assert again.y == first.y and again.nfev == first.nfev
    best = [t for _, _, t in first.trace]
    assert best[0] == problem.straight_time and all(np.diff(best) < 0)
    assert first.solver_name == solvers.canonical_name(*solvers.resolve(name))


@pytest.mark.parametrize("name", ["sqp", "quasi-newton", "nlopt:LD_MMA", "scp"])
def test_gradient_solvers_run_on_the_papers_forward_differences(problem, name):
    exact = solve_one(problem, name, budget=300)
    fd = solve_one(problem, name, budget=300, gradient="fd")
    assert fd.status != "error", fd.message
    assert fd.nfev >= (problem.n + 1) * fd.ngev // 2         # the differences are counted evaluations
    assert fd.evaluation["mission_time"] == pytest.approx(exact.evaluation["mission_time"], rel=1e-5)
