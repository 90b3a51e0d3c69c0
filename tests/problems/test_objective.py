"""The mission time matches the spec: analytic cases, an independent evaluation, an exact gradient."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import RectBivariateSpline

from roverbench import problems
from support.terrains import random_terrain

G, V0 = 3.71, 10.0


def plane(a, nx=11, ny=6, lx=5000.0, ly=2500.0):
    """H = a x on a 5 x 2.5 km map (the bicubic spline reproduces it exactly)."""
    x, y = np.linspace(0, lx, nx), np.linspace(0, ly, ny)
    return problems.Terrain(x, y, a * x[:, None] + 0 * y[None, :])


def test_flat_straight_line_takes_length_over_v0():
    p = problems.make("gaussian", n=6, relief=0.0)
    assert p.straight_time == pytest.approx(500.0, rel=1e-12)


@pytest.mark.parametrize("n", [8, 26])
def test_flat_path_through_sample_nodes_takes_its_2d_length_over_v0(n):
    """With n + 1 dividing m - 1 the samples include every waypoint, so the sampled path is the polyline."""
    p = problems.Problem(plane(0.0), n)
    y = np.random.default_rng(n).uniform(0, 2500, n)
    nodes = np.r_[p.start[1], y, p.goal[1]]
    xs = np.r_[p.start[0], p.x_nodes, p.goal[0]]
    length = np.hypot(np.diff(xs), np.diff(nodes)).sum()
    assert p.mission_time(y) == pytest.approx(length / V0, rel=1e-12)


def test_flat_any_path_takes_its_sampled_2d_length_over_v0():
    p = problems.Problem(plane(0.0), 5)
    y = np.array([100.0, 2400.0, 1250.0, 0.0, 2000.0])
    xy = p.path_xy(y)
    assert p.mission_time(y) == pytest.approx(np.hypot(*np.diff(xy, axis=0).T).sum() / V0, rel=1e-12)


def tilted_closed_form(a, length=5000.0):
    """∫_0^L sqrt(1 + a^2) dx / (v0 - g a x / v0) at cruise torque."""
    return np.sqrt(1 + a * a) * V0 / (G * a) * np.log(V0 / (V0 - G * a * length / V0))


def trapezoid_bound(a, m, length=5000.0):
    """|error| <= L h^2 / 12 max|f''|, f = sqrt(1+a^2)/v(x), f'' = 2 (g a / v0)^2 sqrt(1+a^2) / v^3."""
    h = length / (m - 1)
    v_low = V0 - G * max(a, 0) * length / V0 if a > 0 else V0
    return length * h * h / 12 * 2 * (G * a / V0) ** 2 * np.sqrt(1 + a * a) / v_low ** 3


@pytest.mark.parametrize("a", [0.004, -0.004, 0.001])
def test_tilted_plane_matches_closed_form_within_the_trapezoid_bound(a):
    exact = tilted_closed_form(a)
    ms = np.array([250, 500, 1000])
    errors = []
    for m in ms:
        p = problems.Problem(plane(a), 4, m=m)
        error = abs(p.straight_time - exact)
        assert error <= trapezoid_bound(a, m)
        errors.append(error)
    orders = np.log(np.array(errors[:-1]) / errors[1:]) / np.log((ms[1:] - 1) / (ms[:-1] - 1))
    assert np.all(np.abs(orders - 2) < 0.05), orders   # second order in the sample spacing


def independent_mission_time(terrain, n, y, m=1000, start_y=1250.0, goal_y=1250.0, f_net=0.0, mass=170.0):
    """The spec's recipe written plainly with numpy and RectBivariateSpline."""
    spline = RectBivariateSpline(terrain.x, terrain.y, terrain.z, kx=3, ky=3, s=0)
    lx = terrain.x[-1] - terrain.x[0]
    xn = terrain.x[0] + np.arange(n + 2) * lx / (n + 1)
    yn = np.r_[start_y, y, goal_y]
    xk = terrain.x[0] + np.arange(m) * lx / (m - 1)
    yk = np.interp(xk, xn, yn)
    hk = spline.ev(xk, np.clip(yk, terrain.y[0], terrain.y[-1]))
    ds = np.sqrt(np.diff(xk) ** 2 + np.diff(yk) ** 2 + np.diff(hk) ** 2)
    s = np.r_[0.0, np.cumsum(ds)]
    v = np.maximum(V0 + (f_net * s - mass * G * (hk - hk[0])) / (mass * V0), 0.5)
    return np.sum(ds * (1 / v[:-1] + 1 / v[1:]) / 2)


def test_file_terrain_matches_an_independent_evaluation(terrain_file):
    p = problems.from_file(terrain_file, n=7)
    y = np.random.default_rng(5).uniform(0, 2500, 7)
    assert p.mission_time(y) == pytest.approx(independent_mission_time(p.terrain, 7, y), rel=1e-9)


def test_offset_non_uniform_map_with_torque_and_endpoints_matches_an_independent_evaluation():
    """A map that starts at (1000, -3000), non-square non-uniform cells, off-centre ends, torque above cruise."""
    rng = np.random.default_rng(9)
    x = 1000 + np.concatenate(([0.0], np.sort(rng.uniform(50, 3950, 14)), [4000.0]))
    y = -3000 + np.concatenate(([0.0], np.sort(rng.uniform(30, 1970, 9)), [2000.0]))
    terrain = problems.Terrain(x, y, 20 + 4 * rng.standard_normal((16, 11)))
    vehicle = problems.SeedVehicle()
    p = problems.Problem(terrain, 5, start_y=-2800.0, goal_y=-1500.0, vehicle={"torque": vehicle.cruise_torque + 0.5})
    assert p.start == (1000.0, -2800.0) and p.goal == (5000.0, -1500.0) and p.bounds[0][0] == -3000.0
    waypoints = rng.uniform(-3000, -1000, 5)
    expected = independent_mission_time(terrain, 5, waypoints, start_y=-2800.0, goal_y=-1500.0,
                                        f_net=4 * 0.5 / vehicle.R)
    assert p.mission_time(waypoints) == pytest.approx(expected, rel=1e-9)
    assert p.straight_line()[0] == pytest.approx(-2800.0 + 1300.0 / 6)


def test_torque_above_cruise_speeds_the_rover_on_flat_ground():
    """F_net > 0: v = v0 + b s, b = F / (m v0); t = ln(1 + b L / v0) / b, trapezoid error <= L h^2 b^2 / (6 v0^3)."""
    vehicle = problems.SeedVehicle()
    p = problems.Problem(plane(0.0), 3, vehicle={"torque": vehicle.cruise_torque + 1.0})
    b = 4 * 1.0 / vehicle.R / (vehicle.m * V0)
    exact = np.log(1 + b * 5000 / V0) / b
    h = 5000 / 999
    assert p.straight_time > exact
    assert p.straight_time - exact <= 5000 * h * h * b * b / (6 * V0 ** 3)


def test_stall_is_floored_and_flagged():
    p = problems.Problem(plane(0.01), 3)          # a 50 m climb: the seed rover stalls at 27 m
    result = p.evaluate(p.straight_line())
    assert result["stalled"] and result["min_speed"] < 0.5
    assert np.isfinite(result["mission_time"]) and result["mission_time"] > 0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_gradient_matches_central_differences(seed):
    rng = np.random.default_rng(seed)
    terrain = random_terrain(seed, nx=25, ny=15, uniform=seed != 1)
    vehicle = {"torque": 50.0} if seed == 2 else None
    p = problems.Problem(terrain, 6, vehicle=vehicle)
    y = rng.uniform(300, 2200, 6)
    value, grad = p.value_and_grad(y)
    assert value == p.mission_time(y)
    h = 1e-3
    central = np.array([(p.mission_time(y + h * e) - p.mission_time(y - h * e)) / (2 * h) for e in np.eye(6)])
    assert np.max(np.abs(grad - central)) / np.max(np.abs(central)) < 1e-6


def test_forward_differences_option_approximates_the_gradient():
    p = problems.Problem(random_terrain(4, nx=25, ny=15), 5)
    y = p.straight_line() + 100
    exact = p.value_and_grad(y)[1]
    value, fd = p.value_and_grad(y, gradient="fd")
    assert value == p.mission_time(y)
    assert np.max(np.abs(fd - exact)) < 1e-4 * np.max(np.abs(exact)) + 1e-6


def test_forward_differences_step_back_inside_at_an_upper_bound():
    """At y_i = y1 a forward step would leave the map (as fmincon would not): it is taken backwards."""
    p = problems.Problem(random_terrain(4, nx=25, ny=15), 5)
    y = p.straight_line()
    y[2] = p.terrain.y1
    seen, mission_time = [], p.mission_time
    p.mission_time = lambda point: seen.append(np.array(point)) or mission_time(point)
    fd = p.fd_gradient(y)
    assert len(seen) == 6 and all(np.all(point <= p.terrain.y1) for point in seen)
    exact = p.value_and_grad(y)[1]
    assert np.max(np.abs(fd - exact)) < 1e-4 * np.max(np.abs(exact))


def test_straight_line_and_bounds():
    p = problems.Problem(random_terrain(1), 4, start_y=500.0, goal_y=1500.0)
    np.testing.assert_allclose(p.straight_line(), 500 + 1000 * np.arange(1, 5) / 5)
    lo, hi = p.bounds
    assert lo.tolist() == [0.0] * 4 and hi.tolist() == [2500.0] * 4
    outside = p.evaluate(np.array([0, 0, 2600.0, 0]))
    assert outside["bound_violation"] == pytest.approx(100.0) and not outside["feasible"]
    assert p.evaluate(np.array([0, 0, 2500.0, 0]))["feasible"]


@pytest.mark.parametrize("kwargs, message", [
    (dict(n=0), "n .* >= 1"),
    (dict(n=2.5), "n .* integer"),
    (dict(n=3, start_y=-1.0), "start y = -1.0 is off the map"),
    (dict(n=3, goal_y=3000.0), "goal y = 3000.0 is off the map"),
    (dict(n=3, m=1), "m .* >= 2"),
    (dict(n=3, vehicle={"mass": 1}), "unknown vehicle parameter"),
    (dict(n=3, vehicle={"v0": -1.0}), "v0 must be positive"),
    (dict(n=3, start_y="x"), "start y must be a number"),
])
def test_bad_problems_raise(kwargs, message):
    with pytest.raises(problems.ProblemError, match=message):
        problems.Problem(random_terrain(0), **kwargs)


@pytest.mark.parametrize("y, message", [
    (np.zeros(3), r"shape \(3,\), expected \(4,\)"),
    (np.array([1.0, np.nan, 2.0, 3.0]), "NaN or inf"),
    (np.zeros((2, 2)), "shape"),
    ("abc", "sequence of 4 numbers"),
    (["a", "b", "c", "d"], "sequence of 4 numbers"),
    (np.array(["a", "b", "c", "d"]), "sequence of 4 numbers"),
])
def test_bad_y_raises(y, message):
    p = problems.Problem(random_terrain(0), 4)
    with pytest.raises(problems.ProblemError, match=message):
        p.mission_time(y)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 12),
       fractions=st.lists(st.floats(0, 1), min_size=12, max_size=12))
def test_any_path_time_is_finite_and_positive(seed, n, fractions):
    p = problems.Problem(random_terrain(seed), n)
    y = 2500 * np.array(fractions[:n])
    value, grad = p.value_and_grad(y)
    assert np.isfinite(value) and value > 0 and np.all(np.isfinite(grad))
    assert p.evaluate(p.straight_line())["improvement"] == 0.0
