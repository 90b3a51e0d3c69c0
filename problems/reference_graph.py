"""Shortest path on the terrain grid: a dense stencil graph whose edges integrate the slowness field.

At cruise torque the slowness w depends on position only, so each edge cost (the trapezoid rule on
w over several samples, times the 3D arc length through H) is the same both ways: the graph is
undirected, which is the directed graph with equal costs in both directions.
"""
from dataclasses import dataclass
from math import gcd

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from roverbench.problems.errors import ProblemError

STENCIL_RADIUS = {8: 1, 16: 2, 32: 3, 48: 4}   # connectivity -> largest |offset| in grid cells
SAMPLES_PER_CELL = 4                            # edge samples per grid cell of the longer offset
ENDPOINT_RADIUS = 3                             # an off-node start/goal links to nodes within this box


@dataclass(frozen=True)
class GraphPath:
    """A grid shortest path: its vertices (k, 2), its graph cost [s] and the graph's size."""

    xy: np.ndarray
    time: float
    connectivity: int
    n_edges: int


def stencil(connectivity):
    """Primitive offsets (di, dj) of the half plane: each undirected edge once."""
    if connectivity not in STENCIL_RADIUS:
        raise ProblemError(f"graph connectivity must be one of {sorted(STENCIL_RADIUS)}, got {connectivity!r}")
    r = STENCIL_RADIUS[connectivity]
    offsets = [(di, dj) for di in range(0, r + 1) for dj in range(-r, r + 1)
               if (di > 0 or dj > 0) and gcd(di, dj) == 1]
    return np.array(offsets, dtype=int)


def segment_costs(terrain, slowness, a, b, samples):
    """Time along straight segments a[e] -> b[e] (arrays (E, 2)), trapezoid on slowness at samples+1 points."""
    t = np.linspace(0.0, 1.0, samples + 1)
    px = a[:, :1] + t * (b[:, :1] - a[:, :1])
    py = a[:, 1:] + t * (b[:, 1:] - a[:, 1:])
    h = terrain.height(px, py)
    w = slowness(h)
    flat = np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])[:, None] / samples
    dl = np.sqrt(flat ** 2 + np.diff(h, axis=1) ** 2)
    return np.sum(dl * 0.5 * (w[:, 1:] + w[:, :-1]), axis=1)


def grid_edges(terrain, slowness, connectivity):
    """All stencil edges of the grid: (tail index, head index, cost, radius) with node index i*ny + j."""
    nx, ny = terrain.x.size, terrain.y.size
    index = np.arange(nx * ny).reshape(nx, ny)
    tails, heads, costs, radii = [], [], [], []
    for di, dj in stencil(connectivity):
        i = np.arange(max(0, -di), nx - max(0, di))
        j = np.arange(max(0, -dj), ny - max(0, dj))
        if i.size == 0 or j.size == 0:
            continue
        ii, jj = np.meshgrid(i, j, indexing="ij")
        a = np.column_stack((terrain.x[ii.ravel()], terrain.y[jj.ravel()]))
        b = np.column_stack((terrain.x[ii.ravel() + di], terrain.y[jj.ravel() + dj]))
        radius = max(abs(di), abs(dj))
        tails.append(index[ii, jj].ravel())
        heads.append(index[ii + di, jj + dj].ravel())
        costs.append(segment_costs(terrain, slowness, a, b, SAMPLES_PER_CELL * radius))
        radii.append(np.full(a.shape[0], radius))
    return tuple(np.concatenate(parts) for parts in (tails, heads, costs, radii))


def _endpoint(terrain, point):
    """Grid index of the node at `point`, or None and the nodes around it to link it to."""
    nx, ny = terrain.x.size, terrain.y.size
    i = int(np.clip(np.searchsorted(terrain.x, point[0]), 0, nx - 1))
    j = int(np.clip(np.searchsorted(terrain.y, point[1]), 0, ny - 1))
    for ci in (i - 1, i):
        for cj in (j - 1, j):
            if 0 <= ci < nx and 0 <= cj < ny and terrain.x[ci] == point[0] and terrain.y[cj] == point[1]:
                return ci * ny + cj, None
    ii, jj = np.meshgrid(np.arange(max(0, i - ENDPOINT_RADIUS), min(nx, i + ENDPOINT_RADIUS)),
                         np.arange(max(0, j - ENDPOINT_RADIUS), min(ny, j + ENDPOINT_RADIUS)), indexing="ij")
    return None, (ii * ny + jj).ravel()


def _node_xy(terrain, nodes):
    ny = terrain.y.size
    return np.column_stack((terrain.x[nodes // ny], terrain.y[nodes % ny]))


def _link(terrain, slowness, point, nodes, extra):
    """Edges from an off-node endpoint (graph index `extra`) to the grid nodes around it."""
    xy = _node_xy(terrain, nodes)
    a = np.broadcast_to(np.asarray(point, dtype=float), xy.shape)
    cells = np.hypot(*(xy - a).T) / min(np.diff(terrain.x).min(), np.diff(terrain.y).min())
    samples = max(2, int(np.ceil(SAMPLES_PER_CELL * cells.max())))
    return np.full(nodes.size, extra), nodes, segment_costs(terrain, slowness, a, xy, samples)


def shortest_path(terrain, slowness, start, goal, connectivity=32, edges=None):
    """Dijkstra from start to goal on the stencil graph; `edges` from `grid_edges` (any larger stencil) is reused."""
    radius = STENCIL_RADIUS.get(connectivity)
    if radius is None:
        raise ProblemError(f"graph connectivity must be one of {sorted(STENCIL_RADIUS)}, got {connectivity!r}")
    tails, heads, costs, radii = grid_edges(terrain, slowness, connectivity) if edges is None else edges
    keep = radii <= radius
    parts = [(tails[keep], heads[keep], costs[keep])]
    n_grid = size = terrain.x.size * terrain.y.size
    ends = []
    for point in (start, goal):
        node, around = _endpoint(terrain, point)
        if node is None:
            node, size = size, size + 1
            parts.append(_link(terrain, slowness, point, around, node))
        ends.append(node)
    t, h, c = (np.concatenate(p) for p in zip(*parts))
    graph = coo_matrix((c, (t, h)), shape=(size, size)).tocsr()
    dist, pred = dijkstra(graph, directed=False, indices=ends[0], return_predecessors=True)
    if not np.isfinite(dist[ends[1]]):
        raise ProblemError("no graph path from start to goal")
    chain = [ends[1]]
    while chain[-1] != ends[0]:
        chain.append(pred[chain[-1]])
    chain = np.array(chain[::-1])
    xy = np.empty((chain.size, 2))
    on_grid = chain < n_grid
    xy[on_grid] = _node_xy(terrain, chain[on_grid])
    xy[0], xy[-1] = start, goal
    return GraphPath(xy, float(dist[ends[1]]), connectivity, int(c.size))
