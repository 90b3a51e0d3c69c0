"""`scp`: trust-region sequential convex programming (TrajOpt; Malyuta et al. 2021) with cvxpy.

Each step solves, in coordinates scaled by the bound width, the convex QP
    min_d  g.d + 1/2 d'Bd   s.t.  max(-r, lo - y) <= d <= min(r, hi - y)
(linearized objective, a damped-BFGS model B kept positive definite, bounds and a box trust region of
radius r as constraints). The ratio of actual to predicted decrease accepts the step and adapts r.
The QP is built once per solve with cvxpy Parameters (DPP), so each step only re-solves it (Clarabel).
Stops (Table 1): projected gradient below gtol, radius below xtol, maxiter steps, or the budget.
"""
from importlib.metadata import version

import cvxpy as cp
import numpy as np

from .plugin import Plugin, SolverError, SolverResult

DEFAULTS = {"radius": 0.1, "gtol": 1e-4, "xtol": 1e-10, "maxiter": 500, "eta": 0.1, "qp": "CLARABEL"}


class _Subproblem:
    """The convex step problem, parametrized by the gradient, the model's Cholesky factor and the step box."""

    def __init__(self, n, solver):
        self.solver = solver
        self.d = cp.Variable(n)
        self.g, self.lower, self.upper = cp.Parameter(n), cp.Parameter(n), cp.Parameter(n)
        self.factor = cp.Parameter((n, n))
        model = self.g @ self.d + 0.5 * cp.sum_squares(self.factor.T @ self.d)
        self.problem = cp.Problem(cp.Minimize(model), [self.d >= self.lower, self.d <= self.upper])

    def step(self, g, model, lower, upper):
        """The model's minimizer in the box and its predicted decrease."""
        self.g.value, self.lower.value, self.upper.value = g, lower, upper
        self.factor.value = np.linalg.cholesky(model)
        self.problem.solve(solver=self.solver, warm_start=True)
        if self.d.value is None:
            raise RuntimeError(f"QP subproblem: {self.problem.status}")
        d = np.clip(self.d.value, lower, upper)
        return d, -(g @ d + 0.5 * d @ model @ d)


def _damped_bfgs(model, s, change):
    """Powell's damped BFGS update: stays positive definite whatever the sign of s.change."""
    bs = model @ s
    sbs = s @ bs
    if sbs <= 0:
        return model
    theta = 1.0 if s @ change >= 0.2 * sbs else 0.8 * sbs / (sbs - s @ change)
    r = theta * change + (1 - theta) * bs
    return model + np.outer(r, r) / (s @ r) - np.outer(bs, bs) / sbs


def _solve(objective, options, seed):
    lo, hi = objective.bounds
    width = hi - lo
    u_lo, u_hi = np.zeros(objective.n), np.ones(objective.n)
    u = (objective.x0 - lo) / width
    value, grad = objective.fg(objective.x0)
    g = grad * width
    radius = options["radius"]
    model = np.eye(objective.n) * max(np.abs(g).max(), 1e-12) / radius
    qp = _Subproblem(objective.n, options["qp"])
    for it in range(1, options["maxiter"] + 1):
        y = lo + u * width
        if np.abs(y - np.clip(y - grad, lo, hi)).max() < options["gtol"]:
            return SolverResult(y, value, True, "projected gradient below gtol", it - 1)
        d, predicted = qp.step(g, model, np.maximum(-radius, u_lo - u), np.minimum(radius, u_hi - u))
        if predicted <= 0 or not np.any(d):
            return SolverResult(y, value, True, "the model predicts no decrease", it - 1)
        trial_value, trial_grad = objective.fg(np.clip(lo + (u + d) * width, lo, hi))
        model = _damped_bfgs(model, d, trial_grad * width - g)
        rho = (value - trial_value) / predicted
        if rho > options["eta"]:
            u, value, grad, g = u + d, trial_value, trial_grad, trial_grad * width
        if rho < 0.25:
            radius = 0.25 * np.abs(d).max()
        elif rho > 0.75 and np.abs(d).max() >= 0.99 * radius:
            radius = min(2.0 * radius, 1.0)
        if radius < options["xtol"]:
            return SolverResult(lo + u * width, value, True, "trust radius below xtol", it)
    return SolverResult(lo + u * width, value, False, "maxiter reached", options["maxiter"])


def _check(options):
    if options["qp"] not in cp.installed_solvers():
        raise SolverError(f"scp qp={options['qp']!r} is not installed; have {', '.join(cp.installed_solvers())}")
    if not (0 < options["radius"] <= 1 and 0 < options["eta"] < 0.25):
        raise SolverError("scp needs 0 < radius <= 1 and 0 < eta < 0.25")
    return {}


PLUGINS = [Plugin("scp", "cvxpy", _solve, uses_gradient=True, handles_bounds=True, options=DEFAULTS,
                  version=f"1/cvxpy-{version('cvxpy')}", specialize=_check,
                  doc="trust-region sequential convex programming, damped-BFGS QP model, Clarabel")]
