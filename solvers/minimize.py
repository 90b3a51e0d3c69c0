"""Adapter from scipy.optimize.minimize methods to plugin solve functions (shared by paper.py, scipy_family.py)."""
from importlib.metadata import version

from scipy.optimize import Bounds, minimize

from .plugin import SolverResult

SCIPY_VERSION = f"scipy-{version('scipy')}"


def scipy_result(res):
    """A scipy OptimizeResult as the plugins' SolverResult."""
    return SolverResult(res.x, float(res.fun), bool(res.success), str(res.message), int(res.get("nit", 0)))


def minimize_solver(method, *, gradient, bounds, settings, hess=None):
    """A solve(objective, options, seed) running minimize(method); settings(options, objective) -> its options."""

    def solve(objective, options, seed):
        lo, hi = objective.bounds
        fun, jac = (objective.fg, True) if gradient else (objective.f, None)
        res = minimize(fun, objective.x0, method=method, jac=jac, hess=hess() if hess else None,
                       bounds=Bounds(lo, hi) if bounds else None, options=settings(options, objective))
        return scipy_result(res)

    return solve
