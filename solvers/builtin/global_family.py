"""The `global` family: `multistart` (any local plugin from k deterministic starts) and `reference-polish`.

multistart's starts: the straight line; with its reference start on, the reference path and the
reference's other polished corridors (distinct basins, best first; at most k/2 in all); then detours.

Both declare uses_reference (multistart when its reference start is on): the harness hands them the
continuous reference (objective.reference, problems.reference, cached per terrain) and charges its compute
cost to their rows (reference_time); the report shows such solvers in their own category.
"""
import numpy as np

from roverbench.problems.reference import REFERENCE_VERSION
from roverbench.solvers.plugin import BudgetExhausted, Plugin, SolverError, SolverResult
from roverbench.solvers.registry import resolve

VERSION = f"2/reference-{REFERENCE_VERSION}"
BUMP_AMPLITUDES = (0.3, 0.6)          # fractions of the half map height of the detour starts


SAME_START = 1.0                      # m: a corridor start this close (max norm) to an earlier start is dropped


def _reference_start(objective, path_xy=None):
    """The reference path (or another polyline) sampled at the waypoints' x (inside the bounds)."""
    if getattr(objective, "reference", None) is None:
        raise SolverError("this solver needs the harness's reference (declare uses_reference)")
    from roverbench.problems.reference.compute import sample_at_x

    path_xy = objective.reference.path_xy if path_xy is None else path_xy
    return np.clip(sample_at_x(path_xy, objective.description.x_nodes), *objective.bounds)


def reference_starts(objective, count):
    """Up to `count` starts from the reference: its path, then its other corridors (best first), each
    sampled at the waypoints and dropped when within SAME_START of an earlier one."""
    starts = []
    for k, xy in enumerate((None, *objective.reference.corridors) if count > 0 else ()):
        y = _reference_start(objective, xy)
        if all(np.max(np.abs(y - other)) > SAME_START for _, other in starts):
            starts.append(("reference path" if xy is None else f"reference corridor {k}", y))
        if len(starts) == count:
            break
    return starts


def detour_starts(objective, count):
    """Deterministic detours of the straight line: +-a sin(m pi x / L), amplitude then mode growing."""
    lo, hi = objective.bounds
    xi = np.arange(1, objective.n + 1) / (objective.n + 1)
    starts, mode = [], 1
    while len(starts) < count:
        for amplitude in BUMP_AMPLITUDES:
            for sign in (1.0, -1.0):
                bump = sign * amplitude * 0.5 * (hi - lo) * np.sin(mode * np.pi * xi)
                starts.append(np.clip(objective.x0 + bump, lo, hi))
        mode += 1
    return starts[:count]


class _ShareSpent(Exception):
    """One start used up its share of the budget."""


class _Share:
    """One start's view of the shared objective: its own x0, a slice of the budget, its best point."""

    def __init__(self, objective, x0, max_evals):
        self.n, self.bounds, self.x0, self.max_evals = objective.n, objective.bounds, x0, max(1, max_evals)
        self.description, self.reference = objective.description, getattr(objective, "reference", None)
        self.best = (None, np.inf)
        self._objective = objective
        self._first = objective.nfev

    @property
    def nfev(self):
        """Evaluations counted so far, as this start's local solver sees them."""
        return self.used

    @property
    def used(self):
        """Evaluations this start has spent, as the harness counts them (a forward-difference gradient is n)."""
        return self._objective.nfev - self._first

    def f(self, y):
        self._spend()
        return self.keep(y, self._objective.f(y))

    def fg(self, y):
        self._spend()
        value, gradient = self._objective.fg(y)
        return self.keep(y, value), gradient

    def grad(self, y):
        return self.fg(y)[1]

    def _spend(self):
        if self.used >= self.max_evals:
            raise _ShareSpent

    def keep(self, y, value):
        y = np.asarray(y, dtype=float)
        lo, hi = self.bounds
        if value < self.best[1] and np.all(y >= lo) and np.all(y <= hi):
            self.best = (y.copy(), float(value))
        return value


def _multistart(objective, options, seed):
    local, local_options = resolve(options["local"])
    starts = [("straight line", objective.x0)]
    if options["reference"]:
        starts += reference_starts(objective, options["k"] // 2)       # half the starts at most
    starts += [(f"detour {i + 1}", y) for i, y in enumerate(detour_starts(objective, options["k"] - len(starts)))]
    best, best_label, nit, converged, exhausted = (None, np.inf), "", 0, 0, False
    for i, (label, x0) in enumerate(starts):
        share = _Share(objective, x0, (objective.max_evals - objective.nfev) // (len(starts) - i))
        try:
            result = local.solve(share, dict(local_options), seed + i)
            nit, converged = nit + result.nit, converged + bool(result.success)
            share.keep(result.y, result.mission_time)
        except _ShareSpent:
            pass
        except BudgetExhausted:
            exhausted = True
        if share.best[1] < best[1]:
            best, best_label = share.best, label
        if exhausted or objective.nfev >= objective.max_evals:
            break
    if best[0] is None:
        if exhausted:
            raise BudgetExhausted("the budget ran out before any start finished an evaluation")
        raise SolverError("multistart evaluated no feasible point")
    message = f"best of {i + 1}/{len(starts)} starts: {best_label}; {converged} local runs converged"
    return SolverResult(best[0], best[1], converged > 0, message, nit)


def _check_multistart(options):
    local, _ = resolve(options["local"])
    if local.family == "global":
        raise SolverError(f"multistart needs a local solver, not {local.name!r} of the global family")
    if options["k"] < 1 + bool(options["reference"]):
        raise SolverError("multistart needs k >= 2 with the reference start (k >= 1 without)")
    return {"uses_gradient": local.uses_gradient, "handles_bounds": local.handles_bounds,
            "stochastic": local.stochastic, "evals_per_n": local.evals_per_n * options["k"],
            "uses_reference": bool(options["reference"]),
            "version": f"{VERSION}+{local.name}/{local.version}"}


def _reference_polish(objective, options, seed):
    from roverbench.problems.reference.compute import polish_waypoints

    result = polish_waypoints(objective.fg, _reference_start(objective), objective.bounds,
                              max_evals=objective.max_evals)
    return SolverResult(result.x, float(result.fun), bool(result.success),
                        f"L-BFGS-B from the reference path: {result.message}", int(result.nit))


PLUGINS = [
    Plugin("multistart", "global", _multistart, uses_gradient=True, handles_bounds=True,
           options={"local": "L-BFGS-B", "k": 8, "reference": True}, version=VERSION, evals_per_n=4000,
           specialize=_check_multistart,
           doc="local plugin from k deterministic starts (straight line, reference corridors, detours), budget shared"),
    Plugin("reference-polish", "global", _reference_polish, uses_gradient=True, handles_bounds=True,
           uses_reference=True, version=VERSION,
           doc="L-BFGS-B from the continuous reference path (the reference's cost: reference_time)"),
]
