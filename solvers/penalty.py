"""The penalty mode: any plugin without native constraint handling solves keep-out problems through a
sequence of quadratic penalties, each round warm-started from the last.

Round k minimizes f(y) + w_k * sum_i max(0, c_i(y))^2 (c in metres, w in s/m^2) with w_0 = W0 and
w_{k+1} = GROWTH * w_k, for at most ROUNDS rounds, until the round's point has max violation <=
problems.zones.FEASIBLE_VIOLATION. A quadratic penalty leaves a violation of about lambda / (2 w) (lambda
the constraint's multiplier, ~0.01-0.1 s/m here), so w ~ 1e2 reaches 1e-3 m. Every round's f and c go
through the counted objective, charged in its budget, and a round may use all that is left of it: a local
method ends its round by its own test, so no round cap cuts it short. A budget-driven method (Plugin.
budget_driven: annealing, evolution) would spend the whole budget in its first round, so it runs one round
at W_ONE, a weight whose violation estimate is within the tolerance.

Slope constraints (grade^2 - tan^2 theta_max, one per sample interval, after the zones' rows) are penalized
MARGIN_DEG tighter (theta_max - MARGIN_DEG), so that the violation a quadratic penalty leaves lands below
theta_max itself, and the rounds go on to SLOPE_ROUNDS: a round ends only at a point within the limit, so a
feasible answer comes back feasible.
"""
import functools
import math

import numpy as np

from roverbench.problems.zones.shapes import FEASIBLE_VIOLATION
from roverbench.solvers.plugin import BudgetExhausted, SolverResult, values_within_budget

W0 = 1e-2          # s/m^2: first weight, small enough that the first round finds the detour's side freely
GROWTH = 10.0
ROUNDS = 7         # W0 * GROWTH^6 = 1e4 s/m^2
W_ONE = 1e3        # s/m^2: a budget-driven method's one round (violation ~ lambda / (2 w) <= 5e-5 m)
MARGIN_DEG = 0.05  # deg: the slope rows are penalized this far below theta_max, ...
SLOPE_ROUNDS = 10  # ... with up to this many rounds (W0 * GROWTH^9 = 1e7): a grade's multiplier is ~10 s


def slope_margin(objective):
    """Per constraint row, what the penalty adds to c: 0 on zone rows, tan^2 theta - tan^2 (theta - MARGIN_DEG) on
    the slope rows (the last m - 1 rows when the vehicle has a slope limit)."""
    m = objective.constraints.m
    shift = np.zeros(m)
    theta = objective.description.vehicle.get("theta_max_deg")
    if theta is not None:
        rows = objective.description.m - 1
        shift[m - rows:] = math.tan(math.radians(theta)) ** 2 - math.tan(math.radians(theta - MARGIN_DEG)) ** 2
    return shift


def round_feasible(objective, c):
    """A round's point is done: zone rows within FEASIBLE_VIOLATION, slope rows (where shifted) at most 0."""
    shifted = slope_margin(objective) > 0
    return bool(np.all(c[~shifted] <= FEASIBLE_VIOLATION) and np.all(c[shifted] <= 0.0))


def constraints_of(objective):
    """The counted keep-out constraints a plugin may use: None without zones (and inside a penalty round)."""
    return getattr(objective, "constraints", None)


class _Penalized:
    """One round's view of the counted objective (the whole Objective protocol): the penalized value, no
    constraints, and what is left of the budget (the counted objective refuses past it)."""

    def __init__(self, objective, x0, weight):
        self.n, self.bounds, self.x0 = objective.n, objective.bounds, np.asarray(x0, dtype=float)
        self.description, self.reference, self.constraints = objective.description, objective.reference, None
        self.max_evals = max(1, math.ceil(objective.max_evals - objective.charged))
        self.weight, self.shift = weight, slope_margin(objective)
        self.best = (None, np.inf)          # the round's best penalized point, kept if the budget cuts the round
        self._objective, self._first = objective, (objective.nfev, objective.ngev)

    @property
    def nfev(self):
        return self._objective.nfev - self._first[0]

    @property
    def ngev(self):
        return self._objective.ngev - self._first[1]

    @property
    def exhausted(self):
        return self._objective.exhausted

    def f(self, y):
        violation = np.maximum(self._objective.constraints.c(y) + self.shift, 0.0)
        return self._keep(y, self._objective.f(y) + self.weight * float(violation @ violation))

    def f_batch(self, ys):
        """As many penalized values of the rows of ys as the budget allows (BudgetExhausted if none)."""
        return values_within_budget(self.f, np.asarray(ys, dtype=float))

    def fg(self, y):
        value, grad = self._objective.fg(y)
        violation = np.maximum(self._objective.constraints.c(y) + self.shift, 0.0)
        jac = self._objective.constraints.jac(y)
        penalized = self._keep(y, value + self.weight * float(violation @ violation))
        return penalized, grad + 2.0 * self.weight * (violation @ jac)

    def grad(self, y):
        return self.fg(y)[1]

    def compiled(self):
        """None: the compiled counted objective covers no problem with constraints."""
        return None

    def _keep(self, y, value):
        if value < self.best[1]:
            self.best = (np.array(y, dtype=float), value)
        return value


@functools.cache
def with_penalty(solve, budget_driven=False):
    """solve(objective, options, seed), unchanged without constraints, else through the penalty rounds (one
    round at W_ONE for a budget-driven method); one wrapper per solve function, so resolving a name twice gives
    equal plugins."""

    @functools.wraps(solve)
    def penalized(objective, options, seed):
        if constraints_of(objective) is None:
            return solve(objective, options, seed)
        rounds = SLOPE_ROUNDS if np.any(slope_margin(objective) > 0) else ROUNDS
        weights = (W_ONE,) if budget_driven else tuple(W0 * GROWTH ** k for k in range(rounds))
        return _rounds(solve, objective, options, seed, weights)

    return penalized


def _rounds(solve, objective, options, seed, weights):
    x, nit, messages, last = objective.x0, 0, [], None
    for k, weight in enumerate(weights):
        view = _Penalized(objective, x, weight)
        try:
            result = solve(view, dict(options), seed + k)
        except BudgetExhausted as exc:
            if view.best[0] is None:
                break
            # the budget is spent: the round's best point ends the run (the harness evaluates it, and charges it
            # when no counted call gave its value)
            last = SolverResult(view.best[0], view.best[1], False, f"round cut by the budget ({exc})", nit)
            x, messages = last.y, messages + [f"w={weight:g}: cut by the budget"]
            return _penalty_result(x, last.mission_time, last, messages, nit)
        if result is not None:
            x, nit, last = np.asarray(result.y, dtype=float), nit + int(result.nit or 0), result
            c = objective.constraints.c(x)
            messages.append(f"w={weight:g}: {max(0.0, float(np.max(c))):.3g}")
            if round_feasible(objective, c):
                break
    if last is None:
        raise BudgetExhausted("the budget ran out before a penalty round finished")
    return _penalty_result(x, objective.f(x), last, messages, nit)


def _penalty_result(x, value, last, messages, nit):
    return SolverResult(x, value, bool(last.success), f"quadratic penalty, {len(messages)} rounds "
                        f"(violation after each: {'; '.join(messages)}); last round: {last.message}", nit,
                        last.limit)
