"""The counted objective for compiled (numba) plugins: `counted_value(handle, y)`, with the count, budget, best
point, trace and objective time in arrays the harness allocates (CountedObjective.compiled) and reads back.

It counts exactly as CountedObjective.f does: the start point's value is free, every other value counts one,
the budget refuses (NaN, `exhausted` set) instead of raising, a bad point or value raises ObjectiveError, and
only in-bounds improvements enter the best point and the trace, timed on perf_counter's clock.
It covers problems without constraints under the `seed` and `exact` vehicle models (MODELS).
"""
import collections
import time

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from roverbench.problems.kernels.exact import exact_time_value
from roverbench.problems.kernels.seed import mission_time_value

MODELS = {"seed": 0, "exact": 1}        # vehicle model -> the `model` code counted_value dispatches on
NFEV, MAX_EVALS, EXHAUSTED, NTRACE, LIVE, HAS_START = range(6)               # handle.counts
START_CLOCK, SECONDS, BEST, LAST, START_VALUE = range(5)                     # handle.values


class ObjectiveError(ValueError):
    """A plugin asked for a non-finite point, or the objective came out non-finite."""


Handle = collections.namedtuple("Handle", ["counts", "values", "x0", "best_y", "last_y", "lo", "hi",
                                           "trace_nfev", "trace_time", "trace_value", "kernel", "physics",
                                           "model", "audit"])
Handle.__doc__ = """What a compiled plugin passes to counted_value: the harness's arrays and the kernel's data.

audit[0] tallies the counted values beside counts[NFEV]: the harness compares the two (and its own copies of
the budget, start point and bounds) when it takes the handle back, so a plugin that writes into the handle's
arrays by mistake is caught. Nothing in one process stops a plugin that means to cheat."""


@intrinsic
def _monotonic(typingctx):
    """clock_gettime(CLOCK_MONOTONIC) in seconds: the clock of time.perf_counter on Linux."""
    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        timespec = ir.LiteralStructType([i64, i64])
        fnty = ir.FunctionType(ir.IntType(32), [ir.IntType(32), timespec.as_pointer()])
        clock_gettime = cgutils.get_or_insert_function(builder.module, fnty, "clock_gettime")
        spec = cgutils.alloca_once(builder, timespec)
        builder.call(clock_gettime, [ir.Constant(ir.IntType(32), time.CLOCK_MONOTONIC), spec])
        seconds = builder.sitofp(builder.load(cgutils.gep_inbounds(builder, spec, 0, 0)), ir.DoubleType())
        nanos = builder.sitofp(builder.load(cgutils.gep_inbounds(builder, spec, 0, 1)), ir.DoubleType())
        return builder.fadd(seconds, builder.fmul(nanos, ir.Constant(ir.DoubleType(), 1e-9)))
    return types.float64(), codegen


@numba.njit(cache=True)
def clock():
    """Seconds on time.perf_counter's clock, callable from numba."""
    return _monotonic()


@numba.njit(cache=True)
def _kernel_value(h, y):
    """The vehicle model's value kernel at y, called exactly as Problem.mission_time calls it."""
    k, p = h.kernel, h.physics
    if h.model == 0:
        return mission_time_value(y, k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7], k[8], p[0], p[1], p[2], p[3])[0]
    return exact_time_value(y, k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7], k[8], p[0], p[1], p[2], p[3], p[4])[0]


@numba.njit(cache=True)
def _same(a, b):
    for i in range(a.size):
        if a[i] != b[i]:
            return False
    return True


@numba.njit(cache=True)
def _finite(y):
    for i in range(y.size):
        if not np.isfinite(y[i]):
            return False
    return True


@numba.njit(cache=True)
def _inside(y, lo, hi):
    for i in range(y.size):
        if not lo[i] <= y[i] <= hi[i]:
            return False
    return True


@numba.njit(cache=True)
def counted_value(h, y):
    """Mission time at y, counted by the harness; NaN when refused (budget spent, or the handle retired)."""
    entered = clock()
    counts, values = h.counts, h.values
    if y.size != h.x0.size or not _finite(y):
        raise ObjectiveError("the solver asked for the objective at a bad point (wrong size or not finite)")
    if counts[HAS_START] and _same(y, h.x0):
        values[SECONDS] += clock() - entered
        return values[START_VALUE]
    if not counts[LIVE] or counts[NFEV] >= counts[MAX_EVALS]:
        counts[EXHAUSTED] |= counts[LIVE]
        return np.nan
    value = _kernel_value(h, y)
    if not np.isfinite(value):
        raise ObjectiveError("the objective returned a non-finite value")
    counts[NFEV] += 1
    h.audit[0] += 1
    if value < values[BEST] and _inside(y, h.lo, h.hi):
        h.best_y[:] = y
        values[BEST] = value
        k = counts[NTRACE]
        h.trace_nfev[k], h.trace_time[k], h.trace_value[k] = counts[NFEV], clock() - values[START_CLOCK], value
        counts[NTRACE] = k + 1
    h.last_y[:] = y
    values[LAST] = value
    values[SECONDS] += clock() - entered
    return value


def handle_for(problem, max_evals):
    """A retired handle of problem's kernel data and empty harness arrays, or None when MODELS do not cover it."""
    model = MODELS.get(problem.vehicle.MODEL)
    if model is None or problem.n_constraints:
        return None
    kernel, constants = problem.kernel_inputs()
    physics = np.zeros(5)
    physics[:len(constants)] = constants
    lo, hi = (np.array(b, dtype=float) for b in problem.bounds)
    n = problem.n
    return Handle(np.zeros(6, np.int64), np.zeros(5), np.empty(n), np.empty(n), np.empty(n), lo, hi,
                  np.empty(max_evals, np.int64), np.empty(max_evals), np.empty(max_evals), kernel, physics, model,
                  np.zeros(1, np.int64))


def tampering(handle, nfev_before, max_evals, x0, bounds):
    """"" when the handle's harness fields are as counted_value left them, else what was changed outside it."""
    counts = handle.counts
    found = []
    if counts[NFEV] != handle.audit[0] or counts[NFEV] < nfev_before:
        found.append(f"counts[NFEV] {counts[NFEV]} against {handle.audit[0]} counted")
    if counts[MAX_EVALS] != max_evals:
        found.append(f"the budget {counts[MAX_EVALS]} against {max_evals}")
    if not 0 <= counts[NTRACE] <= max(0, counts[NFEV] - nfev_before):
        found.append(f"{counts[NTRACE]} trace points")
    if not (np.array_equal(handle.x0, x0) and np.array_equal(handle.lo, bounds[0])
            and np.array_equal(handle.hi, bounds[1])):
        found.append("the start point or the bounds")
    return "" if not found else "the compiled handle was changed outside counted_value: " + "; ".join(found)
