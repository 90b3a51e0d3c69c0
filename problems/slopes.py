"""Grades along the sampled path and the slope limit as constraints, one per sample interval (c <= 0 feasible).

c_k = ((h_{k+1} - h_k) / l_k)^2 - tan^2(theta_max), l_k the horizontal step: the spec's smooth form. Heights
and dh/dy come from the kernel's per-sample cubic pieces (kernel.path_samples), so the Jacobian is
exact (dh/dy is 0 where the map's edge clamps y).
"""
import numpy as np

SLOPE_TOLERANCE_DEG = 1e-3   # a path is within the slope limit when its worst grade angle exceeds it by at most this


def node_weights(seg, alpha, n):
    """(m, n) matrix d y_k / d y_i: sample k's linear weights on waypoint i (the ends are not variables)."""
    weights = np.zeros((seg.size, n + 2))
    rows = np.arange(seg.size)
    weights[rows, seg] = 1.0 - alpha
    weights[rows, seg + 1] += alpha
    return weights[:, 1:-1]


def grades(samples, dx):
    """(dh_k / l_k, l_k) of the m - 1 intervals, from path_samples rows y_k, h_k."""
    flat = np.sqrt(dx * dx + np.diff(samples[0]) ** 2)
    return np.diff(samples[1]) / flat, flat


def max_slope_deg(samples, dx):
    """The steepest grade angle along the sampled path [deg]."""
    return float(np.degrees(np.arctan(np.max(np.abs(grades(samples, dx)[0])))))


def slope_constraints(samples, dx, tan_max):
    """c_k = grade_k^2 - tan^2(theta_max), shape (m - 1,)."""
    return grades(samples, dx)[0] ** 2 - tan_max ** 2


def slope_jacobian(samples, dx, weights):
    """dc/dy of shape (m - 1, n): c_k depends on y_k and y_{k+1}, each a mix of two nodes (node_weights)."""
    grade, flat = grades(samples, dx)
    dy = np.diff(samples[0])
    lean = grade * dy / flat ** 2                 # -d grade / d (y_{k+1} - y_k) through l_k
    ahead = 2.0 * grade * (samples[2, 1:] / flat - lean)
    behind = 2.0 * grade * (-samples[2, :-1] / flat + lean)
    return behind[:, None] * weights[:-1] + ahead[:, None] * weights[1:]
