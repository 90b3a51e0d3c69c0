"""One planner's solve of the free formulation: the timed region, the counted segments, the harness's own reading.

The planner returns a polyline; the harness reads it (problems.free.evaluate) and that reading, never the
planner's cost or solved flag (kept as plugin_success), decides the result. A path that does not run from the
start to the goal, is not feasible or is slower than the straight segment gives way to the straight segment
(read at start()), as a waypoint solve never ends worse than its start point.
"""
import time
import warnings
from dataclasses import astuple

import numpy as np

from roverbench import solvers
from roverbench.bench.cell.charges import Charges
from roverbench.bench.cell.result import CellResult
from roverbench.bench.cell.segments import CountedSegments
from roverbench.bench.cell.solve import _run_plugin, _warnings_note
from roverbench.bench.cell.status import judge
from roverbench.problems import free
from roverbench.problems.errors import ProblemError


def _final_path(problem, result):
    """(vertices, evaluation, note): the planner's path, or the straight segment when that one is better or the
    path is unusable."""
    straight = free.straight_path(problem)
    fallback = straight, free.evaluate(problem, straight)
    if result is None:
        return (*fallback, "; the straight segment returned")
    try:
        vertices = free.check_path(problem, result.y)
    except ProblemError as exc:
        return (*fallback, f"; {exc}: the straight segment returned")
    evaluation = free.evaluate(problem, vertices)
    if not evaluation["feasible"] or (fallback[1]["feasible"] and
                                      fallback[1]["mission_time"] < evaluation["mission_time"]):
        why = "not feasible" if not evaluation["feasible"] else "slower than the straight segment"
        return (*fallback, f"; the planner's path is {why}: the straight segment returned")
    return vertices, evaluation, ""


def _backed(trace, final):
    """The trace points a returned path backs: none below the final reading (to rounding), whose path no one saw."""
    return [point for point in trace if point.best >= final * (1.0 - 1e-9)]


def solve_planner(problem, plugin, options, *, seed, budget):
    """The CellResult of one planner on the problem's free formulation."""
    objective = CountedSegments(problem, budget)
    wall, cpu = time.perf_counter(), time.process_time()
    objective.start()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        result, errored, message, raised, trace = _run_plugin(plugin, options, objective, seed,
                                                              shape=lambda y: y.ndim == 2 and y.shape[1] == 2)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    vertices, evaluation, note = (None, {}, "") if errored else _final_path(problem, result)
    if vertices is not None:
        objective.note_best(evaluation["mission_time"])
    limit = "" if result is None else result.limit
    return CellResult(status=judge(objective, evaluation, errored=errored, limit=limit),
                      message=message + note + _warnings_note(caught),
                      plugin_success=None if result is None else bool(result.success), exhausted=objective.exhausted,
                      y=None if vertices is None else np.asarray(vertices).ravel().tolist(), evaluation=evaluation,
                      nfev=objective.nseg, ngev=0, nit=None if result is None else result.nit,
                      ncev=objective.nstate, charged=objective.charged, charges=astuple(Charges(0.0, 0.0, 0.0)),
                      wall_time=wall, cpu_time=cpu, objective_time=objective.objective_time, budget=budget,
                      solver_name=solvers.canonical_name(plugin, options), solver_family=plugin.family,
                      solver_options=options, solver_version=plugin.version, stochastic=plugin.stochastic,
                      trace=_backed(objective.trace, evaluation.get("mission_time", np.inf)),
                      raised=raised, traceback=trace)
