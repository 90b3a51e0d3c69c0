"""What the free-polyline polish minimizes, with its exact gradient, compiled: the polyline start -> vertices ->
goal, segment i cut into pieces[i] equal pieces, heights from the terrain's per-cell polynomials.

`cruise`: the trapezoid rule on the slowness w(h) = 1 / max(v0 - (g / v0)(h - h0), v_min) over 3D chords (the
seed model at cruise torque, where speed depends on height only), the stall floor's kink rounded off.
`slope_limited`: the sum of the model's interval times max(ds / v_max, c_l l + c_h dh + c_s ds), its kink
rounded off by `eps` (relative: the maximum of a and b becomes (a + b + sqrt((a - b)^2 + (eps a)^2)) / 2, at
most eps a / 2 above it), plus a penalty `weight` * (|g| - tan_limit)^2 per metre on the terrain's grade g along
the segment at every sample beyond tan_limit: the polish keeps a margin below theta_max there, so that its
result is feasible when read at any spacing (reference.continuous).
"""
import math

import numba
import numpy as np

from roverbench.problems.reference.bicubic import guess, point, point2


@numba.njit(cache=True)
def cruise(vertices, pieces, coef, bx, by, v0, climb, v_min, h0, eps):
    """(time, d time / d vertices (k, 2)) of the polyline on the cruise slowness, its stall floor rounded by
    eps: the speed max(v, v_min) becomes (v + v_min + sqrt((v - v_min)^2 + (eps v0)^2)) / 2."""
    k = vertices.shape[0]
    grad = np.zeros((k, 2))
    total = 0.0
    for seg in range(k - 1):
        per_segment = pieces[seg]
        ax, ay = vertices[seg, 0], vertices[seg, 1]
        dx, dy = vertices[seg + 1, 0] - ax, vertices[seg + 1, 1] - ay
        fx, fy = dx / per_segment, dy / per_segment           # one piece's horizontal step
        flat = math.sqrt(fx * fx + fy * fy)
        h_prev = hx_prev = hy_prev = w_prev = dw_prev = 0.0
        p, q = guess(bx, ax), guess(by, ay)
        for s in range(per_segment + 1):
            f = s / per_segment
            h, hx, hy, p, q = point(coef, bx, by, ax + f * dx, ay + f * dy, p, q)
            v = v0 - climb * (h - h0)
            root = math.sqrt((v - v_min) * (v - v_min) + eps * eps * v0 * v0)
            speed = 0.5 * (v + v_min + root)
            w = 1.0 / speed
            dw = climb * 0.5 * (1.0 + (v - v_min) / root) * w * w if root > 0 else climb * w * w
            if s > 0:
                dh = h - h_prev
                dl = math.sqrt(flat * flat + dh * dh)
                mean = 0.5 * (w + w_prev)
                total += dl * mean
                if dl > 0:
                    g_flat, g_dh = mean * flat / dl, mean * dh / dl
                else:
                    g_flat = g_dh = 0.0
                g_a = -g_dh + 0.5 * dl * dw_prev      # d cost / d h at the piece's two ends
                g_b = g_dh + 0.5 * dl * dw
                ux, uy = (fx / flat, fy / flat) if flat > 0 else (0.0, 0.0)
                fa = (s - 1) / per_segment
                for end, weight in ((seg, 1.0 - fa), (seg + 1, fa)):
                    grad[end, 0] += weight * g_a * hx_prev
                    grad[end, 1] += weight * g_a * hy_prev
                for end, weight in ((seg, 1.0 - f), (seg + 1, f)):
                    grad[end, 0] += weight * g_b * hx
                    grad[end, 1] += weight * g_b * hy
                # the piece's horizontal step is (B - A) / per_segment
                grad[seg + 1, 0] += g_flat * ux / per_segment
                grad[seg + 1, 1] += g_flat * uy / per_segment
                grad[seg, 0] -= g_flat * ux / per_segment
                grad[seg, 1] -= g_flat * uy / per_segment
            h_prev, hx_prev, hy_prev, w_prev, dw_prev = h, hx, hy, w, dw
    return total, grad


@numba.njit(cache=True)
def slope_limited(vertices, pieces, coef, bx, by, inv_vmax, c_l, c_h, c_s, eps, tan_limit, weight):
    """(smoothed time + grade penalty, its gradient (k, 2), the exact time of these pieces, the largest |grade|)."""
    k = vertices.shape[0]
    grad = np.zeros((k, 2))
    total = exact = 0.0
    steepest = 0.0
    for seg in range(k - 1):
        per_segment = pieces[seg]
        ax, ay = vertices[seg, 0], vertices[seg, 1]
        dx, dy = vertices[seg + 1, 0] - ax, vertices[seg + 1, 1] - ay
        length = math.sqrt(dx * dx + dy * dy)
        if length == 0.0:
            continue
        ux, uy = dx / length, dy / length
        flat = length / per_segment
        h_prev = hx_prev = hy_prev = 0.0
        p, q = guess(bx, ax), guess(by, ay)
        for s in range(per_segment + 1):
            f = s / per_segment
            h, hx, hy, hxx, hxy, hyy, p, q = point2(coef, bx, by, ax + f * dx, ay + f * dy, p, q)
            # the grade penalty at this sample, per metre of path
            g = hx * ux + hy * uy
            steepest = max(steepest, abs(g))
            excess = abs(g) - tan_limit
            if excess > 0.0:
                total += weight * excess * excess * flat
                g_g = 2.0 * weight * excess * flat * (1.0 if g > 0 else -1.0)
                px, py = g_g * (hxx * ux + hxy * uy), g_g * (hxy * ux + hyy * uy)     # through the sample point
                grad[seg, 0] += (1.0 - f) * px
                grad[seg, 1] += (1.0 - f) * py
                grad[seg + 1, 0] += f * px
                grad[seg + 1, 1] += f * py
                tx, ty = g_g * (hx - g * ux) / length, g_g * (hy - g * uy) / length    # through the direction u
                g_len = weight * excess * excess / per_segment                          # through the piece's length
                grad[seg + 1, 0] += tx + g_len * ux
                grad[seg + 1, 1] += ty + g_len * uy
                grad[seg, 0] -= tx + g_len * ux
                grad[seg, 1] -= ty + g_len * uy
            if s > 0:
                dh = h - h_prev
                ds = math.sqrt(flat * flat + dh * dh)
                a = ds * inv_vmax
                b = c_l * flat + c_h * dh + c_s * ds
                exact += max(a, b)
                gap = a - b
                r = math.sqrt(gap * gap + eps * eps * a * a)
                total += 0.5 * (a + b + r)
                s_a = 0.5 * (1.0 + (gap + eps * eps * a) / r) if r > 0 else 1.0
                s_b = 0.5 * (1.0 - gap / r) if r > 0 else 0.0
                g_flat = s_a * inv_vmax * flat / ds + s_b * (c_l + c_s * flat / ds)
                g_dh = s_a * inv_vmax * dh / ds + s_b * (c_h + c_s * dh / ds)
                fa = (s - 1) / per_segment
                grad[seg, 0] += (1.0 - fa) * (-g_dh) * hx_prev + (1.0 - f) * g_dh * hx
                grad[seg, 1] += (1.0 - fa) * (-g_dh) * hy_prev + (1.0 - f) * g_dh * hy
                grad[seg + 1, 0] += fa * (-g_dh) * hx_prev + f * g_dh * hx
                grad[seg + 1, 1] += fa * (-g_dh) * hy_prev + f * g_dh * hy
                grad[seg + 1, 0] += g_flat * ux / per_segment
                grad[seg + 1, 1] += g_flat * uy / per_segment
                grad[seg, 0] -= g_flat * ux / per_segment
                grad[seg, 1] -= g_flat * uy / per_segment
            h_prev, hx_prev, hy_prev = h, hx, hy
    return total, grad, exact, steepest
