"""A read-only description of a problem for plugins: its data (terrain, bounds, ends, vehicle), no callable."""
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np


def _frozen(array):
    """A read-only copy of an array."""
    copy = np.array(array, dtype=float)
    copy.setflags(write=False)
    return copy


@dataclass(frozen=True)
class ProblemDescription:
    """What a plugin may know about the problem besides the counted objective: data only, nothing to evaluate."""

    n: int
    m: int
    x_nodes: np.ndarray         # waypoint x [m]
    bounds: tuple               # (lo, hi) arrays of shape (n,)
    start: tuple                # (x, y) [m]
    goal: tuple
    terrain_x: np.ndarray       # grid axes [m] and heights z[i, j] = H(x[i], y[j]) [m]
    terrain_y: np.ndarray
    terrain_z: np.ndarray
    vehicle: MappingProxyType   # the vehicle's constants
    straight_time: float        # mission time of the straight line [s]
    zones: tuple                # keep-out zones as {"circle": [cx, cy, r]} / {"polygon": [...]} dicts
    key: str                    # the problem's content key


def describe(problem):
    """The ProblemDescription of a Problem (copies, so the plugin cannot change the problem)."""
    terrain = problem.terrain
    return ProblemDescription(
        n=problem.n, m=problem.m, x_nodes=_frozen(problem.x_nodes),
        bounds=tuple(_frozen(b) for b in problem.bounds), start=tuple(problem.start), goal=tuple(problem.goal),
        terrain_x=_frozen(terrain.x), terrain_y=_frozen(terrain.y), terrain_z=_frozen(terrain.z),
        vehicle=MappingProxyType(dict(problem.vehicle.params())), straight_time=float(problem.straight_time),
        zones=tuple(MappingProxyType(z) for z in problem.zone_specs),
        key=problem.key)
