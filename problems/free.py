"""The free formulation: a path is any polyline from start to goal inside the map, timed by the vehicle model along
it at the problem's sample spacing, with keep-out zones and the slope limit as validity.

This is the reference's own continuous reading (reference.continuous.read) at that spacing instead of 0.25 m: one
implementation for both. `Segments` reads one segment at a time for planners, which needs a time that adds up
over segments: the seed model at cruise torque (its speed depends on height only) and slope-limited.
"""
import math

import numpy as np

from roverbench.problems.errors import ProblemError
from roverbench.problems.reference.bicubic import bicubic
from roverbench.problems.reference.continuous import model, read, segment
from roverbench.problems.reference.zones import FreeZones
from roverbench.problems.slopes import SLOPE_TOLERANCE_DEG
from roverbench.problems.zones.shapes import FEASIBLE_VIOLATION

END_TOLERANCE = 1e-6          # m: how far a path's first and last vertices may be from the start and the goal


def spacing(problem):
    """The problem's sample spacing [m]: its M samples' step along x, the longest piece of a free path."""
    return (problem.terrain.x1 - problem.terrain.x0) / (problem.m - 1)


def check_path(problem, vertices):
    """vertices as a float array (k, 2), k >= 2, finite, from the start to the goal; else a ProblemError."""
    try:
        vertices = np.asarray(vertices, dtype=float)
    except (TypeError, ValueError):
        raise ProblemError("a free path must be a sequence of (x, y) vertices") from None
    if vertices.ndim != 2 or vertices.shape[1] != 2 or len(vertices) < 2:
        raise ProblemError(f"a free path must have shape (k >= 2, 2), got {vertices.shape}")
    if not np.all(np.isfinite(vertices)):
        raise ProblemError("a free path contains NaN or inf")
    for end, vertex, point in (("start", vertices[0], problem.start), ("goal", vertices[-1], problem.goal)):
        if math.dist(vertex, point) > END_TOLERANCE:
            raise ProblemError(f"a free path runs from the start {tuple(problem.start)} to the goal "
                               f"{tuple(problem.goal)}: its {end} vertex is {tuple(vertex.tolist())}")
    return vertices


def waypoint_path(problem, y):
    """The polyline of an N-waypoint point y: start -> (x_i, y_i) -> goal, the free path it stands for."""
    y = problem.check_y(y)
    return np.vstack((problem.start, np.column_stack((problem.x_nodes, y)), problem.goal))


def straight_path(problem):
    """The straight start-goal segment as a free path."""
    return np.array([problem.start, problem.goal], dtype=float)


def evaluate(problem, vertices):
    """What a result reports about a free path: its time, the straight segment's, the improvement, the map and
    keep-out violations, the steepest grade, and whether it is feasible."""
    vertices = check_path(problem, vertices)
    reading, straight = read(problem, vertices, spacing(problem)), read(problem, straight_path(problem),
                                                                        spacing(problem))
    terrain = problem.terrain
    off_x = np.maximum(terrain.x0 - vertices[:, 0], vertices[:, 0] - terrain.x1)
    off_y = np.maximum(terrain.y0 - vertices[:, 1], vertices[:, 1] - terrain.y1)
    return {"mission_time": reading.time, "straight_time": straight.time,
            "improvement": straight.time - reading.time,
            "improvement_pct": 100.0 * (straight.time - reading.time) / straight.time,
            "bound_violation": float(max(0.0, off_x.max(), off_y.max())), "max_violation": reading.max_violation,
            "max_slope_deg": reading.max_slope_deg, "feasible": reading.feasible, "vertices": len(vertices)}


def additive(problem):
    """Whether the free time is a sum of segment times (a segment's time not depending on the path before it)."""
    vehicle = problem.vehicle
    return vehicle.MODEL == "slope-limited" or (
        vehicle.MODEL == "seed" and abs(vehicle.f_net) <= 1e-9 * vehicle.m * vehicle.g)


def speed_bound(problem):
    """A speed no point of the map exceeds [m/s]: v_max (slope-limited), or the seed speed at a height below the
    spline's lowest (each cell's constant coefficient less the others' magnitudes), so distance over it is a
    lower bound of any time (an admissible heuristic)."""
    vehicle = problem.vehicle
    if vehicle.MODEL == "slope-limited":
        return vehicle.speed_limit
    cells = bicubic(problem.terrain).coef.reshape(-1, 16)
    lowest = float(np.min(cells[:, 0] - np.abs(cells[:, 1:]).sum(axis=1)))
    h0 = float(bicubic(problem.terrain).heights(*problem.start))
    return max(vehicle.v0 - vehicle.climb * (lowest - h0), vehicle.v_min)


class Segments:
    """One segment's reading under the free formulation: (time, pieces, valid), for a problem whose time is
    additive; valid means inside the map, out of every zone and within the slope limit."""

    def __init__(self, problem):
        if not additive(problem):
            raise ProblemError(f"the {problem.vehicle.MODEL} model at this torque has no time per segment (a "
                               "segment's time depends on the path before it): segment costs need the seed model "
                               "at cruise torque or slope-limited")
        self.terrain, self.spacing = problem.terrain, spacing(problem)
        self.table = bicubic(problem.terrain).table
        self.kind, self.params = model(problem)
        self.zones = FreeZones(problem.zones) if problem.zones else None
        limit = problem.vehicle.slope_limit_deg
        self.tan_limit = math.inf if limit is None else math.tan(math.radians(limit + SLOPE_TOLERANCE_DEG))
        self.symmetric = problem.vehicle.MODEL == "seed"     # the trapezoid on a slowness of height alone

    def inside(self, x, y):
        """Whether the point is on the map."""
        t = self.terrain
        return t.x0 <= x <= t.x1 and t.y0 <= y <= t.y1

    def point_valid(self, x, y):
        """On the map and in no keep-out zone."""
        return self.inside(x, y) and (self.zones is None or not any(z.contains((x, y)) for z in self.zones.zones))

    def pieces(self, ax, ay, bx, by):
        """How many equal pieces the segment a -> b is read at: none longer than the sample spacing."""
        return max(1, math.ceil(np.hypot(bx - ax, by - ay) / self.spacing))     # piece_counts' rule, scalar

    def __call__(self, ax, ay, bx, by):
        """(time [s], pieces, valid) of the segment a -> b; a segment leaving the map is invalid and unread."""
        pieces = self.pieces(ax, ay, bx, by)
        if not (self.inside(ax, ay) and self.inside(bx, by)):
            return math.inf, pieces, False
        time, steep = segment(ax, ay, bx, by, pieces, *self.table, self.kind, self.params)
        valid = steep <= self.tan_limit and (
            self.zones is None or self.zones.max_violation(np.array([[ax, ay], [bx, by]])) <= FEASIBLE_VIOLATION)
        return float(time), pieces, bool(valid)
