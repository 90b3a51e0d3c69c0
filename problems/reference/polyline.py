"""Free-vertex polylines in the plane: cruise mission time with its exact gradient, and its local polish.

The polyline start -> vertices -> goal is cut into `per_segment` pieces per segment; the time is the
trapezoid rule on the slowness w(H) over those samples times their 3D lengths, as in the spec.
Unlike the Problem's polyline it may turn back in x, so it can follow any graph path.
"""
import numpy as np
from scipy.optimize import minimize

PER_SEGMENT = 8          # samples per polyline segment
POLISH_OPTIONS = {"maxiter": 5000, "maxcor": 10, "ftol": 1e-14, "gtol": 1e-10}


def path_time(terrain, slowness, vertices, per_segment=PER_SEGMENT, want_grad=False):
    """Time [s] along the polyline through `vertices` (k, 2); with want_grad also d time / d vertices (k, 2).

    `slowness(h)` returns (w, dw/dh) for heights h.
    """
    vertices = np.asarray(vertices, dtype=float)
    frac = np.arange(per_segment) / per_segment
    starts, steps = vertices[:-1], np.diff(vertices, axis=0)
    points = np.vstack(((starts[:, None, :] + frac[:, None] * steps[:, None, :]).reshape(-1, 2), vertices[-1:]))
    h = terrain.height(points[:, 0], points[:, 1])
    w, dw = slowness(h)
    flat, rise = np.diff(points, axis=0), np.diff(h)
    dl = np.sqrt(np.sum(flat ** 2, axis=1) + rise ** 2)
    mean_w = 0.5 * (w[1:] + w[:-1])
    total = float(np.sum(dl * mean_w))
    if not want_grad:
        return total
    unit = np.divide(1.0, dl, out=np.zeros_like(dl), where=dl > 0) * mean_w
    g_points = np.zeros_like(points)
    g_points[1:] += flat * unit[:, None]
    g_points[:-1] -= flat * unit[:, None]
    g_h = 0.5 * dw * (np.concatenate(([0.0], dl)) + np.concatenate((dl, [0.0])))
    g_h[1:] += rise * unit
    g_h[:-1] -= rise * unit
    hx, hy = terrain.gradient(points[:, 0], points[:, 1])
    inside = ((points[:, 0] >= terrain.x0) & (points[:, 0] <= terrain.x1)
              & (points[:, 1] >= terrain.y0) & (points[:, 1] <= terrain.y1))
    g_points += (g_h * inside)[:, None] * np.column_stack((hx, hy))
    body = g_points[:-1].reshape(-1, per_segment, 2)
    grad = np.zeros_like(vertices)
    grad[:-1] += np.einsum("k,skd->sd", 1.0 - frac, body)
    grad[1:] += np.einsum("k,skd->sd", frac, body)
    grad[-1] += g_points[-1]
    return total, grad


def arc_lengths(xy):
    """Plane arc length at each vertex of the polyline xy (k, 2), from 0."""
    return np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))))


def resample(xy, segments, pins=()):
    """The polyline xy (k, 2) re-cut into `segments` pieces of equal plane length (segments + 1 vertices);
    with pins (arc lengths along it), of equal length between consecutive pins, with a vertex at each pin."""
    xy = np.asarray(xy, dtype=float)
    arc = arc_lengths(xy)
    marks = np.unique(np.concatenate(([0.0], np.clip(pins, 0.0, arc[-1]), [arc[-1]])))
    counts = np.maximum(1, np.round(segments * np.diff(marks) / arc[-1])).astype(int)
    counts[np.argmax(counts)] += segments - counts.sum()
    at = np.concatenate([np.linspace(a, b, n, endpoint=False) for a, b, n in zip(marks[:-1], marks[1:], counts)]
                        + [arc[-1:]])
    return np.column_stack((np.interp(at, arc, xy[:, 0]), np.interp(at, arc, xy[:, 1])))


def _normals(base, window):
    """Unit normals at the interior vertices, from the tangent of a moving average of the polyline."""
    kernel = np.ones(2 * window + 1) / (2 * window + 1)
    padded = np.vstack((np.repeat(base[:1], window, 0), base, np.repeat(base[-1:], window, 0)))
    smooth = np.column_stack([np.convolve(padded[:, d], kernel, mode="valid") for d in range(2)])
    tangent = smooth[2:] - smooth[:-2]
    normal = np.column_stack((-tangent[:, 1], tangent[:, 0]))
    return normal / np.linalg.norm(normal, axis=1, keepdims=True)


def _offset_bounds(terrain, base, normals):
    """Per-vertex interval (lo, hi) of offsets a keeping base + a * normal inside the map."""
    lo, hi = np.full(len(base), -np.inf), np.full(len(base), np.inf)
    for d, (low, high) in enumerate(((terrain.x0, terrain.x1), (terrain.y0, terrain.y1))):
        n = normals[:, d]
        moving = np.abs(n) > 1e-12
        ends = np.sort(np.stack(((low - base[moving, d]) / n[moving], (high - base[moving, d]) / n[moving])), axis=0)
        lo[moving], hi[moving] = np.maximum(lo[moving], ends[0]), np.minimum(hi[moving], ends[1])
    return lo, hi


def polish(terrain, slowness, seed_xy, segments, per_segment=PER_SEGMENT, zones=None):
    """Resample seed_xy into `segments` equal pieces, then L-BFGS-B on each interior vertex's offset
    along the path normal (ends fixed, inside the map, and with `zones`, a FreeZones, outside them, with a
    vertex next to each polygon corner it passes): (vertices, time, scipy result)."""
    pins = () if zones is None else zones.corner_pins(seed_xy, 2 * arc_lengths(seed_xy)[-1] / segments)
    base = resample(seed_xy, segments, pins)
    normals = _normals(base, max(1, segments // 32))
    vertices = base.copy()

    def fg(offsets):
        vertices[1:-1] = base[1:-1] + offsets[:, None] * normals
        value, grad = path_time(terrain, slowness, vertices, per_segment, want_grad=True)
        return value, np.sum(grad[1:-1] * normals, axis=1)

    lo, hi = _offset_bounds(terrain, base[1:-1], normals)
    if zones is not None:
        zone_lo, zone_hi = zones.offset_bounds(base, normals)
        lo = np.maximum(lo, zone_lo)
        hi = np.maximum(lo, np.minimum(hi, zone_hi))     # an empty interval (rare) pins the vertex
    result = minimize(fg, np.clip(0.0, lo, hi), jac=True, method="L-BFGS-B", bounds=list(zip(lo, hi)),
                      options=POLISH_OPTIONS)
    vertices[1:-1] = base[1:-1] + result.x[:, None] * normals
    return vertices, path_time(terrain, slowness, vertices, per_segment), result
