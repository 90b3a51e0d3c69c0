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
