"""`cma-es`: pycma's CMA-ES with IPOP restarts, through roverbench's counted objective (ask/tell on f_batch).

Each restart doubles the population and starts from the best point so far; CMA-ES's own stopping tests
end a restart, never the run, so the budget is the limit, as for every roverbench solver. The waypoints
are scaled to [0, 1] by the bounds (pycma's bounded transformation keeps them inside).
"""
from importlib.metadata import version

import numpy as np

from roverbench.solvers import BudgetExhausted, Plugin, SolverError, SolverResult

# plugin revision / library version: a new release is a new cell. Read from the package metadata: pycma is
# imported only when a solve runs, so listing the plugins (every worker does) costs nothing.
VERSION = f"1/cma-{version('cma')}"


def _solve(objective, options, seed):
    import cma

    lo, hi = objective.bounds
    width = hi - lo
    best_u, best_value = (objective.x0 - lo) / width, objective.f(objective.x0)
    popsize, restarts, rng = None, 0, np.random.default_rng(seed)
    while objective.nfev < objective.max_evals:
        settings = {"bounds": [0.0, 1.0], "seed": int(rng.integers(1, 2**31)),   # pycma reads 0 as "random"
                    "maxfevals": objective.max_evals - objective.nfev, "verbose": -9}
        if popsize is not None:
            settings["popsize"] = popsize
        es = cma.CMAEvolutionStrategy(best_u, options["sigma0"], settings)
        try:
            while not es.stop():
                candidates = es.ask()
                values = objective.f_batch(lo + np.asarray(candidates) * width)   # what the budget allows
                if len(values) < len(candidates):
                    break
                es.tell(candidates, values.tolist())
        except BudgetExhausted:
            break
        if es.result.fbest < best_value:
            best_u, best_value = np.asarray(es.result.xbest), float(es.result.fbest)
        popsize, restarts = 2 * es.popsize, restarts + 1
    return SolverResult(lo + best_u * width, best_value, False, f"budget spent over {restarts} CMA-ES run(s)",
                        restarts)


def _check(options):
    if not 0 < options["sigma0"] <= 1:
        raise SolverError("cma-es needs 0 < sigma0 <= 1 (a fraction of the bounds' width)")
    return {}


PLUGINS = [Plugin("cma-es", "cma", _solve, uses_gradient=False, handles_bounds=True, stochastic=True,
                  options={"sigma0": 0.2}, version=VERSION, evals_per_n=3000, specialize=_check,
                  doc="CMA-ES with IPOP restarts (pycma), budget-limited")]
