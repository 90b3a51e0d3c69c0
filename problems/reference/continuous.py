"""The continuous reading of a path: its mission time and feasibility under the model, sampled every CHECK_SPACING.

The reference's own paths are judged here: each segment of the polyline is cut into pieces of at most
CHECK_SPACING metres, the model's interval rule runs on those pieces (the same formulas as the Problem's
kernels, which sample only M points along x), grades are the pieces' chords (so every grade at a spacing of
1 m or more is an average of them), and keep-out intrusion is exact per segment. An N-waypoint path that is
feasible at the Problem's M samples (5 m apart on the default map) may be infeasible here: a ridge between two
samples is invisible to them. `of_waypoints` reads an N-waypoint point this way, to compare like with like.
"""
import math
from dataclasses import dataclass

import numba
import numpy as np

from roverbench.problems.kernels.exact import _relaxation
from roverbench.problems.reference.bicubic import bicubic, guess, height, walk
from roverbench.problems.reference.zones import FreeZones
from roverbench.problems.slopes import SLOPE_TOLERANCE_DEG
from roverbench.problems.zones.shapes import FEASIBLE_VIOLATION

CHECK_SPACING = 0.25            # m: the longest piece of a path in the continuous reading
_SEED, _EXACT, _SLOPE = 0, 1, 2


@dataclass(frozen=True)
class Reading:
    """A path's continuous reading: time [s], steepest chord grade [deg], keep-out intrusion [m], feasible."""

    time: float
    max_slope_deg: float
    max_violation: float
    feasible: bool


def piece_counts(steps, spacing):
    """Equal pieces per segment (steps (S, 2)) so that none is longer than `spacing` [m]: at least one."""
    return np.maximum(1, np.ceil(np.hypot(steps[:, 0], steps[:, 1]) / spacing).astype(int))


def dense(vertices, spacing=CHECK_SPACING):
    """The polyline's points with each segment cut into equal pieces of at most `spacing` [m] (vertices kept)."""
    vertices = np.asarray(vertices, dtype=float)
    steps = np.diff(vertices, axis=0)
    pieces = piece_counts(steps, spacing)
    owner = np.repeat(np.arange(len(steps)), pieces)
    frac = np.arange(owner.size) - np.repeat(np.cumsum(pieces) - pieces, pieces)
    points = vertices[owner] + (frac / pieces[owner])[:, None] * steps[owner]
    return np.vstack((points, vertices[-1:]))


def read(problem, vertices, spacing=CHECK_SPACING):
    """The continuous Reading of the polyline through `vertices` (k, 2) under the problem's vehicle and zones."""
    vertices = np.asarray(vertices, dtype=float)
    points = dense(vertices, spacing)
    terrain = problem.terrain
    slack = 1e-9 * max(terrain.x1 - terrain.x0, terrain.y1 - terrain.y0)      # rounding at the map's edge
    inside = (np.all(points[:, 0] >= terrain.x0 - slack) and np.all(points[:, 0] <= terrain.x1 + slack)
              and np.all(points[:, 1] >= terrain.y0 - slack) and np.all(points[:, 1] <= terrain.y1 + slack))
    points = np.column_stack((np.clip(points[:, 0], terrain.x0, terrain.x1), np.clip(points[:, 1], terrain.y0,
                                                                                       terrain.y1)))
    h = bicubic(terrain).heights(points[:, 0], points[:, 1])
    kind, params = model(problem)
    time = float(_time(np.ascontiguousarray(points), h, kind, params)) if inside else math.inf
    flat = np.hypot(*np.diff(points, axis=0).T)
    grades = np.abs(np.diff(h)) / np.where(flat > 0, flat, np.inf)
    slope = float(np.degrees(np.arctan(grades.max()))) if grades.size else 0.0
    intrusion = FreeZones(problem.zones).max_violation(vertices) if problem.zones else 0.0
    limit = problem.vehicle.slope_limit_deg
    feasible = (inside and intrusion <= FEASIBLE_VIOLATION
                and (limit is None or slope <= limit + SLOPE_TOLERANCE_DEG))
    return Reading(time, slope, intrusion, bool(feasible))


def segment_slopes(terrain, vertices, spacing=CHECK_SPACING):
    """The steepest chord grade [deg] of each segment of the polyline, read `spacing` apart."""
    vertices = np.asarray(vertices, dtype=float)
    pieces = piece_counts(np.diff(vertices, axis=0), spacing)
    points = dense(vertices, spacing)
    h = bicubic(terrain).heights(points[:, 0], points[:, 1])
    flat = np.hypot(*np.diff(points, axis=0).T)
    grades = np.abs(np.diff(h)) / np.where(flat > 0, flat, np.inf)
    return np.degrees(np.arctan(np.maximum.reduceat(grades, np.cumsum(pieces) - pieces)))


def of_waypoints(problem, y, spacing=CHECK_SPACING):
    """The continuous Reading of an N-waypoint point y: the polyline start -> (x_i, y_i) -> goal."""
    y = problem.check_y(y)
    vertices = np.vstack((problem.start, np.column_stack((problem.x_nodes, y)), problem.goal))
    return read(problem, vertices, spacing)


def model(problem):
    """(kind, constants) of the vehicle for _time, heights relative to the start's."""
    vehicle = problem.vehicle
    h0 = float(bicubic(problem.terrain).heights(*problem.start))
    if vehicle.MODEL == "slope-limited":
        return _SLOPE, np.array(vehicle.kernel_args(), dtype=float)
    if vehicle.MODEL == "exact":
        v0, drive, b, g, v_min = vehicle.kernel_args()
        return _EXACT, np.array([v0, drive, b, g, v_min, h0])
    v0, accel, climb, v_min = vehicle.kernel_args()
    return _SEED, np.array([v0, accel, climb, v_min, h0])


@numba.njit(cache=True)
def _time(points, h, kind, params):
    """The model's time along the sampled path (heights h): the trapezoid on slowness over 3D chords with the
    speed of arc length (seed), the exact step of u = v^2 (exact), or the sum of interval times (slope-limited)."""
    total = 0.0
    if kind == _SLOPE:
        inv_vmax, c_l, c_h, c_s = params[0], params[1], params[2], params[3]
        for k in range(points.shape[0] - 1):
            flat = math.hypot(points[k + 1, 0] - points[k, 0], points[k + 1, 1] - points[k, 1])
            dh = h[k + 1] - h[k]
            ds = math.sqrt(flat * flat + dh * dh)
            total += max(ds * inv_vmax, c_l * flat + c_h * dh + c_s * ds)
        return total
    if kind == _EXACT:
        v0, drive, b, g, v_min = params[0], params[1], params[2], params[3], params[4]
        floor = v_min * v_min
        u = v0 * v0
        w = 1.0 / v0
        for k in range(points.shape[0] - 1):
            flat = math.hypot(points[k + 1, 0] - points[k, 0], points[k + 1, 1] - points[k, 1])
            dh = h[k + 1] - h[k]
            step = math.sqrt(flat * flat + dh * dh)
            decay, phi, p = _relaxation(b, step)
            u = max(decay * u + drive * phi - 2.0 * g * dh * p, floor)
            w_next = 1.0 / math.sqrt(u)
            total += 0.5 * step * (w + w_next)
            w = w_next
        return total
    v0, accel, climb, v_min, h0 = params[0], params[1], params[2], params[3], params[4]
    s = 0.0
    w = 1.0 / max(v0 - climb * (h[0] - h0), v_min)
    for k in range(points.shape[0] - 1):
        flat = math.hypot(points[k + 1, 0] - points[k, 0], points[k + 1, 1] - points[k, 1])
        dh = h[k + 1] - h[k]
        step = math.sqrt(flat * flat + dh * dh)
        s += step
        w_next = 1.0 / max(v0 + accel * s - climb * (h[k + 1] - h0), v_min)
        total += 0.5 * step * (w + w_next)
        w = w_next
    return total


@numba.njit(cache=True)
def segment(ax, ay, bx, by, pieces, coef, breaks_x, breaks_y, kind, params):
    """(time, steepest chord grade |dh| / l) of the one segment a -> b cut into `pieces` equal pieces, for a
    vehicle whose time adds up over segments: the points and heights read() takes there, and the same _time."""
    points = np.empty((pieces + 1, 2))
    h = np.empty(pieces + 1)
    p, q = guess(breaks_x, ax), guess(breaks_y, ay)
    steep = 0.0
    for s in range(pieces + 1):
        f = s / pieces
        points[s, 0], points[s, 1] = ax + f * (bx - ax), ay + f * (by - ay)
        p, tx, _, _ = walk(breaks_x, points[s, 0], p)
        q, ty, _, _ = walk(breaks_y, points[s, 1], q)
        h[s] = height(coef, 16 * (p * (breaks_y.size - 1) + q), tx, ty)
        if s > 0:
            flat = math.hypot(points[s, 0] - points[s - 1, 0], points[s, 1] - points[s - 1, 1])
            if flat > 0:
                steep = max(steep, abs(h[s] - h[s - 1]) / flat)
    return _time(points, h, kind, params), steep
