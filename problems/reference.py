"""The continuous global reference t_ref: grid shortest path (Dijkstra), then a continuous polish.

At cruise torque (f_net == 0) the mission time of any path is the integral of the slowness
1/max(v0 - g (H - H(start))/v0, v_min) over the 3D arc length, so its minimum over all paths is a
shortest path: the 16- and 32-connected grid graphs find its basin, a free polyline (offsets along
its normals, may turn back in x) polished with the exact gradient at K, 2K, 4K... segments (until two
agree to REFINE_TOL) gives t_ref. error_estimate (relative) is the larger of the 16-vs-32 difference of
the polished times at K and the last K-vs-2K difference.

Otherwise the cost depends on the path's history (v depends on s), a shortest path is not exact:
the s-free graph path only seeds a local polish of the x-monotone Problem polyline at K, 2K, ...
waypoints, and the result is flagged details["exact"] = False (an upper bound, not a certificate).
"""
import functools
import hashlib
import json
import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from roverbench.problems import reference_cache
from roverbench.problems.reference_graph import grid_edges, shortest_path
from roverbench.problems.reference_path import polish

METHOD_VERSION = "1"
CONNECTIVITIES = (16, 32)
MIN_SEGMENTS = 64                 # first polish resolution K (segments); refined by doubling
MAX_SEGMENTS = 1024               # ... up to this many
REFINE_TOL = 1e-4                 # ... until K and 2K agree to this (relative)
CELLS_PER_SEGMENT = 4             # K grows with the path: at most ~4 grid cells per segment
LOCAL_OPTIONS = {"maxiter": 5000, "maxcor": 30, "ftol": 1e-15, "gtol": 1e-10}


@dataclass(frozen=True)
class Reference:
    """t_ref [s], its path (k, 2), relative error estimate, and how it was obtained."""

    t_ref: float
    path_xy: np.ndarray
    error_estimate: float
    details: dict

    def to_record(self):
        """Plain JSON data (the same types whether read from memory or from disk)."""
        return json.loads(json.dumps({"t_ref": self.t_ref, "path_xy": self.path_xy.tolist(),
                                      "error_estimate": self.error_estimate, "details": self.details}))

    @classmethod
    def from_record(cls, record):
        return cls(float(record["t_ref"]), np.asarray(record["path_xy"], dtype=float),
                   float(record["error_estimate"]), dict(record["details"]))


def is_exact(vehicle):
    """True at cruise torque (f_net == 0), where the reference is a certified shortest path."""
    return abs(vehicle.f_net) <= 1e-9 * vehicle.m * vehicle.g


def reference_key(problem):
    """Content key of the reference: terrain values, vehicle, endpoints and method; not n, nor m when exact."""
    text = json.dumps({"terrain": problem.terrain.content_hash(), "vehicle": problem.vehicle.params(),
                       "start": list(problem.start), "goal": list(problem.goal), "method": METHOD_VERSION,
                       "m": None if is_exact(problem.vehicle) else problem.m}, sort_keys=True)
    return "ref-" + hashlib.sha256(text.encode()).hexdigest()[:16]


def slowness_model(problem):
    """w(h) = 1/max(v, v_min) with v the speed at s = 0 (all of it at cruise), and dw/dh (unless
    want_grad=False: the graph build needs w only, at millions of points)."""
    vehicle = problem.vehicle
    h0 = float(problem.terrain.height(*problem.start))

    def slowness(h, want_grad=True):
        speed = vehicle.speed(0.0, h - h0)
        w = 1.0 / np.maximum(speed, vehicle.v_min)
        if not want_grad:
            return w
        return w, np.where(speed > vehicle.v_min, vehicle.climb * w * w, 0.0)
    return slowness


def reference(problem, cache=True):
    """The reference of the problem's terrain, vehicle and endpoints, cached by content (see module doc)."""
    key = reference_key(problem)
    record = reference_cache.load(key) if cache else None
    if record is None:
        record = compute_reference(problem).to_record()
        reference_cache.store(key, record)
    return Reference.from_record(record)


def segments_for(problem, path_xy):
    """Polish resolution K for a path: MIN_SEGMENTS or ~CELLS_PER_SEGMENT grid cells per segment."""
    cell = min(np.diff(problem.terrain.x).min(), np.diff(problem.terrain.y).min())
    length = float(np.sum(np.hypot(*np.diff(path_xy, axis=0).T)))
    return max(MIN_SEGMENTS, int(np.ceil(length / (CELLS_PER_SEGMENT * cell))))


def compute_reference(problem):
    """Graph shortest paths (16, 32), polish each at K, then double K until the time settles; no cache."""
    clock = time.perf_counter()
    slowness = slowness_model(problem)
    w_only = functools.partial(slowness, want_grad=False)
    edges = grid_edges(problem.terrain, w_only, max(CONNECTIVITIES))
    graphs = {c: shortest_path(problem.terrain, w_only, problem.start, problem.goal, c, edges)
              for c in CONNECTIVITIES}
    graph_seconds = time.perf_counter() - clock
    exact = is_exact(problem.vehicle)
    refine = _polish_free if exact else _polish_monotone
    cap = MAX_SEGMENTS if exact else max(4, problem.m // 2)
    segments = min(cap // 2, segments_for(problem, graphs[max(CONNECTIVITIES)].xy))
    coarse = {c: refine(problem, slowness, g.xy, segments) for c, g in graphs.items()}
    best = min(coarse, key=lambda c: coarse[c][1])
    times = {c: coarse[c][1] for c in CONNECTIVITIES}
    xy, t_prev = coarse[best]
    ladder = [(segments, t_prev)]
    while 2 * segments <= cap:
        segments *= 2
        xy, t_ref = refine(problem, slowness, xy, segments)
        ladder.append((segments, t_ref))
        refinement_error = abs(t_prev - t_ref) / t_ref
        if refinement_error <= REFINE_TOL:
            break
        t_prev = t_ref
    t_ref = ladder[-1][1]
    connectivity_error = (max(times.values()) - min(times.values())) / t_ref
    details = {
        "exact": bool(exact), "method": "free-polyline" if exact else "waypoint-polyline",
        "method_version": METHOD_VERSION,
        "graph_time": {str(c): g.time for c, g in graphs.items()},
        "graph_edges": {str(c): g.n_edges for c, g in graphs.items()},
        "polished_time": {str(c): t for c, t in times.items()}, "chosen_connectivity": best,
        "refinement": ladder, "segments": segments,
        "connectivity_error": connectivity_error, "refinement_error": refinement_error,
        "x_monotone": bool(np.all(np.diff(xy[:, 0]) >= 0)),
        "straight_time": problem.straight_time,
        "graph_seconds": graph_seconds, "total_seconds": time.perf_counter() - clock,
    }
    if not exact:
        details["note"] = ("f_net != 0: speed depends on arc length, so t_ref is a best-effort local "
                           "optimum of the x-monotone polyline seeded by the s-free graph, not a global minimum")
    return Reference(float(t_ref), xy, max(connectivity_error, refinement_error), details)


def _polish_free(problem, slowness, seed_xy, segments):
    """Free-polyline polish (two passes: the second re-spaces the vertices along the first's result)."""
    xy, _, _ = polish(problem.terrain, slowness, seed_xy, segments)
    xy, t, _ = polish(problem.terrain, slowness, xy, segments)
    return xy, t


def _polish_monotone(problem, slowness, seed_xy, segments):
    """Polish of the Problem polyline with `segments - 1` waypoints (the exact model, any torque)."""
    fine = problem.with_n(segments - 1)
    y = polish_waypoints(fine.value_and_grad, sample_at_x(seed_xy, fine.x_nodes), fine.bounds).x
    return fine.path_xy(y), fine.mission_time(y)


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


def polish_waypoints(fg, y0, bounds, max_evals=None):
    """L-BFGS-B on fg(y) -> (time, gradient) from y0 clipped into bounds (lo, hi); the scipy result."""
    lo, hi = bounds
    options = dict(LOCAL_OPTIONS, **({} if max_evals is None else {"maxfun": int(max_evals)}))
    result = minimize(fg, np.clip(y0, lo, hi), jac=True, method="L-BFGS-B", bounds=list(zip(lo, hi)),
                      options=options)
    return result


def reference_seeded_optimum(problem, ref=None, cache=True):
    """The problem's N-waypoint optimum polished from its reference path: (y, mission time).

    `ref` (optional) must be `reference(problem)`; passing it saves the lookup.
    """
    key = f"seeded-{problem.key}-{reference_key(problem)[4:]}"
    record = reference_cache.load(key) if cache else None
    if record is None:
        ref = reference(problem, cache=cache) if ref is None else ref
        y = polish_waypoints(problem.value_and_grad, sample_at_x(ref.path_xy, problem.x_nodes), problem.bounds).x
        record = {"y": y.tolist(), "mission_time": float(problem.mission_time(y))}
        reference_cache.store(key, record)
    return np.asarray(record["y"], dtype=float), float(record["mission_time"])

