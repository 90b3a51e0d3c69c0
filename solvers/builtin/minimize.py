"""Adapter from scipy.optimize.minimize methods to plugin solve functions (shared by paper.py, scipy_family.py).

scipy.optimize is imported when a solve runs, not when the plugins are listed (the run's client lists them)."""
from importlib.metadata import version

import numpy as np

from roverbench.solvers.penalty import constraints_of
from roverbench.solvers.plugin import SolverResult

SCIPY_VERSION = f"scipy-{version('scipy')}"


def scipy_result(res, maxiter=None):
    """A scipy OptimizeResult as the plugins' SolverResult; one that did not succeed with `maxiter` (a cap the
    options set, not the budget) iterations done names that cap as its limit."""
    nit = int(res.get("nit", 0))
    capped = maxiter is not None and not res.success and nit >= maxiter
    return SolverResult(res.x, float(res.fun), bool(res.success), str(res.message), nit,
                        f"maxiter={maxiter}" if capped else "")


def slsqp_constraints(counted):
    """SLSQP's form of the keep-out constraints: -c(y) >= 0 with Jacobian -J (both counted)."""
    return {"type": "ineq", "fun": lambda y: -counted.c(y), "jac": lambda y: -counted.jac(y)}


def nonlinear_constraints(counted):
    """trust-constr's, COBYLA's and COBYQA's form: -inf <= c(y) <= 0 with the counted Jacobian."""
    from scipy.optimize import NonlinearConstraint

    return NonlinearConstraint(counted.c, -np.inf, 0.0, jac=counted.jac)


def minimize_solver(method, *, gradient, bounds, settings, hess=None, constraints=None):
    """A solve(objective, options, seed) running minimize(method); settings(options, objective) -> its options;
    constraints(objective.constraints) -> minimize's constraints, passed only when the problem has some."""

    def solve(objective, options, seed):
        from scipy.optimize import Bounds, minimize

        lo, hi = objective.bounds
        fun, jac = (objective.fg, True) if gradient else (objective.f, None)
        counted = constraints_of(objective)
        keep_out = {} if counted is None or constraints is None else {"constraints": constraints(counted)}
        library = settings(options, objective)
        res = minimize(fun, objective.x0, method=method, jac=jac, hess=hess() if hess else None,
                       bounds=Bounds(lo, hi) if bounds else None, options=library, **keep_out)
        cap = library.get("maxiter")
        return scipy_result(res, None if cap is None or cap >= objective.max_evals else cap)

    return solve
