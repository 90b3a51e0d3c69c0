"""Free-vertex polylines in the plane: resampling, subdivision, and the local polish of any objective of them.

The polish moves each interior vertex along a fixed normal of the path (ends fixed, inside the map, outside the
keep-out zones by half-plane bounds), by damped Newton steps on the objective's exact gradient and its
tridiagonal Hessian. Unlike the Problem's
polyline the path may turn back in x, so it can follow any graph path.
"""
import numpy as np
from scipy.linalg import solve_banded
from scipy.optimize import minimize

FINISH = {"maxiter": 500, "maxcor": 20, "ftol": 1e-12, "gtol": 1e-9}   # L-BFGS-B after the Newton steps


def arc_lengths(xy):
    """Plane arc length at each vertex of the polyline xy (k, 2), from 0."""
    return np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))))


def resample(xy, segments, pins=()):
    """The polyline xy (k, 2) re-cut into `segments` pieces of equal plane length (segments + 1 vertices);
    with pins (arc lengths along it), of equal length between consecutive pins, with a vertex at each pin."""
    xy = np.asarray(xy, dtype=float)
    arc = arc_lengths(xy)
    marks = np.unique(np.concatenate(([0.0], np.clip(pins, 0.0, arc[-1]), [arc[-1]])))
    counts = _apportion(np.diff(marks), max(int(segments), marks.size - 1))
    at = np.concatenate([np.linspace(a, b, n, endpoint=False) for a, b, n in zip(marks[:-1], marks[1:], counts)]
                        + [arc[-1:]])
    return np.column_stack((np.interp(at, arc, xy[:, 0]), np.interp(at, arc, xy[:, 1])))


def _apportion(lengths, total):
    """Pieces per interval, at least one each, `total` in all, the longest pieces split first."""
    counts = np.maximum(1, np.floor(total * lengths / lengths.sum())).astype(int)
    while counts.sum() > total:
        spare = np.flatnonzero(counts > 1)
        counts[spare[np.argmin(lengths[spare] / (counts[spare] - 1))]] -= 1
    while counts.sum() < total:
        counts[np.argmax(lengths / counts)] += 1
    return counts


def subdivide(xy, factor):
    """Each segment of the polyline cut into `factor` equal pieces (the same path, factor times the vertices)."""
    xy = np.asarray(xy, dtype=float)
    frac = np.arange(factor) / factor
    inner = xy[:-1, None, :] + frac[None, :, None] * np.diff(xy, axis=0)[:, None, :]
    return np.vstack((inner.reshape(-1, 2), xy[-1:]))


def _normals(base, window):
    """Unit normals at the interior vertices, from the tangent of a moving average of the polyline."""
    kernel = np.ones(2 * window + 1) / (2 * window + 1)
    padded = np.vstack((np.repeat(base[:1], window, 0), base, np.repeat(base[-1:], window, 0)))
    smooth = np.column_stack([np.convolve(padded[:, d], kernel, mode="valid") for d in range(2)])
    tangent = smooth[2:] - smooth[:-2]
    local = base[2:] - base[:-2]             # where the average cancels out (a hairpin), the local chord
    flat = np.hypot(*tangent.T) < 1e-9 * (1.0 + np.hypot(*local.T))
    tangent[flat] = local[flat]
    normal = np.column_stack((-tangent[:, 1], tangent[:, 0]))
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    return np.where(length > 0, normal / np.where(length > 0, length, 1.0), [0.0, 1.0])


def _offset_bounds(terrain, base, normals):
    """Per-vertex interval (lo, hi) of offsets a keeping base + a * normal inside the map."""
    lo, hi = np.full(len(base), -np.inf), np.full(len(base), np.inf)
    for d, (low, high) in enumerate(((terrain.x0, terrain.x1), (terrain.y0, terrain.y1))):
        n = normals[:, d]
        moving = np.abs(n) > 1e-12
        ends = np.sort(np.stack(((low - base[moving, d]) / n[moving], (high - base[moving, d]) / n[moving])), axis=0)
        lo[moving], hi[moving] = np.maximum(lo[moving], ends[0]), np.minimum(hi[moving], ends[1])
    return lo, hi


def banded_newton(fg, x0, lo, hi, max_iter=200, rtol=1e-9, step=1e-5):
    """Minimize fg(x) -> (value, gradient) over lo <= x <= hi when each gradient entry depends on x_{i-1}, x_i,
    x_{i+1} only (a polyline's vertex offsets): damped Newton steps on a tridiagonal Hessian found from three
    gradient differences (one per residue mod 3), bounds held by fixing the variables they stop. Returns
    (x, value, stalled): stalled when no damping found a decrease before the gain fell below rtol."""
    n = x0.size
    x = np.clip(x0, lo, hi)
    value, grad = fg(x)
    damping = 1e-3
    for _ in range(max_iter):
        hess = np.zeros((3, n))                 # solve_banded layout: upper, diagonal, lower
        for colour in range(3):
            bump = np.zeros(n)
            bump[colour::3] = step
            probe = x + bump
            change = (fg(probe)[1] - grad) / step
            cols = np.arange(colour, n, 3)
            hess[1, cols] = change[cols]
            below, above = cols + 1, cols - 1
            hess[2, cols[below < n]] = change[below[below < n]]      # d g_{i+1} / d x_i
            hess[0, cols[above >= 0]] = change[above[above >= 0]]    # d g_{i-1} / d x_i
        off = 0.5 * (hess[0, 1:] + hess[2, :-1])                     # symmetric part
        hess[0, 1:], hess[2, :-1] = off, off
        free = ~(((x <= lo) & (grad > 0)) | ((x >= hi) & (grad < 0)))
        scale = max(float(np.mean(np.abs(hess[1]))), 1e-300)
        while True:
            system = hess.copy()
            system[1] += damping * scale + np.where(free, 0.0, 1e300)
            system[0, 1:] *= free[1:] & free[:-1]
            system[2, :-1] *= free[:-1] & free[1:]
            try:
                delta = solve_banded((1, 1), system, -np.where(free, grad, 0.0))
            except (np.linalg.LinAlgError, ValueError):
                delta = np.full(n, np.nan)
            trial = np.clip(x + delta, lo, hi)
            if np.all(np.isfinite(trial)):
                trial_value, trial_grad = fg(trial)
                if trial_value < value:
                    break
            damping *= 10.0
            if damping > 1e8:
                return x, value, True
        gain = value - trial_value
        x, value, grad = trial, trial_value, trial_grad
        damping = max(damping / 4.0, 1e-9)
        if gain <= rtol * abs(value):
            return x, value, False
    return x, value, True


def polish(terrain, fg, base, zones=None):
    """Minimize fg(vertices) -> (value, gradient (k, 2)) from the polyline `base` (k, 2) over each interior
    vertex's offset along the path normal, ends fixed, inside the map, and with `zones` (a FreeZones) outside
    them (banded_newton: a vertex's gradient depends on its neighbours only): (vertices, value)."""
    base = np.asarray(base, dtype=float)
    normals = _normals(base, max(1, (len(base) - 1) // 32))
    vertices = base.copy()

    def offsets_fg(offsets):
        vertices[1:-1] = base[1:-1] + offsets[:, None] * normals
        value, grad = fg(vertices)
        return value, np.sum(grad[1:-1] * normals, axis=1)

    lo, hi = _offset_bounds(terrain, base[1:-1], normals)
    if zones is not None:
        zone_lo, zone_hi = zones.offset_bounds(base, normals)
        lo = np.maximum(lo, zone_lo)
        hi = np.maximum(lo, np.minimum(hi, zone_hi))     # an empty interval (rare) pins the vertex
    offsets, value, stalled = banded_newton(offsets_fg, np.zeros(len(base) - 2), lo, hi)
    if stalled:     # a kink Newton's model cannot see past (a grade penalty switching on): L-BFGS-B goes on
        result = minimize(offsets_fg, offsets, jac=True, method="L-BFGS-B", bounds=list(zip(lo, hi)),
                          options=FINISH)
        if result.fun < value:
            offsets, value = result.x, float(result.fun)
    vertices[1:-1] = base[1:-1] + offsets[:, None] * normals
    return vertices, value
