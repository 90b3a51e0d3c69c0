"""The free-polyline polish per vehicle model, each result read continuously (reference.continuous).

`CruisePolish` (the seed model at cruise torque): the objective is the model's own time, two passes (the second
re-spaced along the first), with zones up to ZONE_PASSES while a pass still gains. `SlopePolish` (slope-limited):
rounds of rising grade-penalty weight and falling kink rounding (reference.objectives), the grade held
MARGIN_DEG below theta_max, then the continuous check; a result that still breaks the limit is polished once
more with four times the margin, and dropped if it breaks it again. Either returns (vertices, time): the
continuous time, inf when the result is not feasible.
"""
import math

import numpy as np

from roverbench.problems.reference import objectives
from roverbench.problems.reference.bicubic import bicubic
from roverbench.problems.reference.continuous import read, segment_slopes
from roverbench.problems.reference.graph import cell_size
from roverbench.problems.reference.polyline import arc_lengths, polish, resample, subdivide
from roverbench.problems.reference.zones import FreeZones

SPACING_CELLS = 0.0625            # the polish objective's sample spacing, in grid cells (1.6 m at 25 m cells)
ZONE_PASSES = 6                   # polish passes at most with zones (their half-planes follow the path)
PASS_GAIN = 2.5e-5                # ... while a pass gains more than this (relative)
MARGIN_DEG = 0.02                 # the slope polish keeps every sampled grade this far below theta_max
ROUNDS = ((10.0, 1e-2), (1e2, 1e-3), (1e3, 1e-4), (1e4, 1e-5))   # (grade weight [s/m], kink rounding) in turn
RETRY_MARGIN = 4.0                # a result that breaks the limit is polished again with this times the margin
REFINE_ROUNDS = 2                 # the rounds a refined (subdivided, already polished) path gets
STEEP_SAMPLES, STEEP_PASSES = 4, 3  # samples multiplied on segments found too steep between samples, passes
FLOOR_ROUNDING = 1e-3             # the cruise polish rounds the stall floor's kink over this fraction of v0


class FreePolish:
    """What both polishes share: the problem, its zones, the sample count per segment."""

    def __init__(self, problem):
        self.problem, self.terrain = problem, problem.terrain
        self.table = bicubic(problem.terrain).table
        self.zones = FreeZones(problem.zones) if problem.zones else None
        self.spacing = SPACING_CELLS * cell_size(problem.terrain)

    def base(self, seed_xy, segments, pins=()):
        """seed_xy re-cut into `segments` equal pieces between pins (and a vertex next to each polygon corner)."""
        seed_xy = np.asarray(seed_xy, dtype=float)
        if self.zones is not None:
            pins = np.concatenate((pins, self.zones.corner_pins(seed_xy, 2 * arc_lengths(seed_xy)[-1] / segments)))
        return resample(seed_xy, segments, pins)

    def pieces(self, base):
        """Pieces per segment: each segment sampled at most `spacing` apart (2 pieces at least), with room for
        it to grow by half while the polish moves its ends."""
        lengths = np.hypot(*np.diff(base, axis=0).T)
        return np.maximum(2, np.ceil(lengths / self.spacing)).astype(np.int64)

    def refine(self, xy):
        """The polished polyline with every segment halved, polished again: (vertices, time)."""
        return self.run(subdivide(xy, 2), refining=True)

    def polish(self, seed_xy, segments, pins=()):
        """Polish from seed_xy at `segments` segments: (vertices, continuous time; inf if infeasible)."""
        return self.run(self.base(seed_xy, segments, pins))

    def time(self, xy):
        """The continuous time of a path, inf if it is not feasible."""
        reading = read(self.problem, xy)
        return reading.time if reading.feasible else math.inf


class CruisePolish(FreePolish):
    """The seed model at cruise torque: the time is a path integral of the slowness of height."""

    def __init__(self, problem):
        super().__init__(problem)
        vehicle = problem.vehicle
        h0 = float(bicubic(problem.terrain).heights(*problem.start))
        self.constants = (vehicle.v0, vehicle.climb, vehicle.v_min, h0, FLOOR_ROUNDING)

    def run(self, base, refining=False):
        pieces = self.pieces(base)

        def fg(vertices):
            return objectives.cruise(vertices, pieces, *self.table, *self.constants)

        xy, t = polish(self.terrain, fg, base, self.zones)
        for _ in range(1 if self.zones is None else ZONE_PASSES - 1):
            xy, value = polish(self.terrain, fg, self.base(xy, len(xy) - 1), self.zones)
            gain, t = t - value, value
            if gain <= PASS_GAIN * t:
                break
        return xy, self.time(xy)


class SlopePolish(FreePolish):
    """The slope-limited model: a kink at zero grade and an impassable grade beyond theta_max."""

    def __init__(self, problem, margin_deg=MARGIN_DEG):
        super().__init__(problem)
        self.constants = problem.vehicle.kernel_args()
        self.theta_max = problem.vehicle.theta_max_deg
        self.margin = margin_deg

    def polish(self, seed_xy, segments, pins=()):
        """As FreePolish.polish, with a vertex kept at every corner of the seed (a graph path's switchbacks)."""
        seed_xy = np.asarray(seed_xy, dtype=float)
        return super().polish(seed_xy, segments, np.concatenate((pins, arc_lengths(seed_xy)[1:-1])))

    def run(self, base, refining=False):
        """The penalty rounds (a refinement, already near the limit everywhere, only the last REFINE_ROUNDS),
        then the continuous check (reference.continuous) and its repairs."""
        xy = self._rounds(base, self.pieces(base), self.margin, ROUNDS[-REFINE_ROUNDS:] if refining else ROUNDS)
        for margin in (self.margin, RETRY_MARGIN * self.margin):
            xy = self._resample_steep(xy, margin)
            t = self.time(xy)
            if np.isfinite(t):
                return xy, t
            xy = self._rounds(xy, self.pieces(xy), RETRY_MARGIN * self.margin, ROUNDS[-1:])
        return xy, self.time(xy)

    def _resample_steep(self, xy, margin):
        """The last round again, with STEEP_SAMPLES times the samples on the segments (and their neighbours)
        that the continuous reading finds steeper than the margin allows, while there are any (a grade peak
        between two samples), at most STEEP_PASSES times."""
        pieces = self.pieces(xy)
        for _ in range(STEEP_PASSES):
            steep = segment_slopes(self.terrain, xy) > self.theta_max - 0.5 * margin
            if not steep.any():
                break
            steep[1:] |= steep[:-1].copy()
            steep[:-1] |= steep[1:].copy()
            pieces = np.where(steep, STEEP_SAMPLES * pieces, pieces)
            xy = self._rounds(xy, pieces, margin, ROUNDS[-1:])
        return xy

    def _rounds(self, xy, pieces, margin, rounds=ROUNDS):
        """The penalty rounds from xy, each from the last one's result (normals re-drawn)."""
        tan_limit = math.tan(math.radians(self.theta_max - margin))
        for weight, eps in rounds:
            def fg(vertices, weight=weight, eps=eps):
                value, grad, _, _ = objectives.slope_limited(vertices, pieces, *self.table, *self.constants,
                                                             eps, tan_limit, weight)
                return value, grad
            xy, _ = polish(self.terrain, fg, xy, self.zones)
        return xy


def free_polish(problem):
    """The free-polyline polish of the problem's vehicle, or None where the time depends on the path's history."""
    vehicle = problem.vehicle
    if vehicle.MODEL == "slope-limited":
        return SlopePolish(problem)
    if vehicle.MODEL == "seed" and abs(vehicle.f_net) <= 1e-9 * vehicle.m * vehicle.g:
        return CruisePolish(problem)
    return None
