"""One solve of one problem by one solver: the timed region, the counted objective, failures as results.

The status comes from bench/cell/status.py's rule (what the harness observed); the plugin's own success flag
and message are kept in `plugin_success` and `message` and decide nothing."""
import time
import traceback
import warnings
from dataclasses import astuple, replace

import numpy as np

from roverbench import solvers
from roverbench.bench.cell.objective import CountedObjective
from roverbench.bench.cell.result import CellResult
from roverbench.bench.cell.status import judge
from roverbench.bench.grid.formulations import FORMULATIONS
from roverbench.problems import free


def _run_plugin(plugin, options, objective, seed, shape=None):
    """plugin.solve with every way it can end turned into (result or None, errored, message, the class of the
    exception the plugin raised or None, and its traceback or ""); `shape(y)` says whether the point's shape is
    right (default: (objective.n,))."""
    try:
        result = plugin.solve(objective, dict(options), seed)
    except solvers.BudgetExhausted as exc:
        return None, False, f"stopped by the harness: {exc}", None, ""
    except Exception as exc:  # a plugin failure is a result, never a crash of the caller
        return None, True, f"{type(exc).__name__}: {exc}", type(exc), traceback.format_exc()
    if not isinstance(result, solvers.SolverResult):
        return None, True, f"plugin returned {type(result).__name__}, not a SolverResult", None, ""
    try:
        y = np.asarray(result.y, dtype=float)
        value = float(result.mission_time)
        nit = None if result.nit is None else int(result.nit)
    except (TypeError, ValueError, OverflowError) as exc:
        return None, True, f"plugin returned a malformed result ({type(exc).__name__}: {exc})", None, ""
    right = y.shape == (objective.n,) if shape is None else shape(y)
    if not right or not np.all(np.isfinite(y)) or not np.isfinite(value):
        return None, True, f"plugin returned a non-finite result (mission time {result.mission_time})", None, ""
    return (replace(result, y=y, mission_time=value, nit=nit, limit=str(result.limit or "")), False,
            str(result.message), None, "")


def _reference_for(plugin, problem):
    """The continuous reference for a plugin that declares uses_reference (computed or cached), else None."""
    if not plugin.uses_reference:
        return None
    from roverbench.problems.reference.compute import reference

    ref = reference(problem)
    path, *corridors = (_read_only(xy) for xy in (ref.path_xy, *ref.details.get("corridors", ())))
    return solvers.ReferencePath(path, float(ref.t_ref), float(ref.details.get("total_seconds", np.nan)),
                                 tuple(corridors))


def _read_only(xy):
    """A float copy of xy that cannot be written to."""
    xy = np.array(xy, dtype=float)
    xy.setflags(write=False)
    return xy


def _warnings_note(caught):
    """The warnings a solve raised, for its message: how many distinct ones, and the first."""
    if not caught:
        return ""
    first = caught[0]
    return f"; {len(caught)} warning(s), first: {first.category.__name__}: {str(first.message).splitlines()[0]}"


def _final_point(problem, result, objective):
    """(y, its evaluation, note): the plugin's point, or the best feasible evaluated point when that one is
    better (never worse than start); without a plugin point (the budget stopped it) the best feasible
    evaluated point, else the start point (then the cell is infeasible). A returned point better than every
    evaluated one was never evaluated by a counted call: it is charged as one evaluation."""
    best_y, best_value = objective.best()
    if result is None:
        if best_y is None:
            return objective.x0, problem.evaluate(objective.x0), "; no feasible point evaluated"
        return best_y, problem.evaluate(best_y), "; best feasible point returned"
    evaluation = problem.evaluate(result.y)
    final_value = evaluation["mission_time"]
    if best_y is not None and best_value < final_value:
        return best_y, problem.evaluate(best_y), (f"; returned the best evaluated point "
                                                  f"({final_value - best_value:.3g} s better than the final one)")
    if final_value < best_value and np.isfinite(final_value):
        objective.count_returned(result.y, final_value)
    return result.y, evaluation, ""


def _constraint_counts(plugin, objective):
    """ncev, ncgev and how the plugin treats the constraints (empty mode when there are none)."""
    counted = objective.constraints
    if counted is None:
        return {}
    return {"ncev": counted.ncev, "ncgev": counted.ncgev,
            "constraint_mode": "native" if plugin.handles_constraints else "penalty"}


def solve_one(problem, solver_name, *, seed=0, budget=None, gradient="exact", record_iterates=False,
              formulation="waypoints"):
    """Solve problem with the named solver (e.g. "sa[t0=0.01]") in the formulation and return its CellResult: a
    planner answers the free one only (bench/cell/planned.py), a waypoint solver either, the free one through its
    polyline (y then holds the path's vertices, x and y in turn)."""
    plugin, options = solvers.resolve(solver_name)
    budget = plugin.default_budget(problem.n) if budget is None else budget
    if formulation not in FORMULATIONS:
        raise solvers.SolverError(f"formulation must be one of {', '.join(FORMULATIONS)}, got {formulation!r}")
    if plugin.formulation == "free":
        if formulation != "free":
            raise solvers.SolverError(f"{plugin.name} is a planner: it answers the free formulation only")
        from roverbench.bench.cell.planned import solve_planner

        return solve_planner(problem, plugin, options, seed=seed, budget=budget)
    reference = _reference_for(plugin, problem)
    objective = CountedObjective(problem, budget, gradient=gradient, record_iterates=record_iterates,
                                 reference=reference)

    wall, cpu = time.perf_counter(), time.process_time()
    objective.start()
    with warnings.catch_warnings(record=True) as caught:     # kept in the row's message, not on the terminal
        warnings.simplefilter("default")
        result, errored, message, raised, trace = _run_plugin(plugin, options, objective, seed)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu

    y, evaluation, note = (None, {}, "") if errored else _final_point(problem, result, objective)
    if y is not None and formulation == "free":
        y = free.waypoint_path(problem, y).ravel()
        evaluation = free.evaluate(problem, y.reshape(-1, 2))
    if y is not None and not np.isfinite(evaluation["mission_time"]):
        note = f"; non-finite mission time ({evaluation['mission_time']})"
    if objective.tampered:
        note += f"; {objective.tampered}"
    note += _warnings_note(caught)
    limit = "" if result is None else result.limit
    return CellResult(status=judge(objective, evaluation, errored=errored, limit=limit), message=message + note,
                      plugin_success=None if result is None else bool(result.success), exhausted=objective.exhausted,
                      y=None if y is None else y.tolist(), evaluation=evaluation,
                      nfev=objective.nfev, ngev=objective.ngev, nit=None if result is None else result.nit,
                      charged=objective.charged, charges=astuple(objective.charges),
                      wall_time=wall, cpu_time=cpu, objective_time=objective.objective_time, budget=budget,
                      solver_name=solvers.canonical_name(plugin, options), solver_family=plugin.family,
                      solver_options=options, solver_version=plugin.version, stochastic=plugin.stochastic,
                      uses_reference=plugin.uses_reference, **_constraint_counts(plugin, objective),
                      reference_time=0.0 if reference is None else reference.seconds,
                      trace=objective.trace, iterates=objective.iterates or [], raised=raised, traceback=trace)
