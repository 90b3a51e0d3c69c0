"""The `slope-limited` model's kernel: t = sum ds_k / v_k with v_k = min(v_max, P / F_k), and its gradient.

With l_k the horizontal step, cos theta_k = l_k/ds_k and sin theta_k = dh_k/ds_k, so the interval's time is
t_k = max(ds_k / v_max, c_l l_k + c_h dh_k + c_s ds_k) (c_l = m g mu/P, c_h = m g/P, c_s = rho C_D A v_max^2 / (2 P)):
no trigonometry, and the kink F_k = P/v_max is where the two branches meet. There the value and
gradient are the v_max branch's (the spec's v_k = v_max when F_k <= P/v_max; a tie to TIE, so that
rounding does not pick the branch of a level interval under the default P and v_max): a one-sided
gradient, exact for moves that do not raise F_k, below the (larger) directional derivative of moves that
do. Same calling convention as kernel.py; no sweep state, so one forward loop gives the gradient too.
"""
import math

import numba
import numpy as np

from roverbench.problems.kernels.seed import _nodes, _point, _scale, _scatter

TIE = 1.0 + 1e-14    # the power branch needs its interval time above the v_max branch's by this factor


@numba.njit(cache=True)
def _sweep(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, inv_vmax, c_l, c_h, c_s, grad):
    """(time, min speed), NaN if y is not finite; adds d time / d node into grad unless grad is empty."""
    nodes = _nodes(y, y_start, y_goal)
    if nodes.size == 0:
        return np.nan, np.nan
    keep = grad.size > 0
    total, v_low = 0.0, np.inf
    y_prev = h_prev = slope_prev = g_y_prev = g_h_prev = 0.0
    scale = _scale(breaks)
    m = seg.size
    for k in range(m):
        yk, h, slope = _point(nodes, seg, alpha, k, coef, breaks, scale, y_lo, y_hi)
        g_dy = g_dh = 0.0
        if k > 0:
            dy = yk - y_prev
            dh = h - h_prev
            flat = math.sqrt(dx * dx + dy * dy)
            step = math.sqrt(flat * flat + dh * dh)
            capped = step * inv_vmax
            powered = c_l * flat + c_h * dh + c_s * step
            if powered > TIE * capped:
                total += powered
                v_low = min(v_low, step / powered)
                g_dy, g_dh = (c_l / flat + c_s / step) * dy, c_h + c_s * dh / step
            else:
                total += capped
                v_low = min(v_low, step / capped)
                g_dy, g_dh = inv_vmax * dy / step, inv_vmax * dh / step
            if keep:        # sample k-1 is complete: both its intervals are seen
                _scatter(grad, seg, alpha, k - 1, g_y_prev - g_dy + (g_h_prev - g_dh) * slope_prev)
        if keep and k == m - 1:
            _scatter(grad, seg, alpha, k, g_dy + g_dh * slope)
        y_prev, h_prev, slope_prev, g_y_prev, g_h_prev = yk, h, slope, g_dy, g_dh
    return total, v_low


@numba.njit(cache=True)
def slope_limited_value(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, inv_vmax, c_l, c_h, c_s):
    """Mission time of the polyline start -> waypoints y -> goal under the slope-limited model, and the min speed."""
    return _sweep(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, inv_vmax, c_l, c_h, c_s,
                  np.empty(0))


@numba.njit(cache=True)
def slope_limited_and_gradient(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, inv_vmax, c_l, c_h, c_s):
    """(time, d time / d y, min speed); at a kink the v_max branch's one-sided gradient (module doc)."""
    grad = np.zeros(y.size + 2)
    total, v_low = _sweep(y, y_start, y_goal, seg, alpha, dx, coef, breaks, y_lo, y_hi, inv_vmax, c_l, c_h, c_s,
                          grad)
    return total, grad[1:-1], v_low
