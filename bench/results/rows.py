"""Turn a cell and its worker result into store rows (runs, traces, iterates), per the store schema."""
import math
from datetime import datetime, timezone


def run_row(cell, result, config_hash):
    """The runs row of one finished cell; a result without a point has NaN mission time."""
    ev = result.get("evaluation") or {}
    mission_time = _float(ev.get("mission_time"))
    return {
        "key": cell.key, "config_hash": config_hash, "problem": cell.source, "problem_key": cell.problem_key,
        "problem_params": cell.problem_params, "terrain_seed": cell.terrain_seed, "n": cell.n, "m": cell.m,
        "solver": cell.solver_name, "solver_family": cell.solver_family, "solver_params": cell.solver_params,
        "solver_version": cell.solver_version, "stochastic": cell.stochastic, "seed": cell.seed,
        "gradient": cell.gradient, "budget": cell.budget, "status": result["status"],
        "message": str(result.get("message") or ""), "plugin_success": result.get("plugin_success"),
        "mission_time": mission_time, "straight_time": _float(result.get("straight_time")),
        "improvement": _float(ev.get("improvement")), "improvement_pct": _float(ev.get("improvement_pct")),
        "wall_time": _float(result.get("wall_time")), "cpu_time": _float(result.get("cpu_time")),
        "objective_time": _float(result.get("objective_time")),
        "nfev": result.get("nfev"), "ngev": result.get("ngev"), "nit": result.get("nit"),
        "ncev": result.get("ncev"), "ncgev": result.get("ncgev"),
        "constraint_mode": str(result.get("constraint_mode") or ""),
        "min_speed": _float(ev.get("min_speed")), "stalled": ev.get("stalled"),
        "bound_violation": _float(ev.get("bound_violation")), "max_violation": _float(ev.get("max_violation")),
        "max_slope_deg": _float(ev.get("max_slope_deg")),
        "feasible": ev.get("feasible"), "y": result.get("y"),
        "t_ref": math.nan, "gap": math.nan, "best_known_n": math.nan, "gap_best": math.nan,
        "reference_violated": False,
        "uses_reference": bool(result.get("uses_reference", False)),
        "reference_time": _float(result.get("reference_time", 0.0)),
        "calibration": _float(result.get("calibration")),
        "started_at": datetime.fromtimestamp(result.get("started_at") or 0.0, tz=timezone.utc),
    }


def trace_rows(cell, result):
    """Anytime trace: (evaluations, gradients, wall time, best feasible mission time) at each improvement,
    with the cell's problem, N, solver and seed, so a trace loads without a join."""
    ids = {"key": cell.key, "problem_key": cell.problem_key, "n": cell.n, "solver": cell.solver_name,
           "seed": cell.seed}
    return [{**ids, "nfev": int(nfev), "ngev": int(ngev), "wall_time": float(wall), "best_mission_time": float(best)}
            for nfev, ngev, wall, best in result.get("trace") or []]


def iterate_rows(cell, result):
    """Every evaluated iterate y with its mission time, for cells that record them."""
    return [{"key": cell.key, "solver": cell.solver_name, "iteration": i, "y": [float(v) for v in y],
             "mission_time": float(t)} for i, (y, t) in enumerate(result.get("iterates") or [])]


def _float(value):
    return math.nan if value is None else float(value)
