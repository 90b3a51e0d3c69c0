"""Speeds along a sampled path under each vehicle model, in numpy (what reports need: how far v strays from v0).

The same equations as the compiled kernels (model.md), written out once more without the adjoint; the
trapezoid on their slowness (or the interval sum, slope-limited) is the kernel's mission time.
"""
import numpy as np


def speeds(vehicle, dx, y, h):
    """Speed [m/s] at the m samples (seed, exact: floored at v_min) or over the m - 1 intervals
    (slope-limited), of the path sampled at x steps dx with heights h at lateral positions y."""
    dh = np.diff(h)
    flat = np.hypot(dx, np.diff(y))
    ds = np.sqrt(flat * flat + dh * dh)
    if vehicle.MODEL == "seed":
        v0, accel, climb, v_min = vehicle.kernel_args()
        s = np.concatenate(([0.0], np.cumsum(ds)))
        return np.maximum(v0 + accel * s - climb * (h - h[0]), v_min)
    if vehicle.MODEL == "exact":
        v0, drive, b, g, v_min = vehicle.kernel_args()
        u = np.empty(h.size)
        u[0] = v0 * v0
        limit = drive / b - 2.0 * g * dh / (ds * b)         # a_k / b: the speed^2 each interval relaxes to
        decay = np.exp(-b * ds)
        for k in range(ds.size):
            u[k + 1] = max(limit[k] + (u[k] - limit[k]) * decay[k], v_min * v_min)
        return np.sqrt(u)
    inv_vmax, c_l, c_h, c_s = vehicle.kernel_args()
    return ds / np.maximum(ds * inv_vmax, c_l * flat + c_h * dh + c_s * ds)
