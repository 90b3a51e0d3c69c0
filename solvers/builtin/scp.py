"""`scp`: trust-region sequential convex programming (TrajOpt; Malyuta et al. 2021) with cvxpy.

Each step solves, in coordinates scaled by the bound width, the convex QP
    min_d  g.d + 1/2 d'Bd   s.t.  max(-r, lo - y) <= d <= min(r, hi - y)
(linearized objective, a damped-BFGS model B kept positive definite, bounds and a box trust region of
radius r as constraints). The ratio of actual to predicted decrease accepts the step and adapts r.
The QP is built once per solve with cvxpy Parameters (DPP), so each step only re-solves it (Clarabel); cvxpy is
imported on first use, so listing the plugins or running grids without scp costs nothing.
Stops (Table 1): projected gradient below gtol, radius below xtol, maxiter steps, or the budget.
With keep-out constraints it is SL1QP: the QP gains the elastic rows c + J d <= s, s >= 0 and mu * sum(s), steps
are judged on the merit f + mu * sum max(0, c), B models the Lagrangian (the QP's multipliers), and the
gradient test is the Lagrangian's at a feasible point; mu grows when the model is stuck at an infeasible point.
"""
from importlib.metadata import version

import numpy as np

from roverbench.problems.zones.shapes import FEASIBLE_VIOLATION
from roverbench.solvers.penalty import constraints_of
from roverbench.solvers.plugin import Plugin, SolverError, SolverResult

MU0, MU_GROWTH, MU_MAX = 1.0, 10.0, 1e6     # l1 merit weight [s per unit of c, s/m for zones]: start, growth, cap
DEFAULTS = {"radius": 0.1, "gtol": 1e-4, "xtol": 1e-10, "maxiter": 500, "eta": 0.1, "qp": "CLARABEL"}


class _Subproblem:
    """The convex step problem, parametrized by the gradient, the model's Cholesky factor and the step box; with
    m keep-out constraints also by their values c, scaled Jacobian J and penalty weight mu (elastic rows)."""

    def __init__(self, n, m, solver):
        import cvxpy as cp
        self.solver = solver
        self.d = cp.Variable(n)
        self.g, self.lower, self.upper = cp.Parameter(n), cp.Parameter(n), cp.Parameter(n)
        self.factor = cp.Parameter((n, n))
        model = self.g @ self.d + 0.5 * cp.sum_squares(self.factor.T @ self.d)
        constraints = [self.d >= self.lower, self.d <= self.upper]
        if m:
            self.c, self.jac, self.mu = cp.Parameter(m), cp.Parameter((m, n)), cp.Parameter(nonneg=True)
            slack = cp.Variable(m, nonneg=True)
            self.linearized = self.c + self.jac @ self.d <= slack
            model = model + self.mu * cp.sum(slack)
            constraints.append(self.linearized)
        self.problem = cp.Problem(cp.Minimize(model), constraints)

    def step(self, g, model, lower, upper, c, jac, mu):
        """The model's minimizer in the box, the predicted decrease of the merit f + mu sum max(0, c), and the
        multipliers of the linearized constraints (empty without them)."""
        self.g.value, self.lower.value, self.upper.value = g, lower, upper
        self.factor.value = np.linalg.cholesky(model)
        if len(c):
            self.c.value, self.jac.value, self.mu.value = c, jac, mu
        self.problem.solve(solver=self.solver, warm_start=True)
        if self.d.value is None:
            raise RuntimeError(f"QP subproblem: {self.problem.status}")
        d = np.clip(self.d.value, lower, upper)
        violation = mu * (_violation(c) - _violation(c + jac @ d))
        multipliers = np.maximum(self.linearized.dual_value, 0.0) if len(c) else c
        return d, violation - (g @ d + 0.5 * d @ model @ d), multipliers


def _violation(c):
    """Sum of the constraint violations (0 without constraints)."""
    return np.maximum(c, 0.0).sum()


def _linearize(objective, y):
    """(c, dc/dy) at y through the counted constraints, or empty without keep-out zones."""
    counted = constraints_of(objective)
    if counted is None:
        return np.empty(0), np.empty((0, objective.n))
    return counted.c(y), counted.jac(y)


def _lagrangian(grad, multipliers, jac):
    """Gradient of the Lagrangian f + multipliers.c (the objective's without constraints)."""
    return grad + multipliers @ jac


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
    c, jac = _linearize(objective, objective.x0)
    multipliers, mu = np.zeros(len(c)), MU0
    g = grad * width
    radius = options["radius"]
    model = np.eye(objective.n) * max(np.abs(g).max(), 1e-12) / radius
    qp = _Subproblem(objective.n, len(c), options["qp"])
    for it in range(1, options["maxiter"] + 1):
        y = lo + u * width
        feasible = c.max(initial=-np.inf) <= FEASIBLE_VIOLATION
        if feasible and np.abs(y - np.clip(y - _lagrangian(grad, multipliers, jac), lo, hi)).max() < options["gtol"]:
            return SolverResult(y, value, True, "projected gradient below gtol", it - 1)
        d, predicted, step_multipliers = qp.step(g, model, np.maximum(-radius, u_lo - u),
                                                 np.minimum(radius, u_hi - u), c, jac * width, mu)
        if predicted <= 0 or not np.any(d):
            if not feasible and mu < MU_MAX:        # stationary for the merit but infeasible: weigh c more
                mu *= MU_GROWTH
                continue
            return SolverResult(y, value, True, "the model predicts no decrease", it - 1)
        multipliers = step_multipliers
        trial_y = np.clip(lo + (u + d) * width, lo, hi)
        trial_value, trial_grad = objective.fg(trial_y)
        trial_c, trial_jac = _linearize(objective, trial_y)
        change = _lagrangian(trial_grad, multipliers, trial_jac) * width - _lagrangian(grad, multipliers, jac) * width
        model = _damped_bfgs(model, d, change)
        rho = (value + mu * _violation(c) - trial_value - mu * _violation(trial_c)) / predicted
        if rho > options["eta"]:
            u, value, grad, g, c, jac = u + d, trial_value, trial_grad, trial_grad * width, trial_c, trial_jac
        if rho < 0.25:
            radius = 0.25 * np.abs(d).max()
        elif rho > 0.75 and np.abs(d).max() >= 0.99 * radius:
            radius = min(2.0 * radius, 1.0)
        if radius < options["xtol"]:
            return SolverResult(lo + u * width, value, True, "trust radius below xtol", it)
    return SolverResult(lo + u * width, value, False, "maxiter reached", options["maxiter"],
                        f"maxiter={options['maxiter']}")


def _check(options):
    import cvxpy as cp
    if options["qp"] not in cp.installed_solvers():
        raise SolverError(f"scp qp={options['qp']!r} is not installed; have {', '.join(cp.installed_solvers())}")
    if not (0 < options["radius"] <= 1 and 0 < options["eta"] < 0.25):
        raise SolverError("scp needs 0 < radius <= 1 and 0 < eta < 0.25")
    return {}


PLUGINS = [Plugin("scp", "cvxpy", _solve, uses_gradient=True, handles_bounds=True, handles_constraints=True,
                  options=DEFAULTS, version=f"1/cvxpy-{version('cvxpy')}", specialize=_check,
                  doc="trust-region sequential convex programming, damped-BFGS QP model, Clarabel")]
