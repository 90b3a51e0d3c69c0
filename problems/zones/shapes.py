"""Keep-out zones: circles and convex polygons the whole polyline must avoid, as constraints c(y) <= 0.

One constraint per (segment, zone), segments start -> y_1 -> ... -> y_N -> goal. A circle's is
c = r - dist(segment, centre) (the spec's form). A convex polygon's is the segment's deepest signed
penetration max_t min_e (b_e - n_e . P(t)), n_e the unit outward edge normals and n_e . x <= b_e inside:
the penetration depth in metres when the segment enters the polygon, negative (a lower bound on the
distance) when it stays out. Both Jacobians are exact (envelope theorem; a subgradient at ties).
"""
import functools
import math

import numpy as np

from roverbench.problems.errors import ProblemError

FEASIBLE_VIOLATION = 1e-3     # m: a result is feasible when max_violation is at most this


class Circle:
    """{"circle": [cx, cy, r]}."""

    def __init__(self, cx, cy, r):
        self.centre, self.r = np.array([cx, cy], dtype=float), float(r)

    def spec(self):
        return {"circle": [float(self.centre[0]), float(self.centre[1]), self.r]}

    def contains(self, point):
        return math.dist(point, self.centre) < self.r

    def segments(self, a, b):
        """(c, dc/da_y, dc/db_y) of the segments a[k] -> b[k] (arrays of shape (S, 2))."""
        return _compiled().circle_segments(np.ascontiguousarray(a), np.ascontiguousarray(b), self.centre[0],
                                           self.centre[1], self.r)


class Polygon:
    """{"polygon": [[x, y], ...]}: convex, at least 3 vertices, either orientation."""

    def __init__(self, vertices):
        v = np.array(vertices, dtype=float)
        cross = _turns(v)
        if np.all(cross <= 0):
            v = v[::-1]
            cross = _turns(v)
        if not np.all(cross >= 0):
            raise ProblemError("zone polygon is not convex")
        edges = np.roll(v, -1, axis=0) - v
        lengths = np.hypot(edges[:, 0], edges[:, 1])
        if np.any(lengths == 0.0) or np.all(cross == 0):
            raise ProblemError("zone polygon is degenerate (repeated or collinear vertices)")
        self.vertices = v
        self.normals = np.column_stack((edges[:, 1], -edges[:, 0])) / lengths[:, None]   # outward (CCW)
        self.offsets = np.einsum("ij,ij->i", self.normals, v)

    def spec(self):
        return {"polygon": self.vertices.tolist()}

    def contains(self, point):
        return bool(np.all(self.normals @ np.asarray(point, float) < self.offsets))

    def segments(self, a, b):
        """(c, dc/da_y, dc/db_y) of the segments a[k] -> b[k]: deepest signed penetration, (sub)gradient."""
        base = self.offsets - a @ self.normals.T          # (S, E): depth line of edge e is base + slope t
        slope = -((b - a) @ self.normals.T)
        i, j = np.triu_indices(len(self.offsets), 1)
        with np.errstate(invalid="ignore", divide="ignore"):
            crossings = (base[:, j] - base[:, i]) / (slope[:, i] - slope[:, j])
        crossings = np.where((crossings > 0) & (crossings < 1), crossings, 0.0)
        ts = np.concatenate((np.zeros((len(a), 1)), np.ones((len(a), 1)), crossings), axis=1)   # (S, P)
        lines = base[:, None, :] + slope[:, None, :] * ts[:, :, None]                          # (S, P, E)
        best = np.argmax(lines.min(axis=2), axis=1)
        rows = np.arange(len(a))
        t, lines = ts[rows, best], lines[rows, best]                                           # (S,), (S, E)
        depth = lines.min(axis=1)
        active = lines <= (depth + 1e-12 * np.maximum(1.0, np.abs(depth)))[:, None]
        weights = _stationary_weights(np.where(active, slope, np.nan), t)
        ny = weights @ self.normals[:, 1]
        return depth, -(1.0 - t) * ny, -t * ny


def _turns(v):
    """Cross product of each edge with the next (all >= 0 for a convex counter-clockwise polygon)."""
    edges = np.roll(v, -1, axis=0) - v
    following = np.roll(edges, -1, axis=0)
    return edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0]


def _stationary_weights(slopes, t):
    """Multipliers (S, E) of the active depth lines (slopes NaN where inactive) at each maximizer t: at an
    end, the line that decides the depth next to it; inside, the two extreme slopes with zero net slope."""
    rows = np.arange(len(t))
    lo, hi = np.nanargmin(slopes, axis=1), np.nanargmax(slopes, axis=1)
    s_lo, s_hi = slopes[rows, lo], slopes[rows, hi]
    inside = (t > 0) & (t < 1) & (s_hi > s_lo)
    with np.errstate(invalid="ignore", divide="ignore"):
        w_lo = np.where(inside, s_hi / (s_hi - s_lo), np.where(t >= 1, 0.0, 1.0))
    weights = np.zeros(slopes.shape)
    weights[rows, lo] = w_lo
    weights[rows, hi] += 1.0 - w_lo
    return weights


def parse_zones(spec):
    """Zone objects from a list of {"circle": [cx, cy, r]} / {"polygon": [[x, y], ...]}; ProblemError otherwise."""
    if spec is None:
        return ()
    if not isinstance(spec, (list, tuple)):
        raise ProblemError(f"zones must be a list of {{'circle': [cx, cy, r]}} or {{'polygon': [[x, y], ...]}}, "
                           f"got {type(spec).__name__}")
    return tuple(_zone(i, item) for i, item in enumerate(spec))


def _zone(i, item):
    if not isinstance(item, dict) or len(item) != 1 or next(iter(item)) not in ("circle", "polygon"):
        raise ProblemError(f"zone {i}: expected {{'circle': [cx, cy, r]}} or {{'polygon': [[x, y], ...]}}, "
                           f"got {item!r}")
    kind, value = next(iter(item.items()))
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ProblemError(f"zone {i}: {kind} must be numbers, got {value!r}") from None
    if not np.all(np.isfinite(array)):
        raise ProblemError(f"zone {i}: {kind} contains NaN or inf")
    if kind == "circle":
        if array.shape != (3,) or array[2] <= 0:
            raise ProblemError(f"zone {i}: circle must be [cx, cy, r] with r > 0, got {value!r}")
        return Circle(*array)
    if array.ndim != 2 or array.shape[1] != 2 or array.shape[0] < 3:
        raise ProblemError(f"zone {i}: polygon must be 3 or more [x, y] vertices, got {value!r}")
    try:
        return Polygon(array)
    except ProblemError as exc:
        raise ProblemError(f"zone {i}: {exc}") from None


class ZoneConstraints:
    """c(y) and its Jacobian for the polyline start -> (x_nodes, y) -> goal against the zones; every circle
    in one compiled pass, polygons one vectorized pass each."""

    def __init__(self, zones, start, goal, x_nodes):
        self.zones = zones
        self.n = len(x_nodes)
        self.m = (self.n + 1) * len(zones)
        self._nodes = np.empty((self.n + 2, 2))
        self._nodes[0], self._nodes[-1], self._nodes[1:-1, 0] = start, goal, x_nodes
        self._circle_rows = np.array([i for i, z in enumerate(zones) if isinstance(z, Circle)], dtype=np.int64)
        self._circles = np.array([[*zones[i].centre, zones[i].r] for i in self._circle_rows]).reshape(-1, 3)
        self._polygons = [(i, z) for i, z in enumerate(zones) if isinstance(z, Polygon)]

    def _rows(self, y):
        """(c, dc/da_y, dc/db_y) per (zone, segment), each of shape (zones, n + 1)."""
        nodes = self._nodes.copy()
        nodes[1:-1, 1] = y
        shape = (len(self.zones), self.n + 1)
        c, da, db = np.empty(shape), np.empty(shape), np.empty(shape)
        if len(self._circle_rows):
            rows = self._circle_rows
            c[rows], da[rows], db[rows] = _compiled().circles(nodes, self._circles)
        for i, polygon in self._polygons:
            c[i], da[i], db[i] = polygon.segments(nodes[:-1], nodes[1:])
        return c, da, db

    def values_and_jacobian(self, y):
        """(c of shape (m,), dc/dy of shape (m, n)); rows ordered zone-major, then segment."""
        c, da, db = self._rows(y)
        jac = np.zeros((len(self.zones), self.n + 1, self.n))
        waypoints = np.arange(self.n)
        jac[:, waypoints + 1, waypoints] = da[:, 1:]      # segment j starts at waypoint j (j >= 1)
        jac[:, waypoints, waypoints] = db[:, :-1]         # and ends at waypoint j + 1 (j < n)
        return c.reshape(-1), jac.reshape(self.m, self.n)

    def values(self, y):
        """c(y) alone."""
        return self._rows(y)[0].reshape(-1)

    def max_violation(self, y):
        """Largest violation over zones [m] (0 when the polyline stays out of every zone)."""
        return float(max(0.0, self.values(y).max())) if self.m else 0.0


@functools.cache
def _compiled():
    """problems.kernels.zones, the circles' numba kernels, imported on first use (not by a process that only
    poses problems)."""
    from roverbench.problems.kernels import zones as zone_kernels

    return zone_kernels
