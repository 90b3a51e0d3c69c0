"""What a job returns across the process boundary, as one typed object: a cell's result (the solve's outcome and
what its worker adds) with the store rows it becomes, and the results of the harness's own jobs."""
import math
from dataclasses import dataclass, field
from datetime import datetime, timezone


@dataclass
class JobResult:
    """What every job's result carries: how it ended, its time, and what the executor must do with it."""
    status: str
    message: str = ""
    wall_time: float = math.nan
    started_at: float = 0.0         # unix time the job started on its worker (the row's started_at)
    calibration: float = math.nan   # the worker's calibration kernel time [s]
    environment: bool = False       # the machine failed it, not the solver: not stored, retried by the next run
    replace_worker: bool = False    # its worker ran out of its memory limit: replaced after it


@dataclass
class CellResult(JobResult):
    """One solve of one cell. On status "error" with no evaluated point, y is None and evaluation {}."""
    plugin_success: bool | None = None  # the plugin's own flag (None when it returned no result): kept, not trusted
    exhausted: bool = False         # the harness refused an evaluation the plugin asked for (the budget cut it)
    y: list | None = None
    evaluation: dict = field(default_factory=dict)
    nfev: int | None = None
    ngev: int | None = None
    nit: int | None = None
    cpu_time: float = math.nan
    objective_time: float = math.nan    # s inside the counted objective's calls, part of wall_time
    budget: int | None = None
    solver_name: str = ""
    solver_family: str = ""
    solver_options: dict = field(default_factory=dict)
    solver_version: str = ""
    stochastic: bool = False
    ncev: int = 0                   # constraint evaluations (keep-out zones), counted like nfev
    ncgev: int = 0                  # constraint Jacobian evaluations
    charged: float | None = None    # the budget spent, in value evaluations (values, gradients, constraints)
    charges: tuple = ()             # the declared (gradient, constraint, jacobian) charges it was counted at
    constraint_mode: str = ""       # "native" | "penalty" when the problem has constraints
    uses_reference: bool = False
    reference_time: float = 0.0     # s of computing the reference a uses_reference plugin received
    straight_time: float | None = None  # the problem's straight-line time, set once the worker built it
    straight_feasible: bool | None = None   # ... and whether that line is feasible (zones, slope limit)
    trace: list = field(default_factory=list)       # (nfev, ngev, charged, wall time, best feasible time)
    iterates: list = field(default_factory=list)    # (y, mission time) of every evaluation, when recorded
    traceback: str = ""             # where the plugin (or the worker) raised, for `roverbench show`
    raised: type | None = None      # the class of the exception the plugin raised; the worker reads it (an
                                    # ImportError is the machine's failure) and clears it before sending

    def to_row(self, cell, config_hash):
        """The runs row of this cell, per the store contract; a result without a point has NaN mission time."""
        ev = self.evaluation
        return {
            "key": cell.key, "config_hash": config_hash, "problem": cell.source, "problem_key": cell.problem_key,
            "problem_params": cell.problem_params, "terrain_seed": cell.terrain_seed, "n": cell.n, "m": cell.m,
            "solver": cell.solver_name, "solver_family": cell.solver_family, "solver_params": cell.solver_params,
            "solver_version": cell.solver_version, "solver_source": cell.solver_source,
            "stochastic": cell.stochastic, "seed": cell.seed,
            "gradient": cell.gradient, "formulation": cell.formulation, "budget": cell.budget, "status": self.status,
            "message": str(self.message or ""), "traceback": self.traceback, "plugin_success": self.plugin_success,
            "mission_time": _float(ev.get("mission_time")), "straight_time": _float(self.straight_time),
            "straight_feasible": self.straight_feasible,
            "first_feasible": float(self.trace[0][-1]) if self.trace else math.nan,
            "improvement": _float(ev.get("improvement")), "improvement_pct": _float(ev.get("improvement_pct")),
            "wall_time": _float(self.wall_time), "cpu_time": _float(self.cpu_time),
            "objective_time": _float(self.objective_time),
            "nfev": self.nfev, "ngev": self.ngev, "nit": self.nit, "ncev": self.ncev, "ncgev": self.ncgev,
            "charged": _float(self.charged),
            **dict(zip(("charge_gradient", "charge_constraint", "charge_jacobian"), map(_float, self.charges))),
            "constraint_mode": self.constraint_mode,
            "min_speed": _float(ev.get("min_speed")), "stalled": ev.get("stalled"),
            "bound_violation": _float(ev.get("bound_violation")), "max_violation": _float(ev.get("max_violation")),
            "max_slope_deg": _float(ev.get("max_slope_deg")), "feasible": ev.get("feasible"), "y": self.y,
            "t_ref": math.nan, "t_ref_lower": math.nan, "gap": math.nan, "best_known_n": math.nan, "gap_best": math.nan,
            "reference_seeded": math.nan,
            "reference_violated": False, "uses_reference": self.uses_reference,
            "reference_time": _float(self.reference_time), "calibration": _float(self.calibration),
            "started_at": datetime.fromtimestamp(self.started_at or 0.0, tz=timezone.utc),
        }

    def trace_rows(self, cell):
        """The anytime trace as rows, each with the cell's problem, N, solver and seed (loads without a join)."""
        ids = {"key": cell.key, "problem_key": cell.problem_key, "n": cell.n, "solver": cell.solver_name,
               "seed": cell.seed}
        return [{**ids, "nfev": int(nfev), "ngev": int(ngev), "charged": float(charged), "wall_time": float(wall),
                 "best_mission_time": float(best)} for nfev, ngev, charged, wall, best in self.trace]

    def iterate_rows(self, cell):
        """Every evaluated iterate y with its mission time, for cells that record them."""
        return [{"key": cell.key, "solver": cell.solver_name, "iteration": i, "y": [float(v) for v in y],
                 "mission_time": float(t)} for i, (y, t) in enumerate(self.iterates)]


@dataclass
class ReferenceResult(JobResult):
    """A reference job: t_ref of the terrain and the reference-seeded optimum of every problem sharing it."""
    t_ref: float = math.nan
    seeded: dict = field(default_factory=dict)      # problem key -> mission time [s]
    error_estimate: float = math.nan
    t_ref_lower: float = math.nan


@dataclass
class GradCostResult(JobResult):
    """The gradient-cost measurement: an exact gradient's cost in value evaluations."""
    grad_cost: float = math.nan


def _float(value):
    return math.nan if value is None else float(value)
