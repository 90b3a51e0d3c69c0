"""The terrain's bicubic spline as one polynomial per knot cell, evaluated point by point in compiled code.

scipy's RectBivariateSpline (kx = ky = 3, s = 0) is exactly bicubic on each cell between its knots, so its
coefficients in the cell's local coordinates follow from 4 x 4 values per cell, once per terrain. A point then
costs one Horner evaluation instead of a spline call: what the graph's edges, the polish and the continuous
checks need at tens of millions of points. Compiled callers walk from the cell of the previous point (`walk`),
which along a path is a step or none. Points off the map are clamped onto it, and the derivative across a
clamped edge is zero (Terrain.height and Terrain.gradient do the same).
"""
import functools

import numba
import numpy as np

NODES = np.array([0.125, 0.375, 0.625, 0.875])     # local fractions where each cell is sampled (distinct, inside)
_INVERSE = np.linalg.inv(np.vander(NODES, 4, increasing=True))


class Bicubic:
    """Per-cell coefficients of a terrain's spline: breaks bx (P + 1,), by (Q + 1,) and coef (P * Q * 16,), cell
    (p, q)'s H = sum coef[16 (p Q + q) + 4 a + b] tx^a ty^b in the cell's local fractions tx, ty in [0, 1]."""

    def __init__(self, terrain):
        tx, ty = terrain.spline.get_knots()
        self.bx, self.by = np.ascontiguousarray(tx[3:tx.size - 3]), np.ascontiguousarray(ty[3:ty.size - 3])
        wx, wy = np.diff(self.bx), np.diff(self.by)
        xs = (self.bx[:-1, None] + NODES[None, :] * wx[:, None]).ravel()
        ys = (self.by[:-1, None] + NODES[None, :] * wy[:, None]).ravel()
        values = terrain.spline(xs, ys).reshape(wx.size, 4, wy.size, 4).transpose(0, 2, 1, 3)
        self.coef = np.ascontiguousarray(np.einsum("ai,pqij,bj->pqab", _INVERSE, values, _INVERSE).ravel())

    @property
    def table(self):
        """The arguments every compiled evaluation takes: (coef, bx, by)."""
        return self.coef, self.bx, self.by

    def heights(self, x, y):
        """H at the points (any matching shapes)."""
        return self.derivatives(x, y, 0)[0]

    def derivatives(self, x, y, order=1):
        """H (order 0); H, Hx, Hy (order 1); and Hxx, Hxy, Hyy (order 2): an array (1, 3 or 6, *shape)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        out = np.empty(((1, 3, 6)[order],) + x.shape)
        _evaluate(*self.table, np.ascontiguousarray(x).ravel(), np.ascontiguousarray(y).ravel(),
                  out.reshape(out.shape[0], -1))
        return out


@functools.lru_cache(maxsize=8)
def bicubic(terrain):
    """The (cached) Bicubic of a terrain: a terrain's values never change."""
    return Bicubic(terrain)


@numba.njit(cache=True, inline="always")
def walk(breaks, v, i):
    """(piece, local fraction, width, clamped) of coordinate v, clamped onto [breaks[0], breaks[-1]], found by
    walking from piece i."""
    clamped = v < breaks[0] or v > breaks[-1]
    v = min(max(v, breaks[0]), breaks[-1])
    last = breaks.size - 2
    while i > 0 and v < breaks[i]:
        i -= 1
    while i < last and v >= breaks[i + 1]:
        i += 1
    width = breaks[i + 1] - breaks[i]
    return i, (v - breaks[i]) / width, width, clamped


@numba.njit(cache=True, inline="always")
def guess(breaks, v):
    """A piece near coordinate v (exact on a uniform grid): where a walk starts."""
    last = breaks.size - 2
    return min(max(int((v - breaks[0]) * (last + 1) / (breaks[-1] - breaks[0])), 0), last)


@numba.njit(cache=True, inline="always")
def height(coef, base, tx, ty):
    """H in the cell whose coefficients start at `base`, at local fractions (tx, ty)."""
    h = 0.0
    for a in range(3, -1, -1):
        o = base + 4 * a
        h = h * tx + (((coef[o + 3] * ty + coef[o + 2]) * ty + coef[o + 1]) * ty + coef[o])
    return h


@numba.njit(cache=True, inline="always")
def gradient(coef, base, tx, ty):
    """(H, dH/dtx, dH/dty) in the cell at local fractions (divide by the cell's widths for metres)."""
    h = hx = hy = 0.0
    for a in range(3, -1, -1):
        o = base + 4 * a
        c0, c1, c2, c3 = coef[o], coef[o + 1], coef[o + 2], coef[o + 3]
        hx = hx * tx + h
        h = h * tx + (((c3 * ty + c2) * ty + c1) * ty + c0)
        hy = hy * tx + ((3.0 * c3 * ty + 2.0 * c2) * ty + c1)
    return h, hx, hy


@numba.njit(cache=True, inline="always")
def hessian(coef, base, tx, ty):
    """(H, Hx, Hy, Hxx, Hxy, Hyy) in local fractions (divide by the widths' powers for metres)."""
    h = hx = hxx = hy = hxy = hyy = 0.0
    for a in range(3, -1, -1):
        o = base + 4 * a
        c0, c1, c2, c3 = coef[o], coef[o + 1], coef[o + 2], coef[o + 3]
        hxx = hxx * tx + 2.0 * hx               # Horner for the second derivative: p'' = p'' t + 2 p'
        hx = hx * tx + h
        h = h * tx + (((c3 * ty + c2) * ty + c1) * ty + c0)
        hxy = hxy * tx + hy
        hy = hy * tx + ((3.0 * c3 * ty + 2.0 * c2) * ty + c1)
        hyy = hyy * tx + (6.0 * c3 * ty + 2.0 * c2)
    return h, hx, hy, hxx, hxy, hyy


@numba.njit(cache=True, inline="always")
def point(coef, bx, by, x, y, p, q):
    """(H, Hx, Hy, p, q) at (x, y), walking from cell (p, q); derivatives across a clamped edge are zero."""
    p, tx, wx, cx = walk(bx, x, p)
    q, ty, wy, cy = walk(by, y, q)
    h, hx, hy = gradient(coef, 16 * (p * (by.size - 1) + q), tx, ty)
    return h, 0.0 if cx else hx / wx, 0.0 if cy else hy / wy, p, q


@numba.njit(cache=True, inline="always")
def point2(coef, bx, by, x, y, p, q):
    """(H, Hx, Hy, Hxx, Hxy, Hyy, p, q) at (x, y), walking from cell (p, q)."""
    p, tx, wx, cx = walk(bx, x, p)
    q, ty, wy, cy = walk(by, y, q)
    h, hx, hy, hxx, hxy, hyy = hessian(coef, 16 * (p * (by.size - 1) + q), tx, ty)
    kx = 0.0 if cx else 1.0 / wx
    ky = 0.0 if cy else 1.0 / wy
    return h, hx * kx, hy * ky, hxx * kx * kx, hxy * kx * ky, hyy * ky * ky, p, q


@numba.njit(cache=True)
def _evaluate(coef, bx, by, xs, ys, out):
    """Fill out[:, k] with the first out.shape[0] of (H, Hx, Hy, Hxx, Hxy, Hyy) at (xs[k], ys[k])."""
    p = q = 0
    jump = 4.0 * (bx[-1] - bx[0]) / (bx.size - 1)
    rows = out.shape[0]
    for k in range(xs.size):
        if k == 0 or abs(xs[k] - xs[k - 1]) + abs(ys[k] - ys[k - 1]) > jump:
            p, q = guess(bx, xs[k]), guess(by, ys[k])
        h, hx, hy, hxx, hxy, hyy, p, q = point2(coef, bx, by, xs[k], ys[k], p, q)
        out[0, k] = h
        if rows > 1:
            out[1, k], out[2, k] = hx, hy
        if rows > 3:
            out[3, k], out[4, k], out[5, k] = hxx, hxy, hyy
