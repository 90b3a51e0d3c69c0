"""The mission-time kernel: trapezoid rule on slowness along the sampled polyline, and its adjoint.

Compiled with numba (cached on disk): one forward sweep gives the time and the minimum speed, one
reverse sweep the exact gradient with respect to every polyline node.
"""
import numba
import numpy as np


@numba.njit(cache=True)
def _height(coef, breaks, scale, k, yc):
    """H(x_k, yc) and dH/dy from the per-sample cubic pieces (breaks nearly uniform: guess, then walk)."""
    last = breaks.size - 2
    i = int((yc - breaks[0]) * scale)
    i = min(max(i, 0), last)
    while i > 0 and yc < breaks[i]:
        i -= 1
    while i < last and yc >= breaks[i + 1]:
        i += 1
    t = yc - breaks[i]
    c3 = coef[i, k, 0]
    c2 = coef[i, k, 1]
    c1 = coef[i, k, 2]
    c0 = coef[i, k, 3]
    return ((c3 * t + c2) * t + c1) * t + c0, (3.0 * c3 * t + 2.0 * c2) * t + c1


@numba.njit(cache=True)
def _scale(breaks):
    """Pieces per metre of y: the first guess of _height's walk."""
    return (breaks.size - 2) / (breaks[-1] - breaks[0])


@numba.njit(cache=True)
def _nodes(y, y_start, y_goal):
    """The polyline's node y: start, waypoints, goal; empty if y is not finite."""
    n = y.size
    nodes = np.empty(n + 2)
    nodes[0], nodes[n + 1] = y_start, y_goal
    for i in range(n):
        if not np.isfinite(y[i]):
            return np.empty(0)
        nodes[i + 1] = y[i]
    return nodes


@numba.njit(cache=True, inline="always")   # inlined in numba IR: a call measured ~10 % slower
def _point(nodes, seg, alpha, k, coef, breaks, scale, y_lo, y_hi):
    """Sample k: (y_k, h_k = H(x_k, clamped y_k), dh_k/dy_k: zero where the clamp holds y_k at an edge)."""
    a = alpha[k]
    yk = (1.0 - a) * nodes[seg[k]] + a * nodes[seg[k] + 1]
    h, dhdy = _height(coef, breaks, scale, k, min(max(yk, y_lo), y_hi))
    return yk, h, dhdy if y_lo <= yk <= y_hi else 0.0


@numba.njit(cache=True)
def _scatter(grad, seg, alpha, k, g_y):
    """Add d t / d y_k into the two nodes sample k interpolates."""
    a = alpha[k]
    grad[seg[k]] += (1.0 - a) * g_y
    grad[seg[k] + 1] += a * g_y


@numba.njit(cache=True)
def path_samples(y, y_start, y_goal, seg, alpha, coef, breaks, y_lo, y_hi):
    """Rows y_k, h_k, dh_k/dy_k of the m samples (shape (3, m)); shape (3, 0) if y is not finite."""
    nodes = _nodes(y, y_start, y_goal)
    if nodes.size == 0:
        return np.empty((3, 0))
    out = np.empty((3, seg.size))
    scale = _scale(breaks)
    for k in range(seg.size):
        out[0, k], out[1, k], out[2, k] = _point(nodes, seg, alpha, k, coef, breaks, scale, y_lo, y_hi)
    return out


@numba.njit(cache=True)
def _forward(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, v0, accel, climb, v_min, work):
    """Forward sweep: (time, min speed before the floor), NaN if y is not finite.

    Sample k sits on segment seg[k] at fraction alpha[k]; v_k = v0 + accel*s_k - climb*(h_k - h_0),
    floored at v_min. With work of shape (6, m) it keeps ds, dy, dh, dH/dy, 1/v, v for the adjoint;
    with shape (6, 0) it keeps nothing (value only).
    """
    nodes = _nodes(y, y_start, y_goal)
    if nodes.size == 0:
        return np.nan, np.nan
    keep = work.shape[1] > 0
    total = s = step = inv_prev = 0.0
    v_low = np.inf
    y_prev = h_prev = h0 = 0.0
    scale = _scale(breaks)
    for k in range(seg.size):
        yk, h, slope = _point(nodes, seg, alpha, k, coef, breaks, scale, y_lo, y_hi)
        if k == 0:
            h0 = h
        else:
            dy = yk - y_prev
            dh = h - h_prev
            step = np.sqrt(dx * dx + dy * dy + dh * dh)
            s += step
            if keep:
                work[0, k - 1], work[1, k - 1], work[2, k - 1] = step, dy, dh
        v = v0 + accel * s - climb * (h - h0)
        v_low = min(v_low, v)
        inv = 1.0 / max(v, v_min)
        if k > 0:
            total += 0.5 * step * (inv_prev + inv)
        if keep:
            work[3, k] = slope
            work[4, k], work[5, k] = inv, v
        y_prev, h_prev, inv_prev = yk, h, inv
    return total, v_low


@numba.njit(cache=True)
def mission_time_value(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, v0, accel, climb, v_min):
    """Mission time of the polyline start -> waypoints y -> goal, and the minimum speed."""
    return _forward(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, v0, accel, climb, v_min,
                    np.empty((6, 0)))


@numba.njit(cache=True)
def mission_time_and_gradient(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi,
                              v0, accel, climb, v_min):
    """(time, d time / d y, min speed): the forward sweep, then its adjoint (reverse) sweep."""
    m = seg.size
    work = np.empty((6, m))
    total, v_low = _forward(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi,
                            v0, accel, climb, v_min, work)
    grad = np.zeros(y.size + 2)
    if total != total:
        return total, grad[1:-1], v_low
    ds, dys, dhs, slope, inv, vel = work[0], work[1], work[2], work[3], work[4], work[5]
    g_s_later = 0.0      # sum over samples j >= k of d t / d s_j
    g_h0 = 0.0           # d t / d h_0 through every v_k
    carry_y = carry_h = 0.0   # adjoints of y_k, h_k from the step k -> k+1
    for k in range(m - 1, -1, -1):
        g_inv = 0.5 * ((ds[k - 1] if k > 0 else 0.0) + (ds[k] if k < m - 1 else 0.0))
        g_v = -g_inv * inv[k] * inv[k] if vel[k] > v_min else 0.0
        g_y = carry_y
        g_h = carry_h - climb * g_v
        g_h0 += climb * g_v
        if k > 0:
            g_s_later += accel * g_v
            ratio = (0.5 * (inv[k - 1] + inv[k]) + g_s_later) / ds[k - 1]
            carry_y, carry_h = -ratio * dys[k - 1], -ratio * dhs[k - 1]
            g_y -= carry_y
            g_h -= carry_h
        else:
            g_h += g_h0
        _scatter(grad, seg, alpha, k, g_y + g_h * slope[k])
    return total, grad[1:-1], v_low
