"""The polish of the Problem's own polyline (x-monotone, K - 1 waypoints), where the time depends on the path's
history (the exact model, the seed model off cruise torque) and no free-polyline objective exists.

The polish runs the model's kernel at about one sample per SPACING_CELLS grid cells (at least the problem's M
and SAMPLES_PER_SEGMENT per segment), so that it cannot profit from gaps between samples, with L-BFGS-B on its
exact gradient (rounds of a quadratic penalty on the constraints when there are any, PENALTY_WEIGHTS); its
result is read continuously (reference.continuous). `polish_problem` and `sample_at_x` also serve the
N-waypoint optimum seeded from the reference and the `reference-polish` plugin.
"""
import math

import numpy as np
from scipy.optimize import minimize

from roverbench.problems.problem import Problem
from roverbench.problems.reference.continuous import read
from roverbench.problems.reference.graph import cell_size
from roverbench.problems.reference.zones import PENALTY_WEIGHTS, penalized

SPACING_CELLS = 0.125       # the kernel's sample spacing in the polish, in grid cells, ...
SAMPLES_PER_SEGMENT = 4     # ... and at least this many samples per segment
LOCAL_OPTIONS = {"maxiter": 5000, "maxcor": 30, "ftol": 1e-15, "gtol": 1e-10}


class WaypointPolish:
    """Polish x-monotone polylines start -> (x_i, y_i) -> goal of the problem at K segments (K - 1 waypoints)."""

    def __init__(self, problem):
        self.problem = problem
        terrain = problem.terrain
        self.base_m = max(problem.m, int(math.ceil((terrain.x1 - terrain.x0) / (SPACING_CELLS * cell_size(terrain)))))

    def polish(self, seed_xy, segments, pins=()):
        """(vertices, continuous time; inf if infeasible) of the K-segment polyline polished from seed_xy."""
        problem = self.problem
        segments = max(2, int(segments))
        fine = Problem(problem.terrain, segments - 1, vehicle=problem.vehicle,
                       m=max(self.base_m, SAMPLES_PER_SEGMENT * segments + 1),
                       start_y=problem.start[1], goal_y=problem.goal[1], zones=problem.zone_specs or None)
        y = polish_problem(fine, sample_at_x(seed_xy, fine.x_nodes))
        xy = np.vstack((fine.start, np.column_stack((fine.x_nodes, y)), fine.goal))
        reading = read(problem, xy)
        return xy, reading.time if reading.feasible else math.inf

    def refine(self, xy):
        """The polyline at twice its segments (its waypoints among the new ones), polished."""
        return self.polish(xy, 2 * (len(xy) - 1))


def polish_problem(problem, y0):
    """L-BFGS-B on the problem from y0; with constraints (zones, a slope limit), rounds of rising penalty weight."""
    if not problem.n_constraints:
        return polish_waypoints(problem.value_and_grad, y0, problem.bounds).x
    for weight in PENALTY_WEIGHTS:
        y0 = polish_waypoints(penalized(problem, weight), y0, problem.bounds).x
    return y0


def polish_waypoints(fg, y0, bounds, max_evals=None):
    """L-BFGS-B on fg(y) -> (time, gradient) from y0 clipped into bounds (lo, hi); the scipy result."""
    lo, hi = bounds
    options = dict(LOCAL_OPTIONS, **({} if max_evals is None else {"maxfun": int(max_evals)}))
    return minimize(fg, np.clip(y0, lo, hi), jac=True, method="L-BFGS-B", bounds=list(zip(lo, hi)), options=options)


def sample_at_x(path_xy, xs):
    """y where the path first reaches each x (np.interp for an x-monotone path)."""
    path_xy = np.asarray(path_xy, dtype=float)
    a, b = path_xy[:-1], path_xy[1:]
    lo, hi = np.minimum(a[:, 0], b[:, 0]), np.maximum(a[:, 0], b[:, 0])
    ys = np.empty(len(xs))
    for k, x in enumerate(xs):
        hits = np.flatnonzero((lo <= x) & (x <= hi))
        i = hits[0] if hits.size else int(np.argmin(np.minimum(abs(lo - x), abs(hi - x))))
        span = b[i, 0] - a[i, 0]
        frac = 0.0 if span == 0 else np.clip((x - a[i, 0]) / span, 0.0, 1.0)
        ys[k] = a[i, 1] + frac * (b[i, 1] - a[i, 1])
    return ys
