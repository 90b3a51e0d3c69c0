"""The `exact` model's kernel: the exact step of u = v^2 per sample interval, the trapezoid on 1/sqrt(u), its adjoint.

On interval k the grade gamma_k = dh_k/ds_k is constant, so du/ds = a_k - b u with a_k = drive - 2 g gamma_k
integrates exactly: u_{k+1} = E_k u_k + a_k phi_k, E_k = exp(-b ds_k), phi_k = (1 - E_k)/b, i.e.
u_{k+1} = E_k u_k + drive phi_k - 2 g dh_k p_k with p_k = phi_k / ds_k (no division: _relaxation gives p from
its Taylor series where that is exact to rounding, so a tiny b loses nothing), floored at v_min^2 (a
floored u_{k+1} depends on nothing: its adjoint stops there). The reverse sweep uses d u_{k+1} / d u_k = E_k,
d/d dh_k = -2 g p_k and d/d ds_k = E_k (drive - b u_k) - 2 g dh_k (E_k - p_k) / ds_k (dE/ds = -b E, dphi/ds = E).
Same calling convention as kernel.py; min speed is sqrt(max(min u before the floor, 0)).
"""
import math

import numba
import numpy as np

from roverbench.problems.kernels.seed import _nodes, _point, _scale, _scatter

ROWS = 7        # work rows: ds, dy, dh, p (per interval); dH/dy, u after the floor, 1/sqrt(u) (per sample)
SERIES = 1e-3   # below this b ds the series of _relaxation is exact to rounding (its first dropped term x^5/6! < 2e-18)


@numba.njit(cache=True)
def _relaxation(b, step):
    """(E, phi, p) = (exp(-b step), (1 - E) / b, phi / step): a 5-term series in b step when small, else expm1."""
    x = b * step
    if x < SERIES:
        p = 1.0 - x * (1 / 2) * (1.0 - x * (1 / 3) * (1.0 - x * (1 / 4) * (1.0 - x * (1 / 5))))
        return 1.0 - x * p, step * p, p
    shrink = math.expm1(-x)
    return 1.0 + shrink, -shrink / b, -shrink / x


@numba.njit(cache=True)
def _forward(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, v0, drive, b, g, v_min, work):
    """Forward sweep: (time, min speed), NaN if y is not finite; work of shape (ROWS, m) keeps the adjoint's inputs."""
    nodes = _nodes(y, y_start, y_goal)
    if nodes.size == 0:
        return np.nan, np.nan
    keep = work.shape[1] > 0
    floor = v_min * v_min
    u = u_low = v0 * v0
    w = 1.0 / v0
    total = y_prev = h_prev = 0.0
    scale = _scale(breaks)
    for k in range(seg.size):
        yk, h, slope = _point(nodes, seg, alpha, k, coef, breaks, scale, y_lo, y_hi)
        if k > 0:
            dy = yk - y_prev
            dh = h - h_prev
            step = math.sqrt(dx * dx + dy * dy + dh * dh)
            decay, phi, p = _relaxation(b, step)
            if keep:
                work[0, k - 1], work[1, k - 1], work[2, k - 1], work[3, k - 1] = step, dy, dh, p
            u = decay * u + drive * phi - 2.0 * g * dh * p
            u_low = min(u_low, u)
            u = max(u, floor)
            w_next = 1.0 / math.sqrt(u)
            total += 0.5 * step * (w + w_next)
            w = w_next
        if keep:
            work[4, k], work[5, k], work[6, k] = slope, u, w
        y_prev, h_prev = yk, h
    return total, math.sqrt(max(u_low, 0.0))


@numba.njit(cache=True)
def exact_time_value(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, v0, drive, b, g, v_min):
    """Mission time of the polyline start -> waypoints y -> goal under the exact model, and the minimum speed."""
    return _forward(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, v0, drive, b, g, v_min,
                    np.empty((ROWS, 0)))


@numba.njit(cache=True)
def exact_time_and_gradient(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, v0, drive, b, g, v_min):
    """(time, d time / d y, min speed): the forward sweep, then its adjoint (reverse) sweep."""
    m = seg.size
    work = np.empty((ROWS, m))
    total, v_low = _forward(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi,
                            v0, drive, b, g, v_min, work)
    grad = np.zeros(y.size + 2)
    if total != total:
        return total, grad[1:-1], v_low
    ds, dys, dhs, p, slope, u, w = work[0], work[1], work[2], work[3], work[4], work[5], work[6]
    floor = v_min * v_min
    g_u_raw = 0.0               # d t / d u_{k+1} before its floor (0 where the floor holds it, u = v_min^2)
    decay = 0.0                 # E_k of the interval k -> k+1 (E_j = 1 - b ds_j p_j)
    carry_y = carry_h = 0.0     # adjoints of y_k, h_k from the interval k -> k+1
    for k in range(m - 1, -1, -1):
        g_y, g_h = carry_y, carry_h
        if k > 0:
            j = k - 1
            g_w = 0.5 * (ds[j] + (ds[k] if k < m - 1 else 0.0))
            g_u = -0.5 * w[k] * w[k] * w[k] * g_w + decay * g_u_raw
            g_u_raw = g_u if u[k] > floor else 0.0
            inv = 1.0 / ds[j]
            decay = 1.0 - b * ds[j] * p[j]
            g_ds = 0.5 * (w[j] + w[k]) + g_u_raw * (decay * (drive - b * u[j])
                                                    - 2.0 * g * dhs[j] * (decay - p[j]) * inv)
            g_dh = g_ds * dhs[j] * inv - g_u_raw * 2.0 * g * p[j]
            g_dy = g_ds * dys[j] * inv
            g_y += g_dy
            g_h += g_dh
            carry_y, carry_h = -g_dy, -g_dh
        _scatter(grad, seg, alpha, k, g_y + g_h * slope[k])
    return total, grad[1:-1], v_low
