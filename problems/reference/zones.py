"""Keep-out zones for the reference: graph edges that cross them, bounds for free polylines, penalties for waypoints.

A free polyline's polish moves each vertex along a fixed normal; each segment gets a half-plane that holds
both its ends and misses the zone, and the vertices' offsets are bounded to stay in the half-planes of both
their segments. That keeps every segment out exactly, with bounds only (well conditioned for L-BFGS-B); each
polish pass, from the last one's result, re-draws the half-planes. The Problem's waypoint polylines use
rounds of a quadratic penalty on problem.constraints instead (PENALTY_WEIGHTS).
"""
import numpy as np

from roverbench.problems.reference.polyline import arc_lengths
from roverbench.problems.zones.shapes import FEASIBLE_VIOLATION, Circle

PENALTY_WEIGHTS = (1e-2, 1.0, 1e2, 1e4)   # s/m^2 on max(0, c + PENALTY_MARGIN)^2, round by round
PENALTY_MARGIN = 0.5 * FEASIBLE_VIOLATION  # m: the penalized optimum sits this far outside, so it stays feasible


def _box(zone):
    """(lower corner, upper corner) of the zone's bounding box."""
    if isinstance(zone, Circle):
        return zone.centre - zone.r, zone.centre + zone.r
    return zone.vertices.min(axis=0), zone.vertices.max(axis=0)


def separating_planes(zone, a, b):
    """Per segment a[k] -> b[k] a half-plane n . x >= offset containing both ends and no point of the zone
    (when the segment misses it): (n (S, 2), offset (S,)). A circle's is tangent at the segment's nearest
    point; a polygon's is the separating axis (edge normals and the segment's normal) of largest margin."""
    d = b - a
    if isinstance(zone, Circle):
        length2 = np.einsum("ij,ij->i", d, d)
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.where(length2 > 0, np.clip(np.einsum("ij,ij->i", zone.centre - a, d) / length2, 0.0, 1.0), 0.0)
        out = a + t[:, None] * d - zone.centre
        far = np.hypot(out[:, 0], out[:, 1])
        n = np.where(far[:, None] > 0, out / np.where(far > 0, far, 1.0)[:, None], _unit_normals(d))
        return n, n @ zone.centre + zone.r
    chord = _unit_normals(d)
    axes = np.concatenate((np.broadcast_to(zone.normals, (len(a),) + zone.normals.shape),
                           chord[:, None, :], -chord[:, None, :]), axis=1)          # (S, E + 2, 2)
    reach = np.max(np.einsum("sed,vd->sev", axes, zone.vertices), axis=2)          # zone's extent along each
    margin = np.minimum(np.einsum("sed,sd->se", axes, a), np.einsum("sed,sd->se", axes, b)) - reach
    best = np.argmax(margin, axis=1)
    rows = np.arange(len(a))
    return axes[rows, best], reach[rows, best]


def _unit_normals(d):
    """Unit left normals of the directions d (S, 2); (0, 1) for a zero direction."""
    n = np.column_stack((-d[:, 1], d[:, 0]))
    length = np.hypot(n[:, 0], n[:, 1])
    return np.where(length[:, None] > 0, n / np.where(length > 0, length, 1.0)[:, None], [0.0, 1.0])


class FreeZones:
    """The zones against the segments of a free polyline (its vertices move in x and y)."""

    def __init__(self, zones):
        self.zones = zones
        self.boxes = [_box(zone) for zone in zones]

    def crossing(self, a, b):
        """Boolean mask of the segments a[k] -> b[k] (arrays (S, 2)) that enter some zone."""
        hit = np.zeros(len(a), dtype=bool)
        for zone, (lo, hi) in zip(self.zones, self.boxes):
            near = np.flatnonzero(np.all((np.maximum(a, b) >= lo) & (np.minimum(a, b) <= hi), axis=1))
            if near.size:
                hit[near] |= zone.segments(a[near], b[near])[0] > 0.0
        return hit

    def max_violation(self, vertices):
        """Largest c over segments and zones [m] (0 when the polyline stays out)."""
        a, b = vertices[:-1], vertices[1:]
        return max([0.0] + [float(np.max(zone.segments(a, b)[0])) for zone in self.zones])

    def corner_pins(self, xy, reach):
        """Arc lengths along the polyline xy (k, 2) of its points nearest to the polygon corners within
        `reach` [m] of it (a polish vertex there can wrap the corner)."""
        corners = [zone.vertices for zone in self.zones if not isinstance(zone, Circle)]
        if not corners:
            return np.empty(0)
        corners = np.vstack(corners)
        a, d = xy[:-1], np.diff(xy, axis=0)
        length2 = np.maximum(np.einsum("sd,sd->s", d, d), 1e-300)
        t = np.clip(np.einsum("psd,sd->ps", corners[:, None, :] - a, d) / length2, 0.0, 1.0)      # (P, S)
        gap = np.hypot(*(a + t[:, :, None] * d - corners[:, None, :]).transpose(2, 0, 1))
        nearest = np.argmin(gap, axis=1)
        rows = np.arange(len(corners))
        close = gap[rows, nearest] <= reach
        arc = arc_lengths(xy)
        return (arc[nearest] + t[rows, nearest] * np.sqrt(length2[nearest]))[close]

    def max_segment(self):
        """Longest polish segment [m] that follows the tightest circle closely (a quarter of its radius)."""
        return min([zone.r / 4 for zone in self.zones if isinstance(zone, Circle)], default=np.inf)

    def offset_bounds(self, base, normals):
        """Per interior vertex of the polyline `base` (k, 2), moving along its unit normal (k - 2, 2): the
        interval of offsets keeping it on the zone-free side of the separating planes of both its segments
        (so every segment stays out of every zone while the vertices stay in their intervals)."""
        lo, hi = np.full(len(normals), -np.inf), np.full(len(normals), np.inf)
        for zone in self.zones:
            n, offset = separating_planes(zone, base[:-1], base[1:])
            for plane, cut in ((n[:-1], offset[:-1]), (n[1:], offset[1:])):     # segment before, after
                along = np.einsum("kd,kd->k", plane, normals)
                limit = (cut - np.einsum("kd,kd->k", plane, base[1:-1])) / np.where(along != 0, along, 1.0)
                lo = np.where(along > 1e-12, np.maximum(lo, limit), lo)
                hi = np.where(along < -1e-12, np.minimum(hi, limit), hi)
        return lo, hi


def penalized(problem, weight):
    """problem.value_and_grad plus weight * sum(max(0, c + PENALTY_MARGIN)^2) over its zone constraints c."""
    def fg(y):
        value, grad = problem.value_and_grad(y)
        excess = np.maximum(0.0, problem.constraints(y) + PENALTY_MARGIN)
        return value + weight * float(excess @ excess), grad + (2.0 * weight * excess) @ problem.constraints_jac(y)
    return fg
