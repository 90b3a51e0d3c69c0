"""The reference under the `exact` and `slope-limited` vehicle models: closed forms on planes, the directed
graph (uphill costs more), impassable edges left out, switchbacks up a slope too steep to climb straight."""
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import quad

from roverbench import problems
from roverbench.problems.reference.compute import compute_reference, reference_seeded_optimum
from roverbench.problems.reference.continuous import read
from roverbench.solvers import ReferencePath
from roverbench.solvers.builtin.global_family import reference_starts

# the spec's Mars constants, written out here (not read from the code under test)
MASS, G, MU, RHO, CD, AREA, V0 = 170.0, 3.71, 0.6, 0.0145, 0.33, 3.0, 10.0
F_ROLL, F_DRAG = MU * MASS * G, 0.5 * RHO * CD * AREA * V0 ** 2


def plane(a, nx=26, ny=11, step=None):
    """H = a x on the 5 x 2.5 km map at 200 x 250 m cells (the bicubic spline reproduces it exactly);
    `step` (x0, rise) adds a 100 m wide ramp of that rise at x0 across the whole map."""
    x, y = np.linspace(0, 5000, nx), np.linspace(0, 2500, ny)
    h = a * x[:, None] + 0 * y[None, :]
    if step is not None:
        x0, rise = step
        h = h + rise * np.clip((x[:, None] - x0) / 100.0, 0.0, 1.0)
    return problems.Terrain(x, y, h)


def slope_limited_time(a, length=5000.0):
    """The spec's slope-limited time along x on H = a x at the default P and v_max (= v0)."""
    theta = math.atan(a)
    force = MASS * G * (MU * math.cos(theta) + math.sin(theta)) + F_DRAG
    power = V0 * (F_ROLL + F_DRAG)
    speed = V0 if force <= power / V0 else power / force
    return length * math.hypot(1, a) / speed


@pytest.mark.parametrize("a", [0.05, -0.05])
def test_slope_limited_reference_on_a_plane_is_the_closed_form_each_way(a):
    """Uphill the rover is power-limited (v = P / F), downhill it runs at v_max: the directed graph's
    straight row is the optimum either way (any detour adds length for the same climb)."""
    ref = compute_reference(problems.Problem(plane(a), 4, vehicle={"model": "slope-limited"}))
    assert ref.t_ref == pytest.approx(slope_limited_time(a), rel=1e-9)
    assert ref.details["exact"] is True and ref.error_estimate < 1e-6


def test_slope_limited_reference_climbs_a_too_steep_slope_by_switchbacks():
    """On a 30 degree plane (theta_max 25) the straight line is infeasible; the reference zigzags with every
    segment at most 25 degrees steep, read continuously, and needs at least the climb's power-limited time."""
    a = math.tan(math.radians(30))
    problem = problems.Problem(plane(a, nx=51, ny=26), 4, vehicle={"model": "slope-limited"})
    assert not problem.feasible(problem.straight_line())
    ref = compute_reference(problem)
    assert read(problem, ref.path_xy).feasible and np.ptp(ref.path_xy[:, 1]) > 0
    d = np.diff(ref.path_xy, axis=0)
    grade = a * np.abs(d[:, 0]) / np.hypot(d[:, 0], d[:, 1])
    assert grade.max() <= math.tan(math.radians(25)) * (1 + 1e-12)
    climb = MASS * G * a * 5000 / (V0 * (F_ROLL + F_DRAG))        # c_h * total rise: a lower bound
    assert climb < ref.t_ref < np.inf


def test_a_wall_steeper_than_theta_max_across_the_map_has_no_path():
    problem = problems.Problem(plane(0.0, step=(2400.0, 300.0)), 4, vehicle={"model": "slope-limited"})
    with pytest.raises(problems.ProblemError, match="no graph path"):
        compute_reference(problem)


def test_exact_reference_on_flat_ground_is_length_over_v0():
    ref = compute_reference(problems.Problem(plane(0.0), 4, vehicle={"model": "exact"}))
    assert ref.t_ref == pytest.approx(5000 / V0, rel=1e-9)
    assert ref.details["exact"] is False and "not a global minimum" in ref.details["note"]


@pytest.mark.parametrize("a", [0.0005, -0.002])
def test_exact_reference_on_an_incline_is_the_analytic_straight_time(a):
    """H = a x: u(s) = q + (v0^2 - q) exp(-b s) along x (the ODE's solution); the reference reads its paths
    continuously, so its time is the integral of 1 / sqrt(u) over the straight line, its optimum."""
    b = RHO * CD * AREA / MASS
    q = (2 / MASS * F_DRAG - 2 * G * a / math.hypot(1, a)) / b
    integral, _ = quad(lambda s: 1 / math.sqrt(q + (V0 ** 2 - q) * math.exp(-b * s)), 0, 5000 * math.hypot(1, a),
                       epsabs=0, epsrel=1e-13)
    ref = compute_reference(problems.Problem(plane(a), 4, vehicle={"model": "exact"}))
    assert ref.t_ref == pytest.approx(integral, rel=1e-8)


def test_slope_limited_seeded_optimum_is_feasible_and_no_worse_than_straight():
    problem = problems.make("gaussian", n=6, seed=3, size_x=2000.0, size_y=1000.0, relief=40.0,
                            vehicle={"model": "slope-limited"})
    ref = compute_reference(problem)
    y, t = reference_seeded_optimum(problem, ref, cache=False)
    assert problem.feasible(y) and t == pytest.approx(problem.mission_time(y), rel=1e-12)
    assert ref.t_ref <= t * (1 + 1e-9)
    if problem.feasible(problem.straight_line()):
        assert t <= problem.straight_time * (1 + 1e-9)


def test_multistart_takes_the_distinct_reference_corridors_as_starts():
    x_nodes = np.array([1000.0, 2000.0, 3000.0])
    line = np.array([[0.0, 500.0], [4000.0, 500.0]])
    north, twin = np.array([[0.0, 500.0], [2000.0, 900.0], [4000.0, 500.0]]), line + [0.0, 0.4]
    objective = SimpleNamespace(description=SimpleNamespace(x_nodes=x_nodes),
                                bounds=(np.zeros(3), np.full(3, 1000.0)),
                                reference=ReferencePath(line, 400.0, 1.0, (twin, north)))
    starts = reference_starts(objective, 3)
    assert [label for label, _ in starts] == ["reference path", "reference corridor 2"]
    np.testing.assert_allclose(starts[1][1], [700.0, 900.0, 700.0])
    assert len(reference_starts(objective, 1)) == 1
