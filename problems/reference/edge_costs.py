"""Interval costs of the reference graph's edges: the time over one short straight step, both ways.

An edge is integrated over sub-intervals of horizontal length l between samples along it: `sample(h)` turns
a sample's heights into what `intervals(flat, a, b)` needs (computed once per sample).
`SlownessCost` is the trapezoid on a position-only slowness w(h) (seed model at cruise torque; the s-free
approximation otherwise): the same both ways, so its graph is undirected. `SlopeLimitedCost` is the
spec's slope-limited interval time max(ds / v_max, (m g (mu l + dh) + drag ds) / P): uphill and
downhill differ, so its graph is directed, and a step steeper than theta_max costs inf (impassable).
"""
import math

import numpy as np


class SlownessCost:
    """Trapezoid on the slowness w(h): ds (w(h_a) + w(h_b)) / 2 both ways."""

    directed = False

    def __init__(self, slowness):
        self.slowness = slowness

    def sample(self, h):
        """(heights, slowness there)."""
        return h, self.slowness(h)

    def intervals(self, flat, a, b):
        """(cost a -> b, cost b -> a) of steps of horizontal length `flat` between samples a and b."""
        cost = 0.5 * np.sqrt(flat * flat + (b[0] - a[0]) ** 2) * (a[1] + b[1])
        return cost, cost


class SlopeLimitedCost:
    """The slope-limited model's interval time each way; inf on a step steeper than theta_max."""

    directed = True

    def __init__(self, vehicle):
        self.inv_vmax, self.c_l, self.c_h, self.c_s = vehicle.kernel_args()
        self.tan2 = math.tan(math.radians(vehicle.theta_max_deg)) ** 2

    def sample(self, h):
        """The heights."""
        return h

    def intervals(self, flat, h_a, h_b):
        """(cost a -> b, cost b -> a): max(ds / v_max, c_l l +- c_h dh + c_s ds), inf where too steep."""
        dh = h_b - h_a
        ds = np.sqrt(flat * flat + dh * dh)
        floor, level = ds * self.inv_vmax, self.c_l * flat + self.c_s * ds
        steep = dh * dh > self.tan2 * flat * flat
        return (np.where(steep, np.inf, np.maximum(floor, level + self.c_h * dh)),
                np.where(steep, np.inf, np.maximum(floor, level - self.c_h * dh)))
