"""The counted objective a plugin receives: counts f and g, enforces the budget, keeps the anytime trace.

Values are the true mission time (nothing is penalised); a point outside the bounds is evaluated but
is not feasible, so it never enters the best point or the trace. The plugin sees the problem only as a
read-only description (data, nothing callable): every evaluation it benefits from goes through here.
"""
import math
import time

import numpy as np

from roverbench.problems.description import describe
from roverbench.problems.problem import forward_differences
from roverbench.solvers import BudgetExhausted

GRADIENTS = ("exact", "fd")


class ObjectiveError(ValueError):
    """A plugin asked for a non-finite point, or the objective came out non-finite."""


class CountedConstraints:
    """The problem's keep-out constraints behind a meter: .m, .c(y) (c <= 0 feasible), .jac(y) of shape
    (m, n), counted as .ncev and .ncgev; with gradient="fd" a Jacobian is n forward differences of c,
    each counted in ncev. Not limited by the budget (which counts objective values)."""

    def __init__(self, problem, gradient, point):
        self.m, self.ncev, self.ncgev = problem.n_constraints, 0, 0
        self._problem, self._gradient, self._point = problem, gradient, point

    def c(self, y):
        """Constraint values at y (counted)."""
        self.ncev += 1
        return self._problem.constraints(self._point(y))

    def jac(self, y):
        """Jacobian at y: exact, or forward differences through the counted c (counted)."""
        y = self._point(y)
        self.ncgev += 1
        if self._gradient == "fd":
            return forward_differences(self.c, y, self.c(y), *self._problem.bounds).T
        return self._problem.constraints_jac(y)


class CountedObjective:
    """problem's mission time behind a meter: .f .grad .fg, .nfev .ngev, .trace, .best(), .iterates,
    .exhausted (the budget refused a request at least once), .description, .reference.

    Counting rules: every value counts one evaluation, except the start point's (counted once, by start())
    and the value inside a gradient at the point of the last counted value (not counted again). With
    gradient="fd" a gradient is n forward differences through the counted value, so each counts.
    """

    def __init__(self, problem, max_evals, *, gradient="exact", record_iterates=False, reference=None):
        if gradient not in GRADIENTS:
            raise ObjectiveError(f"gradient must be one of {', '.join(GRADIENTS)}, got {gradient!r}")
        if isinstance(max_evals, bool) or not isinstance(max_evals, (int, np.integer)) or max_evals < 1:
            raise ObjectiveError(f"budget must be a positive integer, got {max_evals!r}")
        self._problem = problem
        self.description = describe(problem)
        self.reference = reference
        self.constraints = CountedConstraints(problem, gradient, self._point) if problem.n_constraints else None
        self.n = problem.n
        self.bounds = tuple(np.array(b, dtype=float) for b in problem.bounds)
        self.x0 = np.array(problem.straight_line(), dtype=float)
        self.max_evals = int(max_evals)
        self.gradient = gradient
        self.nfev = self.ngev = 0
        self.exhausted = False
        self.trace = []
        self.iterates = [] if record_iterates else None
        self._best = (None, np.inf)
        self._start = self._last = (None, None)     # (y bytes, value) of the start point and the last value
        self._clock = time.perf_counter()

    def start(self):
        """Start the clock and count the start point's value once (the trace begins there)."""
        self._clock = time.perf_counter()
        key = self.x0.tobytes()
        self._start = (key, self._count_value(self.x0, None, key))

    def f(self, y):
        """Mission time at y (counted)."""
        y = self._point(y)
        key = y.tobytes()
        return self._start[1] if key == self._start[0] else self._count_value(y, None, key)

    def f_batch(self, ys):
        """Mission times of the rows of ys, as many as the budget allows (counted, in order): an array of
        length k <= len(ys); k < len(ys) says the budget ran out (and .exhausted is set). For ask/tell
        population methods; BudgetExhausted only when not even one row fits."""
        ys = np.asarray(ys, dtype=float)
        if ys.ndim != 2 or ys.shape[1] != self.n:
            raise ObjectiveError(f"f_batch needs an array of shape (k, {self.n}), got shape {ys.shape}")
        values = []
        for y in ys:
            try:
                values.append(self.f(y))
            except BudgetExhausted:
                if not values:
                    raise
                break
        return np.array(values)

    def grad(self, y):
        """Gradient at y: exact adjoint or forward differences, per the gradient mode (counted)."""
        return self.fg(y)[1]

    def fg(self, y):
        """(mission time, gradient) at y (counted)."""
        y = self._point(y)
        self._check_budget(self.ngev, "gradient")
        key = y.tobytes()
        value = next((v for k, v in (self._start, self._last) if k == key), None)
        if self.gradient == "fd":
            value = self._count_value(y, None, key) if value is None else value
            self.ngev += 1
            return value, self._forward_differences(y, value)
        if value is None:
            self._check_budget(self.nfev, "function")
            value, gradient = self._problem.value_and_grad(y)
            self.ngev += 1
            self._count_value(y, value, key)
            return value, gradient
        self.ngev += 1
        return value, self._problem.value_and_grad(y)[1]

    def best(self):
        """(y, mission time) of the best feasible point evaluated so far; (None, inf) before any."""
        return self._best

    def _forward_differences(self, y, f0):
        return forward_differences(lambda shifted: self._count_value(shifted, None), y, f0, *self.bounds)

    def _point(self, y):
        y = np.asarray(y, dtype=float).reshape(-1)          # no copy: only copies are kept (best, iterates)
        if y.shape != (self.n,) or not math.isfinite(y.sum()):     # a NaN or inf makes the sum non-finite
            raise ObjectiveError(f"the solver asked for the objective at a bad point {y!r}")
        return y

    def _check_budget(self, count, what):
        if count >= self.max_evals:
            self.exhausted = True
            raise BudgetExhausted(f"{what} evaluation budget of {self.max_evals} exhausted")

    def _count_value(self, y, value, key=None):
        """Count one evaluation at y (computing it unless given) and update best, trace, and, unless it is a
        forward-difference probe (key None), the iterates and the last value."""
        if value is None:
            self._check_budget(self.nfev, "function")
            value = self._problem.mission_time(y)
        value = float(value)
        if not math.isfinite(value):
            raise ObjectiveError(f"the objective returned {value} at y = {y.tolist()}")
        self.nfev += 1
        lo, hi = self.bounds
        if value < self._best[1] and np.all(y >= lo) and np.all(y <= hi) and (
                self.constraints is None or self._problem.feasible(y)):
            self._best = (y.copy(), value)
            self.trace.append((self.nfev, self.ngev, time.perf_counter() - self._clock, value))
        if key is not None:
            if self.iterates is not None:
                self.iterates.append((y.tolist(), value))
            self._last = (key, value)
        return value
