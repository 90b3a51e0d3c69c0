"""One solve of one problem by one solver: the timed region, the counted objective, failures as results."""
import time
from dataclasses import dataclass, field, replace

import numpy as np

from roverbench import solvers
from roverbench.bench.objective import CountedObjective


@dataclass
class Outcome:
    """What one solve produced. On status "error" with no evaluated point, y is None and evaluation {}."""

    status: str                 # "ok" | "failed" (no success reported, a point exists) | "error"
    message: str
    y: list | None
    evaluation: dict
    nfev: int
    ngev: int
    nit: int | None
    wall_time: float
    cpu_time: float
    budget: int
    solver_name: str
    solver_family: str
    solver_options: dict
    solver_version: str
    stochastic: bool
    trace: list = field(default_factory=list)
    iterates: list | None = None


def _run_plugin(plugin, options, objective, seed):
    """plugin.solve with every way it can end turned into (result or None, status, message)."""
    try:
        result = plugin.solve(objective, dict(options), seed)
    except solvers.BudgetExhausted as exc:
        return None, "failed", f"stopped by the harness: {exc}; best feasible point returned"
    except Exception as exc:  # a plugin failure is a result, never a crash of the caller
        return None, "error", f"{type(exc).__name__}: {exc}"
    if not isinstance(result, solvers.SolverResult):
        return None, "error", f"plugin returned {type(result).__name__}, not a SolverResult"
    try:
        y = np.asarray(result.y, dtype=float)
        value = float(result.mission_time)
        nit = None if result.nit is None else int(result.nit)
    except (TypeError, ValueError, OverflowError) as exc:
        return None, "error", f"plugin returned a malformed result ({type(exc).__name__}: {exc})"
    if y.shape != (objective.n,) or not np.all(np.isfinite(y)) or not np.isfinite(value):
        return None, "error", f"plugin returned a non-finite result (mission time {result.mission_time})"
    result = replace(result, y=y, mission_time=value, nit=nit)
    return result, "ok" if result.success else "failed", str(result.message)


def _final_point(problem, result, objective):
    """(y, its evaluation, note): the plugin's point, or the best feasible evaluated point when that one is
    better (never worse than start); (None, {}, "") when there is neither."""
    best_y, best_value = objective.best()
    if result is None:
        return (None, {}, "") if best_y is None else (best_y, problem.evaluate(best_y), "")
    evaluation = problem.evaluate(result.y)
    final_value = evaluation["mission_time"]
    if best_y is not None and best_value < final_value:
        return best_y, problem.evaluate(best_y), (f"; returned the best evaluated point "
                                                  f"({final_value - best_value:.3g} s better than the final one)")
    return result.y, evaluation, ""


def solve_one(problem, solver_name, *, seed=0, budget=None, gradient="exact", record_iterates=False):
    """Solve problem with the named solver (e.g. "sa[t0=0.01]") and return its Outcome."""
    plugin, options = solvers.resolve(solver_name)
    budget = plugin.default_budget(problem.n) if budget is None else budget
    objective = CountedObjective(problem, budget, gradient=gradient, record_iterates=record_iterates)

    wall, cpu = time.perf_counter(), time.process_time()
    objective.start()
    result, status, message = _run_plugin(plugin, options, objective, seed)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu

    y, evaluation, note = (None, {}, "") if status == "error" else _final_point(problem, result, objective)
    if y is not None and not np.isfinite(evaluation["mission_time"]):
        status, note = "error", f"; non-finite mission time ({evaluation['mission_time']})"
    return Outcome(status=status, message=message + note, y=None if y is None else y.tolist(),
                   evaluation=evaluation,
                   nfev=objective.nfev, ngev=objective.ngev, nit=None if result is None else result.nit,
                   wall_time=wall, cpu_time=cpu, budget=budget,
                   solver_name=solvers.canonical_name(plugin, options), solver_family=plugin.family,
                   solver_options=options, solver_version=plugin.version, stochastic=plugin.stochastic,
                   trace=objective.trace, iterates=objective.iterates)
