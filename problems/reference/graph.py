"""Shortest paths on a lattice of the map: a stencil graph grown by radius, whose edges integrate a path-free cost.

The lattice is the terrain's own grid, or a finer uniform one restricted to a band around given paths (the
resolution levels: refinement where the path runs, not over the whole map). Each edge sums an interval cost
(reference.edge_costs) over SAMPLES_PER_CELL samples per lattice cell crossed, heights from the terrain's
per-cell polynomials (reference.bicubic), compiled. Undirected for a slowness, directed for the slope-limited
model, whose too-steep edges are left out; edges that enter a keep-out zone are left out too.
"""
from math import gcd

import numba
import numpy as np
from scipy.ndimage import distance_transform_edt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from roverbench.problems import memory
from roverbench.problems.errors import ProblemError
from roverbench.problems.reference.bicubic import bicubic, gradient, guess, height, walk
from roverbench.problems.reference.edge_costs import SLOPE_LIMITED, interval, slowness
from roverbench.problems.reference.zones import FreeZones

SAMPLES_PER_CELL = 3            # edge samples per lattice cell crossed (|di| + |dj| cells)
ENDPOINT_RADIUS = 3             # an off-lattice start/goal links to the nodes within this box


def stencil(radius, inner=0):
    """Primitive offsets (di, dj) of the half plane with inner < max(|di|, |dj|) <= radius: each edge once."""
    if not isinstance(radius, (int, np.integer)) or radius < 1:
        raise ProblemError(f"graph stencil radius must be an integer >= 1, got {radius!r}")
    return np.array([(di, dj) for di in range(0, radius + 1) for dj in range(-radius, radius + 1)
                     if (di > 0 or dj > 0) and gcd(di, dj) == 1 and max(di, abs(dj)) > inner], dtype=np.int64)


def cell_size(terrain):
    """The smallest grid spacing [m]."""
    return float(min(np.diff(terrain.x).min(), np.diff(terrain.y).min()))


def connectivity(radius):
    """Neighbours of a node in the stencil of this radius: 8, 16, 32, 48, 80, 96, 144, 176, 224, 256, ..."""
    return 2 * len(stencil(radius))


class Lattice:
    """Graph nodes: the points (xs[i], ys[j]) where `active` holds, numbered in row-major order."""

    def __init__(self, xs, ys, active=None):
        self.xs, self.ys = np.ascontiguousarray(xs, dtype=float), np.ascontiguousarray(ys, dtype=float)
        active = np.ones((self.xs.size, self.ys.size), dtype=bool) if active is None else active
        self.ids = np.full(active.shape, -1, dtype=np.int64)
        self.node_i, self.node_j = np.nonzero(active)
        self.ids[self.node_i, self.node_j] = np.arange(self.node_i.size)
        self.size = int(self.node_i.size)
        self.full = bool(active.all())
        self.spacing = float(min(np.diff(self.xs).min(), np.diff(self.ys).min()))

    @classmethod
    def of_terrain(cls, terrain):
        """The terrain's own grid, every node."""
        return cls(terrain.x, terrain.y)

    @classmethod
    def band(cls, terrain, spacing, paths, width):
        """A uniform lattice of at most `spacing` [m] over the map (equal steps from edge to edge: a sliver of a
        last step would set the edges' sample count), its nodes within `width` [m] of any of the polylines."""
        xs, ys = (np.linspace(lo, hi, int(np.ceil((hi - lo) / spacing - 1e-9)) + 1) for lo, hi in
                  ((terrain.x0, terrain.x1), (terrain.y0, terrain.y1)))
        seen = np.ones((xs.size, ys.size), dtype=bool)          # False on the cells the paths cross
        for xy in paths:
            xy = np.asarray(xy, dtype=float)
            lengths = np.hypot(*np.diff(xy, axis=0).T)
            for a, b, length in zip(xy[:-1], xy[1:], lengths):
                t = np.linspace(0.0, 1.0, max(2, int(np.ceil(2.0 * length / spacing)) + 1))
                px, py = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
                i = np.clip(np.searchsorted(xs, px), 1, xs.size - 1)
                j = np.clip(np.searchsorted(ys, py), 1, ys.size - 1)
                for di in (0, 1):
                    for dj in (0, 1):
                        seen[i - di, j - dj] = False
        return cls(xs, ys, distance_transform_edt(seen, sampling=spacing) <= width)

    def xy(self, nodes):
        """Plane coordinates of lattice nodes."""
        nodes = np.asarray(nodes)
        return np.column_stack((self.xs[self.node_i[nodes]], self.ys[self.node_j[nodes]]))


class Graph:
    """The lattice graph of a terrain with start and goal linked in, grown one stencil shell at a time; edges
    listed in `banned` ((tail, head) pairs) are left out (reference.feasible found them too steep between samples)."""

    def __init__(self, terrain, model, start, goal, zones=(), lattice=None):
        self.terrain, self.model = terrain, model
        self.table = bicubic(terrain).table
        self.lattice = Lattice.of_terrain(terrain) if lattice is None else lattice
        self.zones = FreeZones(zones) if zones else None
        self.n_grid = self.size = self.lattice.size
        self.radius, self.parts, self.ends, self.banned = 0, [], [], set()
        self.points = np.array([start, goal], dtype=float)
        for point_xy in self.points:
            node, around = self._endpoint(point_xy)
            if node is None:
                node, self.size = self.size, self.size + 1
                a = np.broadcast_to(point_xy, (around.size, 2))
                b = self.lattice.xy(around)
                self._add(np.full(around.size, node), around, self._segment_costs(a, b), a, b)
            self.ends.append(node)
        self._matrix = None

    @property
    def directed(self):
        return self.model.kind == SLOPE_LIMITED

    @property
    def n_edges(self):
        return int(sum(part[0].size for part in self.parts))

    def node_xy(self, nodes):
        """Plane coordinates of graph nodes (the extra start/goal nodes included)."""
        nodes = np.asarray(nodes)
        xy = self.lattice.xy(np.minimum(nodes, self.n_grid - 1)) if self.n_grid else np.zeros((nodes.size, 2))
        for end, point_xy in zip(self.ends, self.points):
            xy[nodes == end] = point_xy
        return xy

    def grow(self, radius):
        """Add every stencil edge of radius up to `radius`."""
        offsets = stencil(radius, self.radius)
        lat = self.lattice
        edges = self.n_edges + len(offsets) * lat.size * (2 if self.directed else 1)
        memory.require(edges * memory.GRAPH_BYTES_PER_EDGE, f"the reference graph at stencil radius {radius} on "
                       f"{lat.size:,} nodes ({edges:,} edges)", "set reference = false for this map, or use a "
                       "coarser terrain cell")
        tails, heads, forward, backward = _lattice_edges(*self.table, lat.xs, lat.ys, lat.ids, offsets,
                                                         SAMPLES_PER_CELL, self.model.kind, self.model.params,
                                                         self.model.tan_max)
        ends = () if self.zones is None else (lat.xy(tails), lat.xy(heads))
        self._add(tails, heads, (forward, backward), *ends)
        self.radius = max(self.radius, radius)

    def ban(self, pairs):
        """Leave these (tail, head) edges out from now on (both directions of an undirected edge)."""
        self.banned |= {tuple(map(int, p)) for p in pairs}
        if not self.directed:
            self.banned |= {(h, t) for t, h in pairs}
        self._matrix = None

    def matrix(self):
        """The sparse adjacency (size x size) of the edges not banned."""
        if self._matrix is None:
            t, h, c = (np.concatenate(p) for p in zip(*self.parts))
            if self.banned:
                codes = t.astype(np.int64) * self.size + h
                banned = np.array([a * self.size + b for a, b in self.banned], dtype=np.int64)
                keep = ~np.isin(codes, banned)
                t, h, c = t[keep], h[keep], c[keep]
            self._matrix = csr_matrix((c, (t, h)), shape=(self.size, self.size))
        return self._matrix

    def distances(self):
        """Dijkstra from the start and to the goal: (dist, pred), arrays (2, size); pred[1] leads to the goal."""
        matrix = self.matrix()
        if self.directed:
            runs = [dijkstra(m, directed=True, indices=end, return_predecessors=True)
                    for m, end in ((matrix, self.ends[0]), (matrix.T.tocsr(), self.ends[1]))]
            dist, pred = (np.vstack(part) for part in zip(*runs))
        else:
            dist, pred = dijkstra(matrix, directed=False, indices=self.ends, return_predecessors=True)
        if not np.isfinite(dist[0, self.ends[1]]):
            raise ProblemError("no graph path from start to goal")
        return dist, pred

    def chain(self, pred, via):
        """Graph nodes of the best path start -> via -> goal from both predecessor trees."""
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
        return np.array(into + out[1:])

    def path(self, pred, via):
        """Vertices (k, 2) of the best path start -> via -> goal from both predecessor trees."""
        return self.node_xy(self.chain(pred, via))

    def _segment_costs(self, a, b):
        """(forward, backward) costs of straight segments a[e] -> b[e] ((E, 2) arrays), inf where impassable."""
        cells = np.hypot(*(b - a).T) / self.lattice.spacing
        samples = max(2, int(np.ceil(SAMPLES_PER_CELL * 2 * cells.max())))
        return _segments(*self.table, np.ascontiguousarray(a), np.ascontiguousarray(b), samples,
                         self.model.kind, self.model.params, self.model.tan_max)

    def _add(self, tails, heads, costs, a=None, b=None):
        """Add edges with (forward, backward) costs: one undirected edge, or one each way when directed;
        impassable (inf) ones and, with zones, those crossing a zone are left out."""
        keep = np.ones(tails.size, dtype=bool) if self.zones is None or a is None else ~self.zones.crossing(a, b)
        pairs = ((tails, heads, costs[0]), (heads, tails, costs[1])) if self.directed else ((tails, heads,
                                                                                            costs[0]),)
        for t, h, c in pairs:
            passable = keep & np.isfinite(c)
            self.parts.append((t[passable], h[passable], c[passable]))
        self._matrix = None

    def _endpoint(self, point_xy):
        """Node of the lattice at `point_xy`, or None and the active nodes around it to link it to."""
        lat = self.lattice
        x, y = lat.xs, lat.ys
        i = int(np.clip(np.searchsorted(x, point_xy[0]), 0, x.size - 1))
        j = int(np.clip(np.searchsorted(y, point_xy[1]), 0, y.size - 1))
        for ci in (i - 1, i):
            for cj in (j - 1, j):
                if (0 <= ci < x.size and 0 <= cj < y.size and x[ci] == point_xy[0] and y[cj] == point_xy[1]
                        and lat.ids[ci, cj] >= 0):
                    return int(lat.ids[ci, cj]), None
        box = lat.ids[max(0, i - ENDPOINT_RADIUS):i + ENDPOINT_RADIUS, max(0, j - ENDPOINT_RADIUS):j + ENDPOINT_RADIUS]
        around = box[box >= 0]
        if around.size == 0:
            raise ProblemError(f"no graph node near the end point {tuple(map(float, point_xy))}")
        return None, around


@numba.njit(cache=True, inline="always")
def _edge(coef, bx, by, ax, ay, ex, ey, samples, kind, params, tan_max):
    """(forward, backward) cost of the straight edge (ax, ay) -> (ex, ey) from samples + 1 points; (inf, inf)
    when the terrain's grade along it exceeds tan_max at a sample (slope-limited). The edge lies on the map."""
    dx, dy = ex - ax, ey - ay
    length = np.sqrt(dx * dx + dy * dy)
    flat = length / samples
    ux, uy = dx / length, dy / length
    forward = backward = 0.0
    h_prev = w_prev = 0.0
    p, q = guess(bx, ax), guess(by, ay)
    stride = by.size - 1
    limited = kind == SLOPE_LIMITED
    for s in range(samples + 1):
        f = s / samples
        p, tx, wx, _ = walk(bx, ax + f * dx, p)
        q, ty, wy, _ = walk(by, ay + f * dy, q)
        if limited:
            h, hx, hy = gradient(coef, 16 * (p * stride + q), tx, ty)
            if abs(hx * ux / wx + hy * uy / wy) > tan_max:
                return np.inf, np.inf
        else:
            h = height(coef, 16 * (p * stride + q), tx, ty)
        w = slowness(kind, params, h)
        if s > 0:
            a, b = interval(kind, params, flat, h_prev, h, w_prev, w)
            forward += a
            backward += b
        h_prev, w_prev = h, w
    return forward, backward


@numba.njit(cache=True)
def _segments(coef, bx, by, a, b, samples, kind, params, tan_max):
    """_edge for each segment a[e] -> b[e] at `samples` samples: (forward, backward) arrays."""
    forward, backward = np.empty(a.shape[0]), np.empty(a.shape[0])
    for e in range(a.shape[0]):
        forward[e], backward[e] = _edge(coef, bx, by, a[e, 0], a[e, 1], b[e, 0], b[e, 1], samples, kind, params,
                                        tan_max)
    return forward, backward


@numba.njit(cache=True)
def _lattice_edges(coef, bx, by, xs, ys, ids, offsets, per_cell, kind, params, tan_max):
    """Every edge (i, j) -> (i + di, j + dj) between active nodes for the offsets: (tails, heads, forward,
    backward); impassable ones (inf) are kept here and dropped by the caller."""
    nx, ny = ids.shape
    count = 0
    for o in range(offsets.shape[0]):
        di, dj = offsets[o, 0], offsets[o, 1]
        for i in range(max(0, -di), min(nx, nx - di)):
            for j in range(max(0, -dj), min(ny, ny - dj)):
                if ids[i, j] >= 0 and ids[i + di, j + dj] >= 0:
                    count += 1
    tails, heads = np.empty(count, dtype=np.int64), np.empty(count, dtype=np.int64)
    forward, backward = np.empty(count), np.empty(count)
    k = 0
    for o in range(offsets.shape[0]):
        di, dj = offsets[o, 0], offsets[o, 1]
        samples = int(np.ceil(per_cell * np.sqrt(di * di + dj * dj) - 1e-9))
        for i in range(max(0, -di), min(nx, nx - di)):
            for j in range(max(0, -dj), min(ny, ny - dj)):
                tail, head = ids[i, j], ids[i + di, j + dj]
                if tail < 0 or head < 0:
                    continue
                tails[k], heads[k] = tail, head
                forward[k], backward[k] = _edge(coef, bx, by, xs[i], ys[j], xs[i + di], ys[j + dj], samples, kind,
                                                params, tan_max)
                k += 1
    return tails, heads, forward, backward
