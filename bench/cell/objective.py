"""The counted objective a plugin receives: counts f and g, enforces the budget, keeps the anytime trace.

Values are the true mission time (nothing is penalised); a point outside the bounds is evaluated but
is not feasible, so it never enters the best point or the trace. The plugin sees the problem only as a
read-only description (data, nothing callable): every evaluation it benefits from goes through here, or
through the compiled counted objective (compiled(), solvers/compiled.py) that keeps the same counts.
Every counted call (values, gradients, constraints) is timed: objective_time, against the solve's wall time.
The budget is one number in one unit: `charged`, the calls weighted by their declared charges (charges.py),
refused once it reaches max_evals, so a cell's charged total stays within the budget plus one call.
"""
import collections
import functools
import math
import time

import numpy as np

from roverbench.bench.cell.charges import charges
from roverbench.bench.grid.gradients import GRADIENTS
from roverbench.problems.description import describe
from roverbench.problems.problem import forward_differences
from roverbench.solvers import BudgetExhausted
from roverbench.solvers import compiled as compiled_kernel
from roverbench.solvers.compiled import (
    BEST,
    EXHAUSTED,
    HAS_START,
    LAST,
    LIVE,
    MAX_EVALS,
    NFEV,
    NTRACE,
    SECONDS,
    START_CLOCK,
    START_VALUE,
    ObjectiveError,
)
from roverbench.solvers.plugin import values_within_budget

__all__ = ["CountedConstraints", "CountedObjective", "ObjectiveError", "TracePoint"]

TracePoint = collections.namedtuple("TracePoint", ["nfev", "ngev", "charged", "seconds", "best"])
TracePoint.__doc__ = "One improvement of the best feasible value: the counts and charge then, its time and value."


def _timed(method):
    """The method, its time added to the objective's objective_time (the time inside counted calls; a
    constraint meter adds to its owning objective's)."""
    @functools.wraps(method)
    def timed(self, *args):
        entered = time.perf_counter()
        try:
            return method(self, *args)
        finally:
            getattr(self, "_owner", self)._seconds += time.perf_counter() - entered
    return timed


class CountedConstraints:
    """The problem's keep-out constraints behind a meter: .m, .c(y) (c <= 0 feasible), .jac(y) of shape
    (m, n), counted as .ncev and .ncgev and charged in the owner's budget; with gradient="fd" a Jacobian is
    n forward differences of c, each counted in ncev."""

    def __init__(self, problem, gradient, owner):
        self.m, self.ncev, self.ncgev = problem.n_constraints, 0, 0
        self._problem, self._gradient, self._owner = problem, gradient, owner

    @_timed
    def c(self, y):
        """Constraint values at y (counted)."""
        return self._c(self._owner._point(y))

    @_timed
    def jac(self, y):
        """Jacobian at y: exact, or forward differences through the counted c (counted)."""
        y = self._owner._point(y)
        if self._gradient == "fd":
            self.ncgev += 1
            return forward_differences(self._c, y, self._c(y), *self._problem.bounds).T
        self._owner._check_budget("constraint Jacobian")
        self.ncgev += 1
        return self._problem.constraints_jac(y)

    def _c(self, y):
        self._owner._check_budget("constraint")
        self.ncev += 1
        return self._problem.constraints(y)


def _folded(attribute, doc):
    """A read-only property of CountedObjective: `attribute`, after a live compiled handle is folded in."""
    def get(self):
        self._fold()
        return getattr(self, attribute)
    return property(get, doc=doc)


class CountedObjective:
    """problem's mission time behind a meter: .f .grad .fg, .nfev .ngev, .trace, .best(), .iterates,
    .exhausted (the budget refused a request at least once), .objective_time, .compiled(), .description,
    .reference.

    Counting rules: every value counts one evaluation, except the start point's (counted once, by start())
    and the value inside a gradient at the point of the last counted value (not counted again). With
    gradient="fd" a gradient is n forward differences through the counted value, so each counts. A call is
    refused (BudgetExhausted) once `charged` has reached max_evals.
    """

    def __init__(self, problem, max_evals, *, gradient="exact", record_iterates=False, reference=None):
        if gradient not in GRADIENTS:
            raise ObjectiveError(f"gradient must be one of {', '.join(GRADIENTS)}, got {gradient!r}")
        if isinstance(max_evals, bool) or not isinstance(max_evals, (int, np.integer)) or max_evals < 1:
            raise ObjectiveError(f"budget must be a positive integer, got {max_evals!r}")
        self._problem = problem
        self.description = describe(problem)
        self.reference = reference
        self.constraints = CountedConstraints(problem, gradient, self) if problem.n_constraints else None
        self.n = problem.n
        self.bounds = tuple(np.array(b, dtype=float) for b in problem.bounds)
        self.x0 = np.array(problem.straight_line(), dtype=float)
        self.max_evals = int(max_evals)
        self.gradient = gradient
        self.charges = charges(problem.vehicle.MODEL, problem.n, gradient)
        self._nfev = self.ngev = 0
        self._exhausted = False
        self._trace = []
        self.iterates = [] if record_iterates else None
        self._best = (None, np.inf)
        self._start = self._last = (None, None)     # (y bytes, value) of the start point and the last value
        self._clock = time.perf_counter()
        self._seconds = 0.0                          # time inside counted calls
        self._handle, self._live = None, False       # the compiled handle (False: not covered); is it live
        self._handed_nfev, self._tampered = 0, ""     # nfev when the handle went out; what a plugin changed in it
        self._handed_limit = 0                       # the value count the handle may reach (its budget)

    nfev = _folded("_nfev", "Values counted so far.")
    exhausted = _folded("_exhausted", "The budget refused a request at least once.")
    tampered = _folded("_tampered", '"" unless a compiled plugin changed the handle\'s harness fields (then what it '
                       "changed: the solve is an error, status.judge).")
    trace = _folded("_trace", "TracePoint (nfev, ngev, charged, seconds since start, best feasible value) at each "
                              "improvement.")
    objective_time = _folded("_seconds", "Seconds spent inside counted calls (values, gradients, constraints), the "
                                         "start point's included.")

    @property
    def charged(self):
        """The budget spent, in value evaluations: values, gradients and constraint calls at their charges."""
        self._fold()
        return self._charged_now()

    def _charged_now(self):
        c = self.charges
        spent = self._nfev + c.gradient * self.ngev
        if self.constraints is not None:
            spent += c.constraint * self.constraints.ncev + c.jacobian * self.constraints.ncgev
        return spent

    def start(self):
        """Start the clock and count the start point's value once (the trace begins there)."""
        self._clock = entered = time.perf_counter()
        key = self.x0.tobytes()
        self._start = (key, self._count_value(self.x0, None, key))
        self._seconds += time.perf_counter() - entered

    @_timed
    def f(self, y):
        """Mission time at y (counted)."""
        return self._f(y)

    @_timed
    def f_batch(self, ys):
        """Mission times of the rows of ys, as many as the budget allows (counted, in order): an array of
        length k <= len(ys); k < len(ys) says the budget ran out (and .exhausted is set). For ask/tell
        population methods; BudgetExhausted only when not even one row fits."""
        ys = np.asarray(ys, dtype=float)
        if ys.ndim != 2 or ys.shape[1] != self.n:
            raise ObjectiveError(f"f_batch needs an array of shape (k, {self.n}), got shape {ys.shape}")
        return values_within_budget(self._f, ys)

    def grad(self, y):
        """Gradient at y: exact adjoint or forward differences, per the gradient mode (counted)."""
        return self.fg(y)[1]

    @_timed
    def fg(self, y):
        """(mission time, gradient) at y (counted)."""
        return self._fg(self._point(y))

    def count_returned(self, y, value):
        """The plugin's returned point when it beats every evaluated point (so no counted call gave it):
        charged as one value, past the budget if need be (the one call the rule allows), and in the trace when
        feasible. Nothing when it is the start point or the last one evaluated."""
        self._fold()
        y = self._point(y)
        key = y.tobytes()
        if key not in (self._start[0], self._last[0]):
            self._count_value(y, value, key)

    def best(self):
        """(y, mission time) of the best feasible point evaluated so far; (None, inf) before any."""
        self._fold()
        return self._best

    def compiled(self):
        """The handle a compiled plugin passes to compiled_objective.counted_value, live (counting for this
        objective) until the next Python-side call on it; None where the compiled kernel does not cover the
        problem (constraints, a vehicle model other than seed and exact) or iterates are recorded."""
        self._fold()
        if self._handle is None:
            covered = self.iterates is None and compiled_kernel.handle_for(self._problem, self.max_evals)
            self._handle = covered or False
        if not self._handle:
            return None
        counts, values = self._handle.counts, self._handle.values
        self._handed_limit = self._nfev + max(0, math.ceil(self.max_evals - self._charged_now()))
        counts[[NFEV, MAX_EVALS, EXHAUSTED, NTRACE, LIVE, HAS_START]] = (
            self._nfev, self._handed_limit, self._exhausted, 0, 1, self._start[0] is not None)
        values[[START_CLOCK, SECONDS, BEST, LAST]] = self._clock, 0.0, self._best[1], np.nan
        values[START_VALUE] = np.nan if self._start[1] is None else self._start[1]
        self._handle.x0[:] = self.x0
        self._handle.audit[0] = self._handed_nfev = self._nfev
        self._live = True
        return self._handle

    def _fold(self):
        """Retire a live compiled handle: its counts, time, best point, trace and last value become this one's."""
        if not self._live:
            return
        self._live = False
        handle = self._handle
        counts, values = handle.counts, handle.values
        counts[LIVE] = 0
        changed = compiled_kernel.tampering(handle, self._handed_nfev, self._handed_limit, self.x0,
                                            self._problem.bounds)
        self._tampered = self._tampered or changed
        other = self._charged_now() - self._nfev      # what the values inside the handle did not change
        self._nfev = max(int(counts[NFEV]), int(handle.audit[0]))      # changed or not, charge the most
        self._exhausted = self._exhausted or bool(counts[EXHAUSTED])
        self._seconds += float(values[SECONDS])
        k = 0 if changed else int(counts[NTRACE])       # a changed handle's trace and best are not taken
        if k:
            self._best = (handle.best_y.copy(), float(handle.trace_value[k - 1]))
            self._trace.extend(TracePoint(nfev, self.ngev, nfev + other, seconds, value) for nfev, seconds, value in
                               zip(handle.trace_nfev[:k].tolist(), handle.trace_time[:k].tolist(),
                                   handle.trace_value[:k].tolist()))
        if not changed and values[LAST] == values[LAST]:
            self._last = (handle.last_y.tobytes(), float(values[LAST]))

    def _f(self, y):
        if self._live:
            self._fold()
        y = self._point(y)
        key = y.tobytes()
        return self._start[1] if key == self._start[0] else self._count_value(y, None, key)

    def _fg(self, y):
        if self._live:
            self._fold()
        self._check_budget("gradient")
        key = y.tobytes()
        value = next((v for k, v in (self._start, self._last) if k == key), None)
        if self.gradient == "fd":
            value = self._count_value(y, None, key) if value is None else value
            self.ngev += 1
            return value, self._forward_differences(y, value)
        if value is None:
            value, gradient = self._problem.value_and_grad(y)
            self.ngev += 1
            self._count_value(y, value, key)
            return value, gradient
        self.ngev += 1
        return value, self._problem.value_and_grad(y)[1]

    def _forward_differences(self, y, f0):
        return forward_differences(lambda shifted: self._count_value(shifted, None), y, f0, *self.bounds)

    def _point(self, y):
        y = np.asarray(y, dtype=float).reshape(-1)          # no copy: only copies are kept (best, iterates)
        if y.shape != (self.n,) or not math.isfinite(y.sum()):     # a NaN or inf makes the sum non-finite
            raise ObjectiveError(f"the solver asked for the objective at a bad point {y!r}")
        return y

    def _check_budget(self, what):
        """Refuse a call once the charged total has reached the budget (so it ends within one call of it)."""
        if self._charged_now() >= self.max_evals:
            self._exhausted = True
            raise BudgetExhausted(f"{what} refused: the budget of {self.max_evals} charged evaluations is spent")

    def _count_value(self, y, value, key=None):
        """Count one evaluation at y (computing it unless given) and update best, trace, and, unless it is a
        forward-difference probe (key None), the iterates and the last value."""
        if value is None:
            self._check_budget("function evaluation")
            value = self._problem.mission_time(y)
        value = float(value)
        if not math.isfinite(value):
            raise ObjectiveError(f"the objective returned {value} at y = {y.tolist()}")
        self._nfev += 1
        lo, hi = self.bounds
        if value < self._best[1] and np.all(y >= lo) and np.all(y <= hi) and (
                self.constraints is None or self._problem.feasible(y)):
            self._best = (y.copy(), value)
            self._trace.append(TracePoint(self._nfev, self.ngev, self._charged_now(),
                                          time.perf_counter() - self._clock, value))
        if key is not None:
            if self.iterates is not None:
                self.iterates.append((y.tolist(), value))
            self._last = (key, value)
        return value
