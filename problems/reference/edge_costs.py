"""Interval costs of the reference graph's edges: the time over one short straight step, both ways, compiled.

An edge is integrated over sub-intervals of horizontal length `flat` between samples along it.
`SLOWNESS` kinds are the trapezoid on a position-only slowness w(h) (the seed model at cruise torque, exact; the
s-free approximation of the seed model off cruise and of the exact model): the same both ways, so the graph is
undirected. `SLOPE_LIMITED` is the spec's interval time max(ds / v_max, c_l l + c_h dh + c_s ds): uphill and
downhill differ, so the graph is directed, and an edge whose grade exceeds tan(theta_max) at any sample is
impassable. The grade there is the terrain's own directional derivative, not a chord's: every chord of the edge,
at any spacing, is an average of it, so an edge passable here is passable under any sampling.
"""
import math
from dataclasses import dataclass

import numba
import numpy as np

SEED, EXACT, SLOPE_LIMITED = 0, 1, 2        # kinds: seed-model slowness, exact-model s-free slowness, slope-limited


@dataclass(frozen=True)
class EdgeModel:
    """A compiled interval-cost model: its kind, its constants (params), tan(theta_max) (inf: no limit)."""

    kind: int
    params: np.ndarray
    tan_max: float

    @property
    def directed(self):
        return self.kind == SLOPE_LIMITED


def edge_model(problem):
    """The graph's interval cost model for the problem's vehicle (speeds relative to the start's height)."""
    vehicle = problem.vehicle
    h0 = float(problem.terrain.height(*problem.start))
    if vehicle.MODEL == "slope-limited":
        return EdgeModel(SLOPE_LIMITED, np.array(vehicle.kernel_args(), dtype=float),
                         math.tan(math.radians(vehicle.theta_max_deg)))
    if vehicle.MODEL == "exact":
        return EdgeModel(EXACT, np.array([vehicle.v0, vehicle.g, vehicle.v_min, h0]), math.inf)
    return EdgeModel(SEED, np.array([vehicle.v0, vehicle.climb, vehicle.v_min, h0]), math.inf)


@numba.njit(cache=True, inline="always")
def slowness(kind, params, h):
    """w(h) = 1 / max(v, v_min): seed v0 - g (h - h0) / v0, exact sqrt(v0^2 - 2 g (h - h0)); 0 for slope-limited."""
    if kind == SEED:
        return 1.0 / max(params[0] - params[1] * (h - params[3]), params[2])
    if kind == EXACT:
        u = params[0] * params[0] - 2.0 * params[1] * (h - params[3])
        return 1.0 / math.sqrt(max(u, params[2] * params[2]))
    return 0.0


@numba.njit(cache=True, inline="always")
def interval(kind, params, flat, h_a, h_b, w_a, w_b):
    """(cost a -> b, cost b -> a) of a step of horizontal length `flat` between samples a and b."""
    dh = h_b - h_a
    ds = math.sqrt(flat * flat + dh * dh)
    if kind != SLOPE_LIMITED:
        cost = 0.5 * ds * (w_a + w_b)
        return cost, cost
    floor = ds * params[0]
    level = params[1] * flat + params[3] * ds
    return max(floor, level + params[2] * dh), max(floor, level - params[2] * dh)


def interval_costs(model, flat, h_a, h_b):
    """(forward, backward) interval costs for arrays (numpy; the compiled edges use `interval`)."""
    h_a, h_b = np.asarray(h_a, dtype=float), np.asarray(h_b, dtype=float)
    dh = h_b - h_a
    ds = np.sqrt(flat * flat + dh * dh)
    if model.kind != SLOPE_LIMITED:
        w = [_slowness_array(model, h) for h in (h_a, h_b)]
        cost = 0.5 * ds * (w[0] + w[1])
        return cost, cost
    inv_vmax, c_l, c_h, c_s = model.params
    floor, level = ds * inv_vmax, c_l * flat + c_s * ds
    return np.maximum(floor, level + c_h * dh), np.maximum(floor, level - c_h * dh)


def _slowness_array(model, h):
    v0, rate, v_min, h0 = model.params
    if model.kind == SEED:
        return 1.0 / np.maximum(v0 - rate * (h - h0), v_min)
    return 1.0 / np.sqrt(np.maximum(v0 * v0 - 2.0 * rate * (h - h0), v_min * v_min))
