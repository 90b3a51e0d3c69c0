"""The penalty mode: any plugin without native constraint handling solves keep-out problems through a
sequence of quadratic penalties, each round warm-started from the last.

Round k minimizes f(y) + w_k * sum_i max(0, c_i(y))^2 (c in metres, w in s/m^2) with w_0 = W0 and
w_{k+1} = GROWTH * w_k, for at most ROUNDS rounds, until the round's point has max violation <=
problems.zones.FEASIBLE_VIOLATION. A quadratic penalty leaves a violation of about lambda / (2 w) (lambda
the constraint's multiplier, ~0.01-0.1 s/m here), so w ~ 1e2 reaches 1e-3 m. Every round's f and c go
through the counted objective; a round gets an equal share of what is left of the budget.
"""
import functools

import numpy as np

from roverbench.problems.zones.shapes import FEASIBLE_VIOLATION
from roverbench.solvers.plugin import BudgetExhausted, SolverResult

W0 = 1e-2          # s/m^2: first weight, small enough that the first round finds the detour's side freely
GROWTH = 10.0
ROUNDS = 7         # W0 * GROWTH^6 = 1e4 s/m^2


def constraints_of(objective):
    """The counted keep-out constraints a plugin may use: None without zones (and inside a penalty round)."""
    return getattr(objective, "constraints", None)


class _Penalized:
    """One round's view of the counted objective: the penalized value, no constraints, its budget share."""

    def __init__(self, objective, x0, weight, max_evals):
        self.n, self.bounds, self.x0 = objective.n, objective.bounds, np.asarray(x0, dtype=float)
        self.description, self.reference, self.constraints = objective.description, objective.reference, None
        self.max_evals, self.weight = max(1, max_evals), weight
        self.best = (None, np.inf)          # the round's best penalized point, kept if the round is cut
        self._objective, self._first = objective, objective.nfev

    @property
    def nfev(self):
        return self._objective.nfev - self._first

    def _spend(self):
        if self.nfev >= self.max_evals:
            raise _RoundSpent

    def f(self, y):
        self._spend()
        violation = np.maximum(self._objective.constraints.c(y), 0.0)
        return self._keep(y, self._objective.f(y) + self.weight * float(violation @ violation))

    def fg(self, y):
        self._spend()
        value, grad = self._objective.fg(y)
        violation = np.maximum(self._objective.constraints.c(y), 0.0)
        jac = self._objective.constraints.jac(y)
        penalized = self._keep(y, value + self.weight * float(violation @ violation))
        return penalized, grad + 2.0 * self.weight * (violation @ jac)

    def _keep(self, y, value):
        if value < self.best[1]:
            self.best = (np.array(y, dtype=float), value)
        return value

    def grad(self, y):
        return self.fg(y)[1]


class _RoundSpent(BudgetExhausted):
    """A round used up its share of the budget (a BudgetExhausted, so plugins that catch it end cleanly)."""


@functools.cache
def with_penalty(solve):
    """solve(objective, options, seed), unchanged without constraints, else through the penalty rounds
    (one wrapper per solve function, so resolving a name twice gives equal plugins)."""

    def penalized(objective, options, seed):
        if constraints_of(objective) is None:
            return solve(objective, options, seed)
        return _rounds(solve, objective, options, seed)

    return penalized


def _rounds(solve, objective, options, seed):
    x, weight, nit, messages, last = objective.x0, W0, 0, [], None
    for k in range(ROUNDS):
        left = objective.max_evals - objective.nfev
        view = _Penalized(objective, x, weight, left // (ROUNDS - k))
        try:
            result = solve(view, dict(options), seed + k)
        except BudgetExhausted as exc:
            if objective.exhausted or view.best[0] is None:
                break
            result = SolverResult(view.best[0], view.best[1], False, f"round cut at its budget share ({exc})", 0)
        if result is not None:
            x, nit, last = np.asarray(result.y, dtype=float), nit + int(result.nit or 0), result
            violation = max(0.0, float(np.max(objective.constraints.c(x))))
            messages.append(f"w={weight:g}: {violation:.3g} m")
            if violation <= FEASIBLE_VIOLATION:
                break
        weight *= GROWTH
    if last is None:
        raise BudgetExhausted("the budget ran out before a penalty round finished")
    value = objective.f(x)
    return SolverResult(x, value, bool(last.success), f"quadratic penalty, {len(messages)} rounds "
                        f"(violation after each: {'; '.join(messages)}); last round: {last.message}", nit)
