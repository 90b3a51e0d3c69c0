"""Shortest paths on the terrain grid: a stencil graph grown by radius, whose edges integrate a path-free cost.

Each edge cost sums an interval cost (reference.edge_costs) over SAMPLES_PER_CELL samples per grid cell
crossed. A slowness w(h) (cruise torque) costs the same both ways: the graph is undirected; the
slope-limited model's costs differ uphill and downhill: the graph is directed, and its impassable (too
steep) edges are left out. The samples of all edges with one offset (di, dj) at one fraction t form a
tensor grid, so each costs one spline evaluation on a grid. Edges that enter a keep-out zone are left out.
"""
from math import gcd

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from roverbench.problems.errors import ProblemError
from roverbench.problems.reference.zones import FreeZones

SAMPLES_PER_CELL = 3            # edge samples per grid cell crossed (|di| + |dj| cells)
ENDPOINT_RADIUS = 3             # an off-node start/goal links to nodes within this box


def stencil(radius, inner=0):
    """Primitive offsets (di, dj) of the half plane with inner < max(|di|, |dj|) <= radius: each edge once."""
    if not isinstance(radius, (int, np.integer)) or radius < 1:
        raise ProblemError(f"graph stencil radius must be an integer >= 1, got {radius!r}")
    return np.array([(di, dj) for di in range(0, radius + 1) for dj in range(-radius, radius + 1)
                     if (di > 0 or dj > 0) and gcd(di, dj) == 1 and max(di, abs(dj)) > inner], dtype=int)


def cell_size(terrain):
    """The smallest grid spacing [m]."""
    return float(min(np.diff(terrain.x).min(), np.diff(terrain.y).min()))


def connectivity(radius):
    """Neighbours of a node in the stencil of this radius: 8, 16, 32, 48, 80, 96, 144, 176, 224, 256, ..."""
    return 2 * len(stencil(radius))


def segment_costs(terrain, cost, a, b, samples):
    """(forward, backward) times along straight segments a[e] -> b[e] (arrays (E, 2)) from samples+1 points."""
    t = np.linspace(0.0, 1.0, samples + 1)
    px = a[:, :1] + t * (b[:, :1] - a[:, :1])
    py = a[:, 1:] + t * (b[:, 1:] - a[:, 1:])
    h = terrain.height(px, py)
    flat = np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])[:, None] / samples
    forward, backward = cost.intervals(flat, cost.sample(h[:, :-1]), cost.sample(h[:, 1:]))
    return np.sum(forward, axis=1), np.sum(backward, axis=1)


def offset_costs(terrain, cost, di, dj):
    """(forward, backward) costs (ni, nj) of every edge (i, j) -> (i + di, j + dj), with the tail ranges i, j."""
    x, y = terrain.x, terrain.y
    i = np.arange(max(0, -di), x.size - max(0, di))
    j = np.arange(max(0, -dj), y.size - max(0, dj))
    xa, xb, ya, yb = x[i], x[i + di], y[j], y[j + dj]
    samples = SAMPLES_PER_CELL * (abs(di) + abs(dj))
    flat = np.hypot((xb - xa)[:, None], (yb - ya)[None, :]) / samples
    forward, backward = np.zeros(flat.shape), np.zeros(flat.shape if cost.directed else 0)
    previous = None
    for t in np.linspace(0.0, 1.0, samples + 1):
        here = cost.sample(terrain.spline((1 - t) * xa + t * xb, (1 - t) * ya + t * yb))
        if previous is not None:
            step = cost.intervals(flat, previous, here)
            forward += step[0]
            if cost.directed:
                backward += step[1]
        previous = here
    return forward, backward if cost.directed else forward, i, j


class Graph:
    """The grid graph of a terrain with start and goal linked in, grown one stencil shell at a time."""

    def __init__(self, terrain, cost, start, goal, zones=()):
        self.terrain, self.cost = terrain, cost
        self.zones = FreeZones(zones) if zones else None
        self.n_grid = self.size = terrain.x.size * terrain.y.size
        self.radius, self.parts, self.ends = 0, [], []
        self.points = np.array([start, goal], dtype=float)
        for point in self.points:
            node, around = self._endpoint(point)
            if node is None:
                node, self.size = self.size, self.size + 1
                self._add(np.full(around.size, node), around, *self._link(point, around))
            self.ends.append(node)
        self._matrix = None

    @property
    def n_edges(self):
        return int(sum(part[0].size for part in self.parts))

    def node_xy(self, nodes):
        """Plane coordinates of graph nodes (the extra start/goal nodes included)."""
        nodes = np.asarray(nodes)
        ny = self.terrain.y.size
        grid = np.minimum(nodes, self.n_grid - 1)
        xy = np.column_stack((self.terrain.x[grid // ny], self.terrain.y[grid % ny]))
        for end, point in zip(self.ends, self.points):
            xy[nodes == end] = point
        return xy

    def grow(self, radius):
        """Add every stencil edge of radius up to `radius`."""
        nx, ny = self.terrain.x.size, self.terrain.y.size
        for di, dj in stencil(radius, self.radius):
            if di >= nx or abs(dj) >= ny:           # longer than the grid
                continue
            forward, backward, i, j = offset_costs(self.terrain, self.cost, di, dj)
            tails = (i[:, None] * ny + j[None, :]).ravel()
            heads = tails + di * ny + dj
            ends = () if self.zones is None else (self.node_xy(tails), self.node_xy(heads))
            self._add(tails, heads, (forward.ravel(), backward.ravel()), *ends)
        self.radius = max(self.radius, radius)

    def distances(self):
        """Dijkstra from the start and to the goal: (dist, pred), arrays (2, size); pred[1] leads to the goal."""
        if self._matrix is None:
            t, h, c = (np.concatenate(p) for p in zip(*self.parts))
            self._matrix = csr_matrix((c, (t, h)), shape=(self.size, self.size))
        if self.cost.directed:
            runs = [dijkstra(m, directed=True, indices=end, return_predecessors=True)
                    for m, end in ((self._matrix, self.ends[0]), (self._matrix.T.tocsr(), self.ends[1]))]
            dist, pred = (np.vstack(part) for part in zip(*runs))
        else:
            dist, pred = dijkstra(self._matrix, directed=False, indices=self.ends, return_predecessors=True)
        if not np.isfinite(dist[0, self.ends[1]]):
            raise ProblemError("no graph path from start to goal")
        return dist, pred

    def path(self, pred, via):
        """Vertices (k, 2) of the best path start -> via -> goal from both predecessor trees."""
        chains = []
        for k in (0, 1):
            chain = [via]
            while chain[-1] != self.ends[k]:
                chain.append(pred[k, chain[-1]])
            chains.append(chain)
        into, out = chains[0][::-1], chains[1]
        while len(into) > 1 and len(out) > 1 and into[-2] == out[1]:     # a spur out to `via` and back
            into.pop()
            out.pop(0)
        return self.node_xy(np.array(into + out[1:]))

    def _add(self, tails, heads, costs, a=None, b=None):
        """Add edges with (forward, backward) costs: one undirected edge, or one each way when directed;
        impassable (inf) ones and, with zones, those crossing a zone are left out."""
        keep = np.ones(tails.size, dtype=bool) if self.zones is None or a is None else ~self.zones.crossing(a, b)
        pairs = ((tails, heads, costs[0]), (heads, tails, costs[1])) if self.cost.directed else ((tails, heads,
                                                                                                 costs[0]),)
        for t, h, c in pairs:
            passable = keep & np.isfinite(c)
            self.parts.append((t[passable], h[passable], c[passable]))
        self._matrix = None

    def _endpoint(self, point):
        """Grid index of the node at `point`, or None and the nodes around it to link it to."""
        x, y = self.terrain.x, self.terrain.y
        i = int(np.clip(np.searchsorted(x, point[0]), 0, x.size - 1))
        j = int(np.clip(np.searchsorted(y, point[1]), 0, y.size - 1))
        for ci in (i - 1, i):
            for cj in (j - 1, j):
                if 0 <= ci < x.size and 0 <= cj < y.size and x[ci] == point[0] and y[cj] == point[1]:
                    return ci * y.size + cj, None
        ii, jj = np.meshgrid(np.arange(max(0, i - ENDPOINT_RADIUS), min(x.size, i + ENDPOINT_RADIUS)),
                             np.arange(max(0, j - ENDPOINT_RADIUS), min(y.size, j + ENDPOINT_RADIUS)), indexing="ij")
        return None, (ii * y.size + jj).ravel()

    def _link(self, point, nodes):
        """(costs, a, b) of the edges from an off-node endpoint to the grid nodes around it."""
        xy = self.node_xy(nodes)
        a = np.broadcast_to(np.asarray(point, dtype=float), xy.shape)
        cells = np.hypot(*(xy - a).T) / cell_size(self.terrain)
        samples = max(2, int(np.ceil(SAMPLES_PER_CELL * 2 * cells.max())))
        return segment_costs(self.terrain, self.cost, a, xy, samples), a, xy
