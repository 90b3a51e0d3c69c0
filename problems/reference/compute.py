"""The continuous reference: t_ref, the time of a feasible path (an upper bound on the optimum over all paths),
and how far below it the optimum can lie (error_estimate, relative; t_ref_lower = t_ref (1 - error_estimate)).

1. Connectivity: Dijkstra on the terrain's grid, the stencil grown (16-, 32-, 48-, 96-, 176-, 256-connected)
   until its cost changes by less than GRAPH_TOL (reference.graph).
2. Basins: its distinct corridors (reference.basins), each polished at coarse resolution (about CELLS_PER_SEGMENT
   grid cells per segment), until none left could beat the best; the ones within FINALIST_MARGIN go on.
3. Resolution: the graph again on lattices of half and a quarter of the grid's spacing (and an eighth under the
   slope limit, whose polish keeps a vertex at each of its start's corners, so a finer start polishes lower), in
   bands around the finalists (refinement where the path runs, not over the whole map).
4. Polish ladder: the finalists and the finest band path polished at about one cell per segment, the best then
   at twice, four times ... the segments (reference.freepath, reference.waypoints); every value is the path's
   continuous time, and a path that breaks the slope limit or a zone when read continuously counts as inf.
5. The lower end: the ladder's geometric tail (reference.extrapolate), the scatter of the resolution levels, plus
   the basin shortfall. The scatter: the two finest levels' graph paths each polished up the whole ladder (the
   same segment counts) end this far apart, as a finer start may land that much lower again; compared at the
   ladder's first level instead, a coarse polish's sensitivity to its start would be counted as well. A tail
   the ladder cannot back up (not shrinking) is a wide one; details["converged"] is False unless the ladder
   shrinks geometrically and the resolution levels either shrink geometrically at the first level or end
   within the ladder's own tolerance of each other.

Where the speed depends on the path's history (the exact model, the seed model off cruise torque) the graph runs
on the s-free slowness and the polish is the Problem's own x-monotone polyline: the interval then describes
that polish's convergence, not a global certificate, and details["exact"] is False.
"""
import hashlib
import itertools
import json
import math
import time
from dataclasses import dataclass

import numpy as np

from roverbench.problems.errors import ProblemError
from roverbench.problems.reference import REFERENCE_VERSION
from roverbench.problems.reference import cache as reference_cache
from roverbench.problems.reference.basins import MAX_CORRIDORS, SAME_BASIN, corridors, explore
from roverbench.problems.reference.continuous import CHECK_SPACING, read, segment_slopes
from roverbench.problems.reference.edge_costs import edge_model
from roverbench.problems.reference.extrapolate import Tail, tail
from roverbench.problems.reference.freepath import free_polish
from roverbench.problems.reference.graph import Graph, Lattice, cell_size, connectivity
from roverbench.problems.reference.polyline import arc_lengths
from roverbench.problems.reference.waypoints import WaypointPolish, polish_problem, polish_waypoints, sample_at_x
from roverbench.problems.slopes import SLOPE_TOLERANCE_DEG

__all__ = ["Reference", "compute_reference", "polish_waypoints", "reference", "reference_key",
           "reference_seeded_optimum", "sample_at_x"]

RADII = (2, 3, 4, 6, 8, 10)       # stencil radii in turn: 16-, 32-, 48-, 96-, 176-, 256-connected
MIN_LEVELS = 3                    # the graph grows to 48-connected at least, ...
GRAPH_TOL = 5e-4                  # ... then until its cost changes by less than this (relative)
CELLS_PER_SEGMENT = 4             # the basins are compared polished at about this many cells per segment
MIN_SEGMENTS = 64                 # ... and at least this many segments
FINALIST_MARGIN = 2e-3            # basins within this of the best (relative) go on to the resolution levels ...
MAX_FINALISTS = 3                 # ... at most this many
BANDS = ((2, 2.0), (4, 1.0))      # resolution levels: (grid spacing / lattice spacing, band half-width in cells)
SLOPE_BANDS = BANDS + ((8, 0.5),)  # ... under the slope limit
LADDER_CELLS = 1.0                # the ladder starts at about one grid cell per segment
LADDER_STEPS = 4                  # doublings at most
MAX_SEGMENTS = 4096               # ... and segments at most (free polylines), ...
SLOPE_SEGMENTS = 16384            # ... under the slope limit (its polish starts with a vertex per corner), ...
WAYPOINT_SEGMENTS = 1024          # ... or this many for the waypoint polish (its kernel samples grow with K)
LADDER_TOL = 2e-4                 # the ladder stops once its converged tail is below this (relative)
MAX_STARTS = 8                    # polished corridors kept in the record (multistart's reference starts)
VERIFY_PASSES = 4                 # a graph path too steep between its samples: edges banned, Dijkstra again


@dataclass(frozen=True)
class Reference:
    """t_ref [s] (the time of path_xy, a feasible path), how far below it the optimum can lie (relative), how."""

    t_ref: float
    path_xy: np.ndarray
    error_estimate: float
    details: dict

    @property
    def t_ref_lower(self):
        """The lower end of the interval [t_ref_lower, t_ref] the optimum lies in, by the refinement's estimate."""
        return self.t_ref * (1.0 - self.error_estimate)

    @property
    def converged(self):
        """False when the refinement could not back its estimate up (then the interval is a wide one)."""
        return bool(self.details.get("converged", False))

    def to_record(self):
        """Plain JSON data (the same types whether read from memory or from disk)."""
        return json.loads(json.dumps({"t_ref": self.t_ref, "path_xy": self.path_xy.tolist(),
                                      "error_estimate": self.error_estimate, "details": self.details}))

    @classmethod
    def from_record(cls, record):
        return cls(float(record["t_ref"]), np.asarray(record["path_xy"], dtype=float),
                   float(record["error_estimate"]), dict(record["details"]))


def is_exact(vehicle):
    """True where the graph's edge costs are the model's own (cruise-torque seed model, slope-limited)."""
    cruise = vehicle.MODEL == "seed" and abs(vehicle.f_net) <= 1e-9 * vehicle.m * vehicle.g
    return cruise or vehicle.MODEL == "slope-limited"


def reference_key(problem):
    """Content key of the reference: terrain values, vehicle, endpoints, zones and method; not n, nor m (its
    paths are read continuously)."""
    text = json.dumps({"terrain": problem.terrain.content_hash(), "vehicle": problem.vehicle.params(),
                       "start": list(problem.start), "goal": list(problem.goal), "zones": problem.zone_specs,
                       "method": REFERENCE_VERSION}, sort_keys=True)
    return "ref-" + hashlib.sha256(text.encode()).hexdigest()[:16]


def reference(problem, cache=True):
    """The reference of the problem's terrain, vehicle and endpoints, cached by content (see module doc)."""
    key = reference_key(problem)
    record = reference_cache.load(key) if cache else None
    if record is None:
        record = compute_reference(problem).to_record()
        reference_cache.store(key, record)
    return Reference.from_record(record)


def segments_for(problem, path_xy, cells=CELLS_PER_SEGMENT):
    """Polish resolution K for a path: about `cells` grid cells per segment, MIN_SEGMENTS at least."""
    return max(MIN_SEGMENTS, int(np.ceil(arc_lengths(path_xy)[-1] / (cells * cell_size(problem.terrain)))))


def bands_for(problem):
    """The resolution levels of the problem's reference (see the module doc)."""
    return SLOPE_BANDS if problem.vehicle.MODEL == "slope-limited" else BANDS


def compute_reference(problem, radii=RADII, limit=MAX_CORRIDORS, bands=None, ladder_steps=LADDER_STEPS):
    """The reference computed (no cache): see the module doc; the arguments set how far each stage refines
    (bands None: bands_for(problem))."""
    bands = bands_for(problem) if bands is None else bands
    clock, cpu = time.perf_counter(), time.process_time()
    model = edge_model(problem)
    graph = Graph(problem.terrain, model, problem.start, problem.goal, problem.zones)
    levels, shortest, graph_error = [], [], 0.0
    for radius in radii:
        graph.grow(radius)
        dist, pred, xy = verified_path(graph, problem)
        levels.append({"radius": radius, "connectivity": connectivity(radius), "edges": graph.n_edges,
                       "time": float(dist[0, graph.ends[1]])})
        shortest.append((levels[-1]["time"], xy))
        if len(levels) > 1:
            graph_error = abs(levels[-2]["time"] - levels[-1]["time"]) / levels[-1]["time"]
            if len(levels) >= MIN_LEVELS and graph_error <= GRAPH_TOL:
                break
    graph_seconds = time.perf_counter() - clock
    polisher = free_polish(problem)
    free = polisher is not None
    polisher = polisher or WaypointPolish(problem)

    def coarse(xy):
        segments = min(MAX_SEGMENTS, segments_for(problem, xy))
        return (*polisher.polish(xy, segments), segments)

    found = corridors(graph, dist, pred)
    if not free:                # a waypoint polish is local and costly: the graph's best corridor only
        found = itertools.islice(found, 1)
    basins, basin_error = explore(found, coarse, SAME_BASIN * cell_size(problem.terrain), limit,
                                  shortest[:-1] if free else ())
    basin_seconds = time.perf_counter() - clock - graph_seconds
    best = basins[0].time
    finalists = [b for b in basins if b.time <= best * (1 + FINALIST_MARGIN)][:MAX_FINALISTS] or basins[:1]
    resolution = _resolution(problem, model, graph.radius, shortest[-1][1], finalists, bands)
    levels_paths = [shortest[-1][1]] + [path for _, path in resolution]
    if not free:                # a waypoint polish per level costs seconds: the finest level's path only
        levels_paths = levels_paths[-1:]
    starts = [b.xy for b in finalists] + levels_paths
    cap = (SLOPE_SEGMENTS if problem.vehicle.MODEL == "slope-limited" else MAX_SEGMENTS) if free else WAYPOINT_SEGMENTS
    ladder, ladder_time, ladder_xy, first = _ladder(problem, polisher, starts, cap, ladder_steps)
    ends = _level_ends(polisher, first, len(finalists), ladder, cap)
    first = [float(t) for _, t in first]
    candidates = [(ladder_time, ladder_xy)] + [(b.time, b.xy) for b in basins]
    candidates += [(level["continuous"], path) for level, path in resolution]
    candidates += [(read_time(problem, path), path) for _, path in shortest[-1:]]
    candidates += [(t, path) for t, path in ends if path is not None]
    t_ref, xy = min(candidates, key=lambda c: c[0])
    if not np.isfinite(t_ref):
        raise ProblemError("no feasible path from start to goal: every graph path and polish breaks the slope "
                           "limit or a zone when read continuously")
    estimate = ladder_tail(ladder)
    below = max(0.0, estimate.below - (ladder_time - t_ref)) if np.isfinite(ladder_time) else estimate.below
    by_resolution = resolution_scatter(first[len(finalists):], [t for t, _ in ends], LADDER_TOL * t_ref)
    error_estimate = (below + by_resolution.below) / t_ref + basin_error
    converged = estimate.converged and by_resolution.converged and basin_error == 0.0
    reading = read(problem, xy)
    details = {
        "exact": is_exact(problem.vehicle), "method": "free-polyline" if free else "waypoint-polyline",
        "model": problem.vehicle.MODEL, "method_version": REFERENCE_VERSION,
        "t_ref_lower": t_ref * (1.0 - error_estimate), "converged": converged,
        "graph": levels, "graph_error": graph_error,
        "basins": [[b.graph_time, b.time] for b in basins], "basin_error": basin_error,
        "basin_spread": (basins[1].time - basins[0].time) / basins[0].time if len(basins) > 1 else 0.0,
        "corridors": [b.xy.tolist() for b in basins[:MAX_STARTS] if np.isfinite(b.time)],
        "finalists": len(finalists), "resolution": [level for level, _ in resolution],
        "refinement": ladder, "segments": ladder[-1][0], "refinement_ratio": estimate.ratio,
        "refinement_error": below / t_ref, "resolution_polished": first[len(finalists):],
        "resolution_laddered": [t for t, _ in ends],
        "resolution_error": by_resolution.below / t_ref, "resolution_ratio": by_resolution.ratio,
        "check_spacing": CHECK_SPACING, "max_slope_deg": reading.max_slope_deg,
        "x_monotone": bool(np.all(np.diff(xy[:, 0]) >= 0)),
        "zones": problem.zone_specs, "max_violation": reading.max_violation,
        "straight_time": problem.straight_time,
        "graph_seconds": graph_seconds, "basin_seconds": basin_seconds, "total_seconds": time.perf_counter() - clock,
        "cpu_seconds": time.process_time() - cpu,
    }
    if not details["exact"]:
        details["note"] = ("the speed depends on arc length, so t_ref is a best-effort local optimum of the "
                           "x-monotone polyline seeded by the s-free graph, not a global minimum; its interval "
                           "is the polish's convergence")
    return Reference(float(t_ref), np.asarray(xy, dtype=float), float(error_estimate), details)


def read_time(problem, xy):
    """The continuous time of a path, inf when it is not feasible."""
    reading = read(problem, xy)
    return reading.time if reading.feasible else math.inf


def ladder_tail(ladder):
    """The Tail below the ladder's best: of its running best; a last step that failed (inf) is not converged,
    and then the tail is the whole decrease the ladder showed at least."""
    values = [t for _, t in ladder if np.isfinite(t)]
    if not values:
        return Tail(math.inf, None, False)
    estimate = tail(list(np.minimum.accumulate(values)))
    if np.isfinite(ladder[-1][1]):
        return estimate
    return Tail(max(estimate.below, values[0] - min(values)), estimate.ratio, False)


def resolution_scatter(values, ends, tolerance):
    """The Tail the resolution levels leave: `values` their graph paths polished alike at the ladder's first level
    (grid spacing first), `ends` the two finest ones polished up the whole ladder. Below: how far apart the ends
    are (a finer start may land that much lower again); converged when the running best of `values` shrinks
    geometrically or the ends agree within `tolerance` [s] (the ladder, not the start, then sets the time)."""
    finite = [t for t in values if np.isfinite(t)]
    if len(finite) < 2:
        return Tail(0.0, None, len(finite) == len(values))
    shape = tail(list(np.minimum.accumulate(finite)))
    if len(ends) < 2 or not all(np.isfinite(ends)):
        return Tail(abs(finite[-1] - finite[-2]), shape.ratio, False)
    spread = abs(ends[-1] - ends[-2])
    agree = spread <= tolerance
    return Tail(spread, shape.ratio, (shape.converged or agree) and len(finite) == len(values))


def verified_path(graph, problem):
    """Dijkstra, and with a slope limit the shortest path read continuously: edges steeper than the limit
    between their samples are banned and Dijkstra runs again (VERIFY_PASSES at most): (dist, pred, vertices)."""
    limit = problem.vehicle.slope_limit_deg
    for _ in range(VERIFY_PASSES):
        dist, pred = graph.distances()
        chain = graph.chain(pred, graph.ends[1])
        xy = graph.node_xy(chain)
        if limit is None:
            break
        steep = segment_slopes(problem.terrain, xy) > limit + SLOPE_TOLERANCE_DEG
        if not steep.any():
            break
        graph.ban(list(zip(chain[:-1][steep], chain[1:][steep])))
    return dist, pred, xy


def _resolution(problem, model, radius, graph_path, finalists, bands):
    """The graph on finer lattices in bands around the finalists and the last path: [(level record, path)]."""
    cell = cell_size(problem.terrain)
    seeds = [b.xy for b in finalists] + [graph_path]
    out = []
    for factor, width in bands:
        lattice = Lattice.band(problem.terrain, cell / factor, seeds, width * cell)
        band = Graph(problem.terrain, model, problem.start, problem.goal, problem.zones, lattice=lattice)
        band.grow(radius)
        dist, _, path = verified_path(band, problem)
        out.append(({"spacing": cell / factor, "radius": radius, "nodes": lattice.size, "edges": band.n_edges,
                     "time": float(dist[0, band.ends[1]]), "continuous": read_time(problem, path)}, path))
        seeds = [path] + [b.xy for b in finalists]
    return out


def _ladder(problem, polisher, starts, cap, steps):
    """Polish every start at about LADDER_CELLS cells per segment, then the best at doubling segments until the
    tail is converged and below LADDER_TOL, `steps` doublings or the cap: ([(K, time)], best time, its path, every
    start's first polish (vertices, time))."""
    first = [polisher.polish(xy, min(cap, segments_for(problem, xy, LADDER_CELLS))) for xy in starts]
    xy, t = min(first, key=lambda r: r[1])
    ladder, best = [(len(xy) - 1, float(t))], (float(t), xy)
    for _ in range(steps):
        if 2 * (len(xy) - 1) > cap:
            break
        xy, t = polisher.refine(xy)
        ladder.append((len(xy) - 1, float(t)))
        if t < best[0]:
            best = (float(t), xy)
        estimate = ladder_tail(ladder)
        if len(ladder) > 2 and estimate.converged and estimate.below <= LADDER_TOL * best[0]:
            break
    return ladder, best[0], best[1], first


def _level_ends(polisher, first, skip, ladder, cap):
    """The two finest resolution levels (first[skip:], their first polishes) refined up the ladder's segment
    counts: [(last time, its path)], the ladder's own where a level was its start (path None); [] with fewer than
    two levels."""
    levels = list(range(skip, len(first)))[-2:]
    if len(levels) < 2:
        return []
    best = int(np.argmin([t for _, t in first]))
    ends = []
    for index in levels:
        if index == best:
            ends.append((float(ladder[-1][1]), None))
            continue
        xy, t = first[index]
        while np.isfinite(t) and len(xy) - 1 < ladder[-1][0] and 2 * (len(xy) - 1) <= cap:
            xy, t = polisher.refine(xy)
        ends.append((float(t), xy))
    return ends


def reference_seeded_optimum(problem, ref=None, cache=True):
    """The problem's N-waypoint optimum polished from its reference path: (y, mission time).

    With constraints (zones, a slope limit) the polish carries their penalty, and the time is inf when the point
    is not feasible at the problem's M samples. `ref` (optional) must be `reference(problem)`; passing it saves
    the lookup.
    """
    key = f"seeded-{problem.key}-{reference_key(problem)[4:]}"
    record = reference_cache.load(key) if cache else None
    if record is None:
        ref = reference(problem, cache=cache) if ref is None else ref
        y = polish_problem(problem, sample_at_x(ref.path_xy, problem.x_nodes))
        record = {"y": y.tolist(), "mission_time": float(problem.mission_time(y)) if problem.feasible(y) else np.inf}
        reference_cache.store(key, record)
    return np.asarray(record["y"], dtype=float), float(record["mission_time"])
