"""The plugin interface: what a solver declares, what it receives and what it returns."""
from dataclasses import dataclass, field
from typing import Callable, Mapping, Protocol

import numpy as np


class SolverError(ValueError):
    """Bad solver name, option or plugin definition."""


class BudgetExhausted(Exception):
    """Raised by the counted objective when the evaluation budget is spent."""


def values_within_budget(f, ys):
    """f of the rows of ys in order, as many as the budget allows: an array of length k <= len(ys) (k < len(ys):
    the budget ran out); BudgetExhausted only when not even one row fits. What f_batch returns."""
    values = []
    for y in ys:
        try:
            values.append(f(y))
        except BudgetExhausted:
            if not values:
                raise
            break
    return np.array(values)


class Constraints(Protocol):
    """The keep-out constraints of a problem with zones, counted like the objective (c <= 0 is feasible)."""

    m: int                              # number of constraints
    ncev: int                           # constraint evaluations counted so far
    ncgev: int                          # Jacobian evaluations counted so far

    def c(self, y) -> np.ndarray: ...               # (m,) values [m]
    def jac(self, y) -> np.ndarray: ...             # (m, n) exact Jacobian (forward differences under "fd")


class Objective(Protocol):
    """The counted objective a plugin receives (built by bench/cell/objective.py): everything a plugin may
    read or call; nothing else is part of the interface."""

    description: object                 # problems.description.ProblemDescription: data, nothing callable
    reference: object                   # ReferencePath for plugins declaring uses_reference, else None
    constraints: Constraints | None     # the keep-out zones' constraints, None without zones
    n: int
    x0: np.ndarray                      # start point: the straight line
    bounds: tuple                       # (lo, hi) arrays of shape (n,)
    max_evals: int                      # function-evaluation budget
    nfev: int                           # evaluations counted so far
    ngev: int                           # gradient evaluations counted so far
    exhausted: bool                     # the harness refused an evaluation: the budget is spent

    def f(self, y) -> float: ...
    def f_batch(self, ys) -> np.ndarray: ...        # as many rows as the budget allows, in order
    def grad(self, y) -> np.ndarray: ...
    def fg(self, y) -> tuple: ...
    def compiled(self) -> object: ...               # a handle for solvers.compiled.counted_value, or None


@dataclass(frozen=True)
class ReferencePath:
    """The continuous reference a plugin declaring uses_reference receives (read-only)."""

    path_xy: np.ndarray                 # (k, 2) polyline from start to goal [m]
    t_ref: float                        # its mission time [s]
    seconds: float                      # what computing it cost (charged to the plugin's rows)
    corridors: tuple = ()               # polished distinct corridors (k_i, 2), best first (the reference's basins)


@dataclass(frozen=True)
class SolverResult:
    """The one result type every plugin returns; `limit` names the library's own cap that ended the run before
    its convergence test (e.g. "maxiter=10"), "" otherwise: the harness then judges the cell `limit`."""

    y: np.ndarray
    mission_time: float
    success: bool
    message: str
    nit: int
    limit: str = ""


@dataclass(frozen=True)
class Plugin:
    """A solver: metadata plus solve(objective, options, seed) -> SolverResult.

    `selector` names the option that the form "name:VALUE" sets (nlopt:LD_MMA);
    `specialize(options)` validates options and returns metadata that depends on them.
    """

    name: str
    family: str
    solve: Callable[[Objective, dict, int], SolverResult]
    uses_gradient: bool
    handles_bounds: bool
    handles_constraints: bool = False
    stochastic: bool = False
    uses_reference: bool = False        # gets the harness's continuous reference; its rows carry its cost
    budget_driven: bool = False         # runs until the budget ends (no convergence test of its own: annealing,
                                        # evolution, space partitioning); its penalty mode is one round
    formulation: str = "waypoints"      # what solve answers: "waypoints" (the counted objective; the harness reads
                                        # its polyline in the free formulation too) or "free" (a planner: the counted
                                        # segments, bench/cell/segments.py, and a polyline (k, 2) as SolverResult.y)
    options: Mapping = field(default_factory=dict)
    presets: Mapping = field(default_factory=dict)  # name -> option values (e.g. "tuned"); with any, options hold
                                                    # preset="default" and `NAME[preset=tuned]` selects one
    version: str = "1"
    evals_per_n: int = 500
    selector: str | None = None
    specialize: Callable[[dict], dict] | None = None
    doc: str = ""

    def default_budget(self, n):
        """Function-evaluation budget for an n-variable problem (Table 1: 500 N, SA 3000 N)."""
        return self.evals_per_n * n
