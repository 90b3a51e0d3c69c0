"""Crater geometry: power-law diameters, the simple-crater profile, and a field of superposed craters."""
import numpy as np

RIM_DECAY = 3.0   # rim height outside the crest falls as (R/r)^3 (ejecta thickness, McGetchin et al. 1973)


def sample_diameters(rng, count, d_min, d_max, exponent=2.0):
    """count diameters in [d_min, d_max] with cumulative N(>D) proportional to D^-exponent (inverse transform)."""
    lo, hi = d_min ** -exponent, d_max ** -exponent
    return (hi + rng.uniform(size=count) * (lo - hi)) ** (-1.0 / exponent)


def crater_profile(r, diameter, depth_ratio=0.2, rim_ratio=0.04):
    """Height relative to the pre-crater surface at distance r from the centre of one simple crater.

    Inside (r < R = D/2) a paraboloid bowl from -depth_ratio D at the centre up to the rim crest
    +rim_ratio D at r = R; outside, the rim falls off as rim_ratio D (R/r)^3.
    """
    radius = 0.5 * diameter
    depth, rim = depth_ratio * diameter, rim_ratio * diameter
    r = np.asarray(r, dtype=float)
    ratio = r / radius
    outside = rim * np.maximum(ratio, 1.0) ** -RIM_DECAY
    return np.where(ratio < 1.0, -depth + (depth + rim) * ratio ** 2, outside)


def crater_field(x, y, centres, diameters, depth_ratio=0.2, rim_ratio=0.04):
    """Sum of the crater profiles on the grid x by y: z[i, j] from every (cx, cy) centre and its diameter."""
    z = np.zeros((np.size(x), np.size(y)))
    for (cx, cy), diameter in zip(centres, diameters):
        r = np.hypot(np.asarray(x)[:, None] - cx, np.asarray(y)[None, :] - cy)
        z += crater_profile(r, diameter, depth_ratio, rim_ratio)
    return z
