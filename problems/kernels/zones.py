"""The keep-out zones' compiled circle kernels (numba, cached on disk; problems.zones imports them on first use)."""
import math

import numba
import numpy as np


@numba.njit(cache=True)
def circle_segments(a, b, cx, cy, r):
    """r - distance from (cx, cy) to each segment, and its derivatives in the segment's two end y."""
    count = a.shape[0]
    c, da, db = np.empty(count), np.empty(count), np.empty(count)
    for k in range(count):
        dx, dy = b[k, 0] - a[k, 0], b[k, 1] - a[k, 1]
        length2 = dx * dx + dy * dy
        t = 0.0
        if length2 > 0.0:
            t = min(1.0, max(0.0, ((cx - a[k, 0]) * dx + (cy - a[k, 1]) * dy) / length2))
        ox, oy = a[k, 0] + t * dx - cx, a[k, 1] + t * dy - cy
        dist = math.sqrt(ox * ox + oy * oy)
        unit_y = oy / dist if dist > 0.0 else 0.0
        c[k], da[k], db[k] = r - dist, -(1.0 - t) * unit_y, -t * unit_y
    return c, da, db


@numba.njit(cache=True)
def circles(nodes, rows):
    """circle_segments of every circle (rows of cx, cy, r) against the polyline through nodes."""
    count, segments = rows.shape[0], nodes.shape[0] - 1
    c, da, db = np.empty((count, segments)), np.empty((count, segments)), np.empty((count, segments))
    for z in range(count):
        c[z], da[z], db[z] = circle_segments(nodes[:-1], nodes[1:], rows[z, 0], rows[z, 1], rows[z, 2])
    return c, da, db
