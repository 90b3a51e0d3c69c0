"""The mission-time kernel: trapezoid rule on slowness along the sampled polyline, and its adjoint.

Compiled with numba (cached on disk); `mission_time_kernel` returns the value, the gradient with
respect to every polyline node, and the minimum speed, in one forward and one reverse sweep.
"""
import numba
import numpy as np


@numba.njit(cache=True, fastmath=False)
def _height(coef, breaks, k, yc):
    """H(x_k, yc) and dH/dy from the per-sample cubic pieces."""
    nb = breaks.size
    h_step = (breaks[nb - 1] - breaks[0]) / (nb - 1)
    i = int((yc - breaks[0]) / h_step)
    i = min(max(i, 0), nb - 2)
    while i > 0 and yc < breaks[i]:
        i -= 1
    while i < nb - 2 and yc >= breaks[i + 1]:
        i += 1
    t = yc - breaks[i]
    c3 = coef[k, i, 0]
    c2 = coef[k, i, 1]
    c1 = coef[k, i, 2]
    c0 = coef[k, i, 3]
    return ((c3 * t + c2) * t + c1) * t + c0, (3.0 * c3 * t + 2.0 * c2) * t + c1


@numba.njit(cache=True, fastmath=False)
def mission_time_kernel(nodes, seg, alpha, dx, coef, breaks, y_lo, y_hi,
                        v0, accel, climb, v_min, want_grad):
    """Mission time of the polyline through `nodes` (n+2 y values incl. endpoints).

    Samples k sit on segment seg[k] at fraction alpha[k]; v_k = v0 + accel*s_k - climb*(h_k - h_0),
    floored at v_min. Returns (time, d time / d nodes, min speed before the floor).
    """
    m = seg.size
    ys = np.empty(m)
    hs = np.empty(m)
    dh = np.empty(m)
    for k in range(m):
        j = seg[k]
        a = alpha[k]
        yk = (1.0 - a) * nodes[j] + a * nodes[j + 1]
        ys[k] = yk
        yc = min(max(yk, y_lo), y_hi)
        h, dhdy = _height(coef, breaks, k, yc)
        hs[k] = h
        dh[k] = dhdy if y_lo <= yk <= y_hi else 0.0
    ds = np.empty(m - 1)
    inv = np.empty(m)
    vel = np.empty(m)
    s = 0.0
    v_low = np.inf
    total = 0.0
    h0 = hs[0]
    for k in range(m):
        if k > 0:
            step = np.sqrt(dx * dx + (ys[k] - ys[k - 1]) ** 2 + (hs[k] - hs[k - 1]) ** 2)
            ds[k - 1] = step
            s += step
        v = v0 + accel * s - climb * (hs[k] - h0)
        vel[k] = v
        v_low = min(v_low, v)
        inv[k] = 1.0 / max(v, v_min)
        if k > 0:
            total += 0.5 * ds[k - 1] * (inv[k - 1] + inv[k])
    grad = np.zeros(nodes.size)
    if not want_grad:
        return total, grad, v_low
    g_h = np.zeros(m)
    g_s_suffix = 0.0      # sum over later samples of d t / d s_k
    g_h0 = 0.0
    for k in range(m - 1, -1, -1):
        g_inv = 0.5 * ((ds[k - 1] if k > 0 else 0.0) + (ds[k] if k < m - 1 else 0.0))
        g_v = -g_inv * inv[k] * inv[k] if vel[k] > v_min else 0.0
        g_h[k] -= climb * g_v
        g_h0 += climb * g_v
        if k > 0:
            g_s_suffix += accel * g_v
            step = ds[k - 1]
            g_ds = 0.5 * (inv[k - 1] + inv[k]) + g_s_suffix
            dyk = ys[k] - ys[k - 1]
            dhk = hs[k] - hs[k - 1]
            g_y = g_ds * dyk / step
            g_hk = g_ds * dhk / step
            g_h[k] += g_hk
            g_h[k - 1] -= g_hk
            j = seg[k]
            a = alpha[k]
            grad[j] += (1.0 - a) * g_y
            grad[j + 1] += a * g_y
            j = seg[k - 1]
            a = alpha[k - 1]
            grad[j] -= (1.0 - a) * g_y
            grad[j + 1] -= a * g_y
    g_h[0] += g_h0
    for k in range(m):
        g_y = g_h[k] * dh[k]
        j = seg[k]
        a = alpha[k]
        grad[j] += (1.0 - a) * g_y
        grad[j + 1] += a * g_y
    return total, grad, v_low


def sample_layout(n, m):
    """Segment index and fraction of each of the m equally spaced samples on the n+1 segments."""
    position = np.arange(m) * (n + 1) / (m - 1)
    seg = np.minimum(position.astype(np.int64), n)
    return seg, position - seg
