"""Distinct corridors of the grid graph and their polish: the candidate basins of the reference.

Dijkstra from the start and from the goal gives D(v) = d_start(v) + d_goal(v), the cost of the best path
through node v. A node where D is a local minimum along its grid column or row is the via node of a locally
best corridor. Taken by increasing D, a via node more than SEPARATION cells from the cells that every
corridor taken so far crosses opens a new one (the path start -> v -> goal). The first corridor is the
graph's shortest path, so its gain g (graph cost minus polished time, relative) is the graph's own error; the
corridors are polished in order until the next one's cost, less SAFETY * g of it, cannot beat the best
polished time (where every polish ended above its graph cost, g < 0, the next one is taken to lose at least
|g| / SAFETY: graph costs on a coarse grid may read a steep slowness low). When MAX_CORRIDORS were polished
first, that shortfall is the basin error. The shortest
paths of the coarser stencils are polished too (first): a basin's gain varies, and a coarse graph may rank
it first.
"""
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import binary_dilation
from scipy.spatial.distance import cdist

from roverbench.problems.reference.graph import cell_size
from roverbench.problems.reference.polyline import arc_lengths, resample

SEPARATION = 1          # grid cells from the crossed cells of the corridors taken to a new via node
SAME_BASIN = 1          # grid cells (Hausdorff) within which two polished corridors are one basin
SAFETY = 3.0            # an unpolished corridor may gain up to this times the first one's relative gain
MAX_CORRIDORS = 32      # polished corridors at most


@dataclass(frozen=True)
class Basin:
    """One polished corridor: its graph cost [s], polished time [s], vertices (k, 2) and polish segments."""

    graph_time: float
    time: float
    xy: np.ndarray
    segments: int


def via_nodes(graph, dist):
    """(D, node) of the grid nodes where D is a local minimum along a column or a row, by increasing D."""
    shape = (graph.terrain.x.size, graph.terrain.y.size)
    total = (dist[0, :graph.n_grid] + dist[1, :graph.n_grid]).reshape(shape)
    minimal = np.zeros(shape, dtype=bool)
    for axis in (0, 1):
        pad = [(0, 0), (0, 0)]
        pad[axis] = (1, 1)
        padded = np.pad(total, pad, constant_values=np.inf)
        before, after = (np.take(padded, range(k, k + shape[axis]), axis=axis) for k in (0, 2))
        minimal |= (total <= before) & (total <= after)
    nodes = np.flatnonzero(minimal.ravel() & np.isfinite(total.ravel()))
    order = np.argsort(total.ravel()[nodes], kind="stable")
    return total.ravel()[nodes[order]], nodes[order]


def _near(terrain, xy):
    """Grid mask (flat) of the nodes within SEPARATION cells of a corner of a cell the polyline xy crosses."""
    points = resample(xy, max(1, int(np.ceil(2 * arc_lengths(xy)[-1] / cell_size(terrain)))))
    mask = np.zeros((terrain.x.size, terrain.y.size), dtype=bool)
    i = np.clip(np.searchsorted(terrain.x, points[:, 0]), 1, terrain.x.size - 1)
    j = np.clip(np.searchsorted(terrain.y, points[:, 1]), 1, terrain.y.size - 1)
    for di in (0, 1):
        for dj in (0, 1):
            mask[i - di, j - dj] = True
    return binary_dilation(mask, np.ones((2 * SEPARATION + 1,) * 2, dtype=bool)).ravel()


def corridors(graph, dist, pred):
    """(graph cost, vertices) of distinct corridors by increasing cost (a generator; see the module doc)."""
    taken = np.zeros(graph.n_grid, dtype=bool)
    for cost, node in zip(*via_nodes(graph, dist)):
        if taken[node]:
            continue
        xy = graph.path(pred, node)
        taken |= _near(graph.terrain, xy)
        yield float(cost), xy


def _hausdorff(a, b, spacing):
    """Symmetric Hausdorff distance [m] between two polylines, from points at most `spacing` apart."""
    points = [resample(xy, max(1, int(np.ceil(arc_lengths(xy)[-1] / spacing)))) for xy in (a, b)]
    d = cdist(*points)
    return max(d.min(axis=0).max(), d.min(axis=1).max())


def explore(candidates, polish_one, separation, limit=MAX_CORRIDORS, seeds=()):
    """Polish `seeds`, then the candidates in order (both (graph cost, vertices); polish_one(vertices) ->
    (vertices, time, segments)) until the rule of the module doc stops, after `limit` candidates at most:
    (basins by polished time, basin error relative to the best). Polished paths within `separation` [m]
    (Hausdorff) are one basin."""
    basins = []

    def add(cost, xy):
        vertices, t, segments = polish_one(xy)
        same = next((k for k, b in enumerate(basins) if _hausdorff(b.xy, vertices, separation / 2) <= separation),
                    None)
        if same is None:
            basins.append(Basin(cost, float(t), vertices, segments))
        else:
            kept = basins[same]
            better = (float(t), vertices, segments) if t < kept.time else (kept.time, kept.xy, kept.segments)
            basins[same] = Basin(min(cost, kept.graph_time), *better)
        basins.sort(key=lambda b: b.time)
        return t

    for cost, xy in seeds:
        add(cost, xy)
    gain = None                     # the first candidate's relative gain on its graph cost, once it is polished
    for polished, (cost, xy) in enumerate(candidates):
        if gain is not None:
            reach = cost * (1.0 - (SAFETY * gain if gain >= 0 else gain / SAFETY))
            if reach >= basins[0].time:
                break
            if polished == limit:
                return basins, (basins[0].time - reach) / basins[0].time
        t = add(cost, xy)
        if gain is None and np.isfinite(t):
            gain = (cost - t) / cost
    return basins, 0.0
