"""The paper's problem: N waypoints at fixed x, their y free, minimize the mission time."""
import functools
import hashlib
import importlib
import json
import math

import numpy as np

from roverbench.problems.errors import ProblemError
from roverbench.problems.slopes import (
    SLOPE_TOLERANCE_DEG,
    max_slope_deg,
    node_weights,
    slope_constraints,
    slope_jacobian,
)
from roverbench.problems.speed_profile import speeds
from roverbench.problems.vehicle import make_vehicle
from roverbench.problems.zones.shapes import FEASIBLE_VIOLATION, ZoneConstraints, parse_zones

FD_STEP = np.sqrt(np.finfo(float).eps)   # MATLAB's forward-difference step factor
KERNELS = {"seed": ("seed", "mission_time_value", "mission_time_and_gradient"),   # model: module, value, both
           "exact": ("exact", "exact_time_value", "exact_time_and_gradient"),
           "slope-limited": ("slope_limited", "slope_limited_value", "slope_limited_and_gradient")}


@functools.cache
def kernels(model):
    """The vehicle model's compiled (value, value and gradient) kernels; their module, and numba with it, is
    imported on first use, so a process that only builds and keys problems never loads them."""
    module, value, both = KERNELS[model]
    module = importlib.import_module(f"roverbench.problems.kernels.{module}")
    return getattr(module, value), getattr(module, both)


@functools.cache
def _path_samples():
    """kernel.path_samples (numba), imported on first use."""
    from roverbench.problems.kernels.seed import path_samples

    return path_samples


def sample_layout(n, m):
    """Segment index and fraction of each of the m equally spaced samples on the n+1 segments."""
    position = np.arange(m) * (n + 1) / (m - 1)
    seg = np.minimum(position.astype(np.int64), n)
    return seg, position - seg


def forward_differences(value, y, f0, lo, hi):
    """The paper's forward differences of value() at y (n calls): MATLAB's step sqrt(eps) max(|y_i|, 1)
    with the sign of y_i, taken backwards where it would leave [lo, hi] and the backward step would not.
    A vector value (shape (m,)) gives rows of shape (m,): the transposed Jacobian."""
    grad = np.empty((y.size, *np.shape(f0)))
    for i in range(y.size):
        step = FD_STEP * max(abs(y[i]), 1.0) * (1.0 if y[i] >= 0 else -1.0)
        if not lo[i] <= y[i] + step <= hi[i] and lo[i] <= y[i] - step <= hi[i]:
            step = -step
        shifted = y.copy()
        shifted[i] += step
        grad[i] = (value(shifted) - f0) / (shifted[i] - y[i])
    return grad


def _count(name, value, minimum):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ProblemError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


class Problem:
    """Terrain, vehicle, start (x0, start_y), goal (x1, goal_y), n waypoints, m samples, bounds, keep-out zones
    and, for a vehicle with a slope limit, one slope constraint per sample interval."""

    def __init__(self, terrain, n, *, vehicle=None, m=1000, start_y=None, goal_y=None, zones=None,
                 source="custom", source_params=None):
        self.terrain = terrain
        self.vehicle = make_vehicle(vehicle)
        self.n = _count("n (number of waypoints)", n, 1)
        self.m = _count("m (number of samples)", m, 2)
        mid = 0.5 * (terrain.y0 + terrain.y1)
        self.start = (terrain.x0, self._on_map("start", mid if start_y is None else start_y))
        self.goal = (terrain.x1, self._on_map("goal", mid if goal_y is None else goal_y))
        self.source, self.source_params = source, dict(source_params or {})
        length = terrain.x1 - terrain.x0
        self.x_nodes = terrain.x0 + np.arange(1, self.n + 1) * length / (self.n + 1)
        self.bounds = (np.full(self.n, terrain.y0), np.full(self.n, terrain.y1))
        self.zones = parse_zones(zones)
        for end, point in (("start", self.start), ("goal", self.goal)):
            inside = next((i for i, zone in enumerate(self.zones) if zone.contains(point)), None)
            if inside is not None:
                raise ProblemError(f"{end} ({point[0]:g}, {point[1]:g}) is inside keep-out zone {inside}")
        self._zones = ZoneConstraints(self.zones, self.start, self.goal, self.x_nodes) if self.zones else None
        self._dx = length / (self.m - 1)
        self._seg, self._alpha = sample_layout(self.n, self.m)
        self._physics = self.vehicle.kernel_args()
        self._slope_limit = self.vehicle.slope_limit_deg

    @functools.cached_property
    def straight_time(self):
        """Mission time [s] of the straight start-goal path (computed on first use)."""
        return self.mission_time(self.straight_line())

    @functools.cached_property
    def _columns(self):
        """(breaks, coefficients) of the terrain's cubics in y at the m sample x (Terrain.sample_columns:
        shared by every problem on the terrain with this m)."""
        return self.terrain.sample_columns(self.m)

    @functools.cached_property
    def _geometry(self):
        """What the kernels take after y, before the vehicle's constants (see kernel_inputs)."""
        breaks, coef = self._columns
        return (self.start[1], self.goal[1], self._seg, self._alpha, self._dx, coef, breaks,
                self.terrain.y0, self.terrain.y1)

    @functools.cached_property
    def _kernels(self):
        """(value, value and gradient) kernels of this problem's vehicle model."""
        return kernels(self.vehicle.MODEL)

    def _on_map(self, name, value):
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ProblemError(f"{name} y must be a number, got {value!r}") from None
        if not (self.terrain.y0 <= value <= self.terrain.y1):
            raise ProblemError(f"{name} y = {value} is off the map [{self.terrain.y0}, {self.terrain.y1}]")
        return value

    def with_n(self, n):
        """The same terrain, vehicle and endpoints with n waypoints (the samples' spline pieces are shared)."""
        return Problem(self.terrain, n, vehicle=self.vehicle, m=self.m, start_y=self.start[1],
                       goal_y=self.goal[1], zones=self.zone_specs, source=self.source,
                       source_params=self.source_params)

    def with_zones(self, zones):
        """The same problem with these keep-out zones (None or [] for none)."""
        return Problem(self.terrain, self.n, vehicle=self.vehicle, m=self.m, start_y=self.start[1],
                       goal_y=self.goal[1], zones=zones, source=self.source,
                       source_params=self.source_params)

    @property
    def zone_specs(self):
        """The zones as JSON-able dicts ([] when there are none)."""
        return [zone.spec() for zone in self.zones]

    @property
    def n_constraints(self):
        """Number of constraint functions: one per (segment, zone), then one per sample interval with a slope limit."""
        return (0 if self._zones is None else self._zones.m) + (0 if self._slope_limit is None else self.m - 1)

    @property
    def spec(self):
        """JSON-able description: enough to rebuild the problem with `problems.make`."""
        spec = {"source": self.source, "params": self.source_params, "n": self.n, "m": self.m,
                "vehicle": self.vehicle.params(), "start_y": self.start[1], "goal_y": self.goal[1]}
        if self.zones:          # only then: problems without zones keep their keys
            spec["zones"] = self.zone_specs
        return spec

    @functools.cached_property
    def key(self):
        """Short content hash of the spec and the terrain values (a Problem does not change: computed once)."""
        text = json.dumps(self.spec, sort_keys=True, default=str) + self.terrain.content_hash()
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def check_y(self, y):
        """y as a float array of shape (n,), or a ProblemError naming what is wrong."""
        try:
            y = np.asarray(y, dtype=float)
        except (TypeError, ValueError):
            raise ProblemError(f"y must be a sequence of {self.n} numbers") from None
        if y.shape != (self.n,):
            raise ProblemError(f"y has shape {y.shape}, expected ({self.n},) for n = {self.n} waypoints")
        if not np.all(np.isfinite(y)):
            raise ProblemError("y contains NaN or inf")
        return y

    def _run(self, gradient, y):
        """The vehicle model's compiled kernel (value, or value and gradient) at y; bad y is named by check_y."""
        y = y if isinstance(y, np.ndarray) and y.dtype == np.float64 else self.check_y(y)
        if y.shape != (self.n,):
            self.check_y(y)
        result = self._kernels[gradient](y, *self._geometry, *self._physics)
        if result[0] != result[0]:
            self.check_y(y)
        return result

    def kernel_inputs(self):
        """(geometry, physics): what the vehicle model's compiled kernels take after y, as this problem passes
        them: start and goal y, the sample layout (segment, fraction), dx, the spline coefficients and breaks,
        the map's y limits; then the vehicle's constants. For callers that run the kernels from numba."""
        return self._geometry, self._physics

    def _samples(self, y):
        """Rows y_k, h_k, dh_k/dy_k of the m samples (kernel.path_samples) of the path through y."""
        breaks, coef = self._columns
        return _path_samples()(self.check_y(y), self.start[1], self.goal[1], self._seg, self._alpha, coef, breaks,
                            self.terrain.y0, self.terrain.y1)

    @functools.cached_property
    def _weights(self):
        """d y_k / d y of the samples (slopes.node_weights), built on first use."""
        return node_weights(self._seg, self._alpha, self.n)

    def mission_time(self, y):
        """Mission time [s] of the path through waypoints y."""
        return self._run(False, y)[0]

    def value_and_grad(self, y, gradient="exact"):
        """(mission time, d time / d y): exact adjoint, or the paper's forward differences with gradient='fd'."""
        if gradient == "fd":
            value = self.mission_time(y)
            return value, self.fd_gradient(y, value)
        if gradient != "exact":
            raise ProblemError(f"gradient must be 'exact' or 'fd', got {gradient!r}")
        value, grad, _ = self._run(True, y)
        return value, grad

    def fd_gradient(self, y, f0=None):
        """Forward differences (see forward_differences): n extra evaluations."""
        y = self.check_y(y)
        f0 = self.mission_time(y) if f0 is None else f0
        return forward_differences(self.mission_time, y, f0, *self.bounds)

    def straight_line(self):
        """Waypoints y of the straight start-goal path."""
        (xs, ys), (xg, yg) = self.start, self.goal
        return ys + (yg - ys) * (self.x_nodes - xs) / (xg - xs)

    def path_xy(self, y):
        """The m sample points (x_k, y_k) of the polyline through y."""
        nodes = np.concatenate(([self.start[1]], self.check_y(y), [self.goal[1]]))
        along = (1 - self._alpha) * nodes[self._seg] + self._alpha * nodes[self._seg + 1]
        return np.column_stack((self.terrain.sample_x(self.m), along))

    def constraints(self, y):
        """Constraints c(y) (c <= 0 feasible): keep-out, one per (segment, zone), then slope, one per sample
        interval (slopes.slope_constraints); empty without zones and slope limit."""
        y = self.check_y(y)
        zones = np.empty(0) if self._zones is None else self._zones.values(y)
        if self._slope_limit is None:
            return zones
        return np.concatenate((zones, slope_constraints(self._samples(y), self._dx, self._tan_max)))

    def constraints_jac(self, y):
        """Exact Jacobian dc/dy of shape (n_constraints, n), rows as in constraints()."""
        y = self.check_y(y)
        zones = np.empty((0, self.n)) if self._zones is None else self._zones.values_and_jacobian(y)[1]
        if self._slope_limit is None:
            return zones
        return np.vstack((zones, slope_jacobian(self._samples(y), self._dx, self._weights)))

    @property
    def _tan_max(self):
        """tan(theta_max) of the slope limit."""
        return math.tan(math.radians(self._slope_limit))

    def speeds(self, y):
        """The vehicle's speed [m/s] along the path through y: at the m samples, or per sample interval for
        slope-limited (problems.speed_profile)."""
        rows = self._samples(y)
        return speeds(self.vehicle, self._dx, rows[0], rows[1])

    def max_speed_deviation(self, y):
        """max |v / v0 - 1| along the path through y (how far the speed strays from the paper's v ~ v0)."""
        return float(np.max(np.abs(self.speeds(y) / self.vehicle.v0 - 1.0)))

    def max_slope_deg(self, y):
        """The steepest grade angle |atan(dh_k / l_k)| over the sample intervals [deg]."""
        return max_slope_deg(self._samples(y), self._dx)

    def max_violation(self, y):
        """Deepest intrusion of the polyline into any keep-out zone [m] (exact polyline distance; 0 if none)."""
        return 0.0 if self._zones is None else self._zones.max_violation(self.check_y(y))

    def feasible(self, y):
        """Within the bounds, out of every keep-out zone (to FEASIBLE_VIOLATION) and within the slope limit."""
        slope = 0.0 if self._slope_limit is None else self.max_slope_deg(y)
        return self._feasible(self.bound_violation(y), self.max_violation(y), slope)

    def _feasible(self, bound_violation, intrusion, slope_deg):
        """The one feasibility rule; a slope limit is met to SLOPE_TOLERANCE_DEG."""
        return (bound_violation == 0.0 and intrusion <= FEASIBLE_VIOLATION
                and (self._slope_limit is None or slope_deg <= self._slope_limit + SLOPE_TOLERANCE_DEG))

    def bound_violation(self, y):
        """Largest distance of a waypoint outside [y0, y1] (0 when feasible)."""
        lo, hi = self.bounds
        y = self.check_y(y)
        return float(max(0.0, np.max(lo - y), np.max(y - hi)))

    def evaluate(self, y):
        """Everything a result reports about the path through y."""
        value, v_low = self._run(False, y)
        violation, intrusion, slope = self.bound_violation(y), self.max_violation(y), self.max_slope_deg(y)
        return {"mission_time": value, "straight_time": self.straight_time,
                "improvement": self.straight_time - value,
                "improvement_pct": 100.0 * (self.straight_time - value) / self.straight_time,
                "min_speed": v_low, "stalled": bool(v_low < self.vehicle.v_min),
                "bound_violation": violation, "max_violation": intrusion, "max_slope_deg": slope,
                "feasible": self._feasible(violation, intrusion, slope)}
