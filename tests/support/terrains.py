"""Tiny seeded terrains and a one-circle keep-out case, made in the test (no downloads)."""
import numpy as np

from roverbench import problems


def random_terrain(seed, nx=12, ny=9, uniform=True):
    """A small seeded terrain with ~5 m relief on a 5 x 2.5 km map (optionally non-uniform axes)."""
    rng = np.random.default_rng(seed)
    if uniform:
        x, y = np.linspace(0, 5000, nx), np.linspace(0, 2500, ny)
    else:
        x = np.concatenate(([0.0], np.sort(rng.uniform(100, 4900, nx - 2)), [5000.0]))
        y = np.concatenate(([0.0], np.sort(rng.uniform(100, 2400, ny - 2)), [2500.0]))
    return problems.Terrain(x, y, 150 + 5 * rng.standard_normal((nx, ny)))


def one_circle_case(ya=1250.0, yc=1240.0, r=200.0):
    """Flat ground, N = 1 at x = 2500 (a sample point: m = 1001), one circle centred 10 m below the straight
    line. The optimum detours over it, both segments tangent: 2500 (y - yc) = r sqrt(2500^2 + (y - ya)^2),
    the larger root of that quadratic; time = polyline length / v0. Returns (problem, y*, t*)."""
    import math

    p = problems.make("gaussian", n=1, m=1001, zones=[{"circle": [2500.0, yc, r]}], relief=0.0)
    a = 2500.0 ** 2
    y_star = np.roots([a - r * r, -2 * (a * yc - r * r * ya), a * yc * yc - r * r * a - r * r * ya * ya]).real.max()
    return p, y_star, 2 * math.hypot(2500.0, y_star - ya) / p.vehicle.v0


def plane_across(alpha, lx=5000.0, ly=2500.0):
    """H = 150 + alpha (y - ly / 2) on a 5 x 2.5 km map: level along the straight line, tilted across it (the
    bicubic spline reproduces a plane exactly)."""
    x, y = np.linspace(0, lx, 11), np.linspace(0, ly, 6)
    return problems.Terrain(x, y, 150 + alpha * (y[None, :] - ly / 2) + 0 * x[:, None])


def across_closed_form(alpha, length=5000.0, v0=10.0, g=3.71):
    """The least time across plane_across(alpha) between two points on the level line `length` apart (seed model
    at cruise torque). With u = y sqrt(1 + alpha^2) the 3D arc length is the plane's in (x, u) and the speed
    v0 - (g / v0) alpha (y - y_s) = k Y, k = g alpha / (v0 sqrt(1 + alpha^2)), Y the distance in u to the line
    where v = 0: time is 1 / k times the length in the Poincare half-plane metric ds / Y, whose geodesic between
    two points at height Y0 = v0 / k a distance L apart has length arccosh(1 + L^2 / (2 Y0^2)). Returns (time,
    the arc's farthest excursion from the line [m in y])."""
    import math

    k = g * alpha / (v0 * math.sqrt(1 + alpha * alpha))
    y0 = v0 / k
    excursion = (math.hypot(length / 2, y0) - y0) / math.sqrt(1 + alpha * alpha)
    return math.acosh(1 + length ** 2 / (2 * y0 ** 2)) / k, excursion


def plane_along(grade, lx=5000.0, ly=2500.0):
    """H = 150 + grade x on a 5 x 2.5 km map: tilted along the straight line (the bicubic spline reproduces a plane
    exactly). A segment at angle phi to the x axis climbs at grade |cos phi|."""
    x, y = np.linspace(0, lx, 11), np.linspace(0, ly, 6)
    return problems.Terrain(x, y, 150 + grade * x[:, None] + 0 * y[None, :])
