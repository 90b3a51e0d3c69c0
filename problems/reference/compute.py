"""The continuous global reference t_ref: grid shortest paths (Dijkstra), then a continuous polish.

At cruise torque (f_net == 0) the mission time of any path is the integral of the slowness
1/max(v0 - g (H - H(start))/v0, v_min) over the 3D arc length, so its minimum over all paths is a
shortest path. The stencil graph grows (16-, 32-, 48-, 96-, 176-connected, ...) until its cost changes
by less than GRAPH_TOL; its distinct corridors (reference.basins) are polished as free polylines (offsets
along their normals, may turn back in x) with the exact gradient, the best ones refined at K, 2K, 4K...
segments until two agree to REFINE_TOL. error_estimate (relative) is the largest of the last graph
change, the last refinement change and the basin shortfall. Keep-out zones are cut out of the graph and
kept out of the polish by a penalty.

The slope-limited model's interval time depends on the step's grade only (not on the path's history), so
its graph is exact too: directed (uphill costs more), with the edges steeper than theta_max left out. Its
objective has a kink, so no free-polyline polish: the graph's best path is the reference, unless a polish
of the Problem polyline (waypoints, slope and zone constraints by penalty) from it does better.

Otherwise (seed model off cruise torque, the exact model) the cost depends on the path's history (v
depends on s), a shortest path is not exact: the graph of the s-free slowness (the speed at s = 0 as a
function of height) only seeds local polishes of the x-monotone Problem polyline at K, 2K, ... waypoints,
and the result is flagged details["exact"] = False (an upper bound, not a certificate).
"""
import functools
import hashlib
import itertools
import json
import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from roverbench.problems.reference import cache as reference_cache
from roverbench.problems.reference.basins import MAX_CORRIDORS, SAME_BASIN, corridors, explore
from roverbench.problems.reference.cache import METHOD_VERSION
from roverbench.problems.reference.edge_costs import SlopeLimitedCost, SlownessCost
from roverbench.problems.reference.graph import Graph, cell_size, connectivity
from roverbench.problems.reference.polyline import arc_lengths, polish
from roverbench.problems.reference.zones import PENALTY_WEIGHTS, FreeZones, penalized

RADII = (2, 3, 4, 6, 8, 10)       # stencil radii in turn: 16-, 32-, 48-, 96-, 176-, 256-connected
MIN_LEVELS = 3                    # the graph grows to 48-connected at least, ...
GRAPH_TOL = 5e-4                  # ... then until its cost changes by less than this (relative)
MIN_SEGMENTS = 64                 # first polish resolution K (segments); refined by doubling
MAX_SEGMENTS = 1024               # ... up to this many
REFINE_TOL = 1e-4                 # ... until K and 2K agree to this (relative)
CELLS_PER_SEGMENT = 4             # K grows with the path: at most ~4 grid cells per segment
ZONE_PASSES = 6                   # polish passes at most with zones (their half-planes follow the path)
FINALIST_MARGIN = 1e-3            # basins within this of the best polished time at K are refined too
MAX_STARTS = 8                    # polished corridors kept in the record (multistart's reference starts)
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


def free_polish(vehicle):
    """True for the seed model at cruise torque (f_net == 0): a certified shortest path, polished as a free polyline."""
    return vehicle.MODEL == "seed" and abs(vehicle.f_net) <= 1e-9 * vehicle.m * vehicle.g


def is_exact(vehicle):
    """True where the graph's edge costs are the model's own (cruise-torque seed model, slope-limited)."""
    return free_polish(vehicle) or vehicle.MODEL == "slope-limited"


def reference_key(problem):
    """Content key of the reference: terrain values, vehicle, endpoints, zones and method; not n, nor m for a
    free polish (the others polish the m-sample Problem polyline)."""
    text = json.dumps({"terrain": problem.terrain.content_hash(), "vehicle": problem.vehicle.params(),
                       "start": list(problem.start), "goal": list(problem.goal), "zones": problem.zone_specs,
                       "method": METHOD_VERSION,
                       "m": None if free_polish(problem.vehicle) else problem.m}, sort_keys=True)
    return "ref-" + hashlib.sha256(text.encode()).hexdigest()[:16]


def slowness_model(problem):
    """w(h) = 1/max(v, v_min) with v the speed at s = 0 as a function of height (all of it at cruise, seed
    model: v0 - g dh / v0; exact model: sqrt(v0^2 - 2 g dh), energy without drag's change), and dw/dh
    (unless want_grad=False: the graph build needs w only, at millions of points)."""
    vehicle = problem.vehicle
    h0 = float(problem.terrain.height(*problem.start))
    floor = vehicle.v_min

    def slowness(h, want_grad=True):
        if vehicle.MODEL == "exact":
            u = vehicle.v0 ** 2 - 2.0 * vehicle.g * (h - h0)
            w = 1.0 / np.sqrt(np.maximum(u, floor * floor))
            return w if not want_grad else (w, np.where(u > floor * floor, vehicle.g * w ** 3, 0.0))
        speed = vehicle.speed(0.0, h - h0)
        w = 1.0 / np.maximum(speed, floor)
        if not want_grad:
            return w
        return w, np.where(speed > floor, vehicle.climb * w * w, 0.0)
    return slowness


def edge_cost(problem, slowness):
    """The graph's interval cost model for the problem's vehicle (reference.edge_costs); `slowness` is
    slowness_model(problem)."""
    if problem.vehicle.MODEL == "slope-limited":
        return SlopeLimitedCost(problem.vehicle)
    return SlownessCost(functools.partial(slowness, want_grad=False))


def reference(problem, cache=True):
    """The reference of the problem's terrain, vehicle and endpoints, cached by content (see module doc)."""
    key = reference_key(problem)
    record = reference_cache.load(key) if cache else None
    if record is None:
        record = compute_reference(problem).to_record()
        reference_cache.store(key, record)
    return Reference.from_record(record)


def segments_for(problem, path_xy, longest=np.inf):
    """Polish resolution K for a path: MIN_SEGMENTS, ~CELLS_PER_SEGMENT grid cells per segment, or segments
    of at most `longest` [m]."""
    longest = min(longest, CELLS_PER_SEGMENT * cell_size(problem.terrain))
    return max(MIN_SEGMENTS, int(np.ceil(arc_lengths(path_xy)[-1] / longest)))


def compute_reference(problem, radii=RADII, limit=MAX_CORRIDORS):
    """Grow the graph through `radii` until it converges, polish up to `limit` corridors at K, refine the
    best ones by doubling K; no cache (see the module doc)."""
    clock, cpu = time.perf_counter(), time.process_time()
    slowness = slowness_model(problem)
    graph = Graph(problem.terrain, edge_cost(problem, slowness), problem.start, problem.goal, problem.zones)
    levels, shortest, graph_error = [], [], 0.0
    for radius in radii:
        graph.grow(radius)
        dist, pred = graph.distances()
        levels.append({"radius": radius, "connectivity": connectivity(radius), "edges": graph.n_edges,
                       "time": float(dist[0, graph.ends[1]])})
        shortest.append((levels[-1]["time"], graph.path(pred, graph.ends[1])))
        if len(levels) > 1:
            graph_error = abs(levels[-2]["time"] - levels[-1]["time"]) / levels[-1]["time"]
            if len(levels) >= MIN_LEVELS and graph_error <= GRAPH_TOL:
                break
    graph_seconds = time.perf_counter() - clock
    free = free_polish(problem.vehicle)
    zones = FreeZones(problem.zones) if problem.zones else None
    refine = functools.partial(_polish_free, zones=zones) if free else _polish_monotone
    cap = MAX_SEGMENTS if free else max(4, problem.m // 2)

    def coarse(xy):
        segments = min(cap // 2, segments_for(problem, xy))
        return (*refine(problem, slowness, xy, segments), segments)

    candidates = corridors(graph, dist, pred)
    if not free:                # a waypoint polish is local and costly: the graph's best corridor only
        candidates = itertools.islice(candidates, 1)
    seeds = shortest[:-1] if free else ()
    basins, basin_error = explore(candidates, coarse, SAME_BASIN * cell_size(problem.terrain), limit, seeds)
    basin_seconds = time.perf_counter() - clock - graph_seconds
    finalists = [b for b in basins if b.time <= basins[0].time * (1 + FINALIST_MARGIN)]
    longest = np.inf if zones is None else zones.max_segment()
    ladder, xy = min((_ladder(problem, slowness, refine, b, min(cap, segments_for(problem, b.xy, longest)), cap)
                      for b in finalists), key=lambda r: r[0][-1][1])
    t_ref, method = ladder[-1][1], "free-polyline" if free else "waypoint-polyline"
    refinement_error = abs(ladder[-2][1] - t_ref) / t_ref if np.isfinite(t_ref) else 0.0
    if is_exact(problem.vehicle) and not free and levels[-1]["time"] <= t_ref:   # slope-limited: the graph path
        t_ref, xy, method, refinement_error = levels[-1]["time"], shortest[-1][1], "graph", 0.0
    details = {
        "exact": is_exact(problem.vehicle), "method": method, "model": problem.vehicle.MODEL,
        "method_version": METHOD_VERSION, "graph": levels, "graph_error": graph_error,
        "basins": [[b.graph_time, b.time] for b in basins], "basin_error": basin_error,
        "basin_spread": (basins[1].time - basins[0].time) / basins[0].time if len(basins) > 1 else 0.0,
        "corridors": [b.xy.tolist() for b in basins[:MAX_STARTS]],
        "finalists": len(finalists), "refinement": ladder, "segments": ladder[-1][0],
        "refinement_error": refinement_error, "x_monotone": bool(np.all(np.diff(xy[:, 0]) >= 0)),
        "zones": problem.zone_specs, "max_violation": zones.max_violation(xy) if zones else 0.0,
        "straight_time": problem.straight_time,
        "graph_seconds": graph_seconds, "basin_seconds": basin_seconds, "total_seconds": time.perf_counter() - clock,
        "cpu_seconds": time.process_time() - cpu,
    }
    if not details["exact"]:
        details["note"] = ("the speed depends on arc length, so t_ref is a best-effort local optimum of the "
                           "x-monotone polyline seeded by the s-free graph, not a global minimum")
    return Reference(float(t_ref), xy, max(graph_error, refinement_error, basin_error), details)


def _ladder(problem, slowness, refine, basin, floor, cap):
    """Refine a basin at 2K (at least `floor`), then doubling, until two agree to REFINE_TOL:
    ([(K, time), ...], vertices)."""
    xy, segments = basin.xy, basin.segments
    steps = [(segments, basin.time)]
    while 2 * segments <= cap:
        segments = max(2 * segments, floor) if len(steps) == 1 else 2 * segments
        xy, t = refine(problem, slowness, xy, segments)
        steps.append((segments, t))
        if not np.isfinite(t) or abs(steps[-2][1] - t) / t <= REFINE_TOL:
            break
    return steps, xy


def _polish_free(problem, slowness, seed_xy, segments, zones=None):
    """Free-polyline polish in passes, each from the last one's result (re-spaced, its zone half-planes
    re-drawn): two passes, and with zones up to ZONE_PASSES until one gains less than REFINE_TOL / 4."""
    xy, t, _ = polish(problem.terrain, slowness, seed_xy, segments, zones=zones)
    for _ in range(1 if zones is None else ZONE_PASSES - 1):
        xy, t_next, _ = polish(problem.terrain, slowness, xy, segments, zones=zones)
        t, gain = t_next, t - t_next
        if gain <= 0.25 * REFINE_TOL * t_next:
            break
    return xy, t


def _polish_monotone(problem, slowness, seed_xy, segments):
    """Polish of the Problem polyline with `segments - 1` waypoints (vertices, time; inf when infeasible)."""
    fine = problem.with_n(segments - 1)
    y = _polish_problem(fine, sample_at_x(seed_xy, fine.x_nodes))
    return fine.path_xy(y), fine.mission_time(y) if fine.feasible(y) else np.inf


def _polish_problem(problem, y0):
    """L-BFGS-B on the problem from y0; with zones, rounds of rising penalty weight (reference.zones)."""
    if not problem.zones:
        return polish_waypoints(problem.value_and_grad, y0, problem.bounds).x
    for weight in PENALTY_WEIGHTS:
        y0 = polish_waypoints(penalized(problem, weight), y0, problem.bounds).x
    return y0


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

    With zones the polish carries their penalty, and the time is inf when the point is not feasible.
    `ref` (optional) must be `reference(problem)`; passing it saves the lookup.
    """
    key = f"seeded-{problem.key}-{reference_key(problem)[4:]}"
    record = reference_cache.load(key) if cache else None
    if record is None:
        ref = reference(problem, cache=cache) if ref is None else ref
        y = _polish_problem(problem, sample_at_x(ref.path_xy, problem.x_nodes))
        record = {"y": y.tolist(), "mission_time": float(problem.mission_time(y)) if problem.feasible(y) else np.inf}
        reference_cache.store(key, record)
    return np.asarray(record["y"], dtype=float), float(record["mission_time"])

