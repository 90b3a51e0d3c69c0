"""The `exact` and `slope-limited` vehicle models match the spec: closed forms, an independent numpy evaluation,
exact gradients and slope Jacobians, slopes as constraints beside keep-out zones, the CLI and TOML configs."""
import json
import math
import textwrap

import numpy as np
import pytest
from scipy.interpolate import RectBivariateSpline

from roverbench import problems
from roverbench.bench.grid import config as config_lib
from roverbench.bench.grid import expand as grid_lib
from roverbench.problems.vehicle import ExactVehicle, SlopeLimitedVehicle
from support.cli import run_cli
from support.terrains import random_terrain

# the spec's Mars constants, written out here (not read from the code under test)
R, MASS, G, CD, MU, AREA, RHO, V0, V_MIN = 0.5, 170.0, 3.71, 0.33, 0.6, 3.0, 0.0145, 10.0, 0.5
F_ROLL, F_DRAG = MU * MASS * G, 0.5 * RHO * CD * AREA * V0 ** 2
SEED_PARAMS = {"R": R, "m": MASS, "g": G, "cd": CD, "mu_rr": MU, "area": AREA, "rho": RHO, "v0": V0,
               "v_min": V_MIN, "torque": None}
MODELS = ("seed", "exact", "slope-limited")


def plane(ax=0.0, ay=0.0, nx=11, ny=6):
    """H = ax x + ay y on a 5 x 2.5 km map (the bicubic spline reproduces it exactly)."""
    x, y = np.linspace(0, 5000, nx), np.linspace(0, 2500, ny)
    return problems.Terrain(x, y, ax * x[:, None] + ay * y[None, :])


def rugged_terrain(seed):
    """A small seeded terrain with ~300 m relief on 450 x 310 m cells: grades up to ~45 degrees."""
    rng = np.random.default_rng(seed)
    x, y = np.linspace(0, 5000, 12), np.linspace(0, 2500, 9)
    return problems.Terrain(x, y, 150 + 300 * rng.standard_normal((12, 9)))


def central_differences(f, y, h=1e-3):
    """Central differences of f (scalar or vector) at y: shape (n, *f.shape)."""
    return np.array([(f(y + h * e) - f(y - h * e)) / (2 * h) for e in np.eye(y.size)])


def assert_gradient(p, y, rel=1e-6, h=1e-3):
    value, grad = p.value_and_grad(y)
    assert value == p.mission_time(y)
    fd = central_differences(p.mission_time, y, h)
    assert np.max(np.abs(grad - fd)) <= rel * np.max(np.abs(fd))


# --- the models as parameters --------------------------------------------------------------------------------

def test_seed_params_and_keys_are_unchanged_and_models_make_different_keys():
    seed = problems.make("gaussian", n=6, seed=0)
    assert seed.vehicle.params() == SEED_PARAMS                       # no "model" key: the old problem keys
    assert problems.make("gaussian", n=6, seed=0, vehicle={"model": "seed"}).key == seed.key
    keys = {model: problems.make("gaussian", n=6, seed=0, vehicle={"model": model}).key for model in MODELS}
    assert len(set(keys.values())) == 3 and keys["seed"] == seed.key
    assert ExactVehicle().params() == {"model": "exact", **SEED_PARAMS}
    assert SlopeLimitedVehicle().params() == {"model": "slope-limited", "m": MASS, "g": G, "cd": CD, "mu_rr": MU,
                                              "area": AREA, "rho": RHO, "v0": V0, "p_max": None, "v_max": None,
                                              "theta_max_deg": 25.0}
    for model in MODELS:        # params rebuild the same vehicle (and survive JSON)
        vehicle = problems.make_vehicle({"model": model})
        assert problems.make_vehicle(json.loads(json.dumps(vehicle.params()))) == vehicle


def test_derived_defaults_are_the_spec_formulas():
    assert ExactVehicle().derived()["torque"] == pytest.approx(R * (F_ROLL + F_DRAG) / 4, rel=1e-15)
    assert SlopeLimitedVehicle().derived() == pytest.approx({"p_max": V0 * (F_ROLL + F_DRAG), "v_max": V0}, rel=1e-15)
    assert SlopeLimitedVehicle(v0=8.0).derived()["v_max"] == 8.0


@pytest.mark.parametrize("spec, message", [
    ({"model": "warp"}, "unknown vehicle model 'warp'"),
    ({"model": "slope-limited", "R": 0.4}, "unknown vehicle parameter.*R of model slope-limited"),
    ({"model": "exact", "p_max": 10.0}, "unknown vehicle parameter.*p_max"),
    ({"model": "slope-limited", "theta_max_deg": 90.0}, "theta_max_deg must be below 90"),
    ({"model": "slope-limited", "p_max": -1.0}, "p_max must be positive"),
    ({"model": "exact", "rho": float("inf")}, "rho must be a finite number"),
    ({"model": "exact", "v0": "fast"}, "v0 must be a finite number"),
])
def test_bad_vehicles_raise(spec, message):
    with pytest.raises(problems.ProblemError, match=message):
        problems.make_vehicle(spec)


# --- closed forms --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("model", MODELS)
def test_flat_ground_takes_the_polyline_length_over_v0(model):
    """n + 1 = 9 divides m - 1 = 999: the samples include every waypoint, so the sampled path is the polyline."""
    p = problems.Problem(plane(), 8, vehicle={"model": model})
    y = np.random.default_rng(3).uniform(0, 2500, 8)
    xs = np.r_[p.start[0], p.x_nodes, p.goal[0]]
    length = np.hypot(np.diff(xs), np.diff(np.r_[p.start[1], y, p.goal[1]])).sum()
    assert p.mission_time(y) == pytest.approx(length / V0, rel=1e-12)
    assert p.evaluate(y)["max_slope_deg"] == 0.0


def exact_speed_squared(s, grade_sin, torque=None, rho=RHO):
    """u(s) = q + (v0^2 - q) exp(-b s), q = (2/m)(F_drive - F_roll)/b - 2 g sin(theta)/b: the ODE's solution."""
    b = rho * CD * AREA / MASS
    f_drive = F_ROLL + 0.5 * rho * CD * AREA * V0 ** 2 if torque is None else 4 * torque / R
    q = (2 / MASS * (f_drive - F_ROLL) - 2 * G * grade_sin) / b
    return q + (V0 ** 2 - q) * np.exp(-b * s), b, q


@pytest.mark.parametrize("a, torque", [(0.001, None), (-0.001, None), (0.0, R * (F_ROLL + F_DRAG) / 4 + 0.2)])
def test_exact_model_on_an_incline_follows_the_analytic_speed(a, torque):
    """H = a x, path along x: constant grade sin(theta) = a / sqrt(1 + a^2), so the step is the ODE's own
    solution at every sample. The trapezoid on those analytic speeds is the kernel's time (to rounding); the
    continuous time T = ln(|z0 - sq| (zL + sq) / ((z0 + sq) |zL - sq|)) / (b sq), z = sqrt(u), sq = sqrt(q)
    is within the trapezoid's error."""
    vehicle = {"model": "exact"} if torque is None else {"model": "exact", "torque": torque}
    p = problems.Problem(plane(a), 4, vehicle=vehicle)
    ds = 5000 / 999 * math.hypot(1, a)
    u, b, q = exact_speed_squared(ds * np.arange(1000), a / math.hypot(1, a), torque)
    trapezoid = np.sum(ds * (1 / np.sqrt(u[:-1]) + 1 / np.sqrt(u[1:])) / 2)
    assert p.straight_time == pytest.approx(trapezoid, rel=1e-11)
    z0, zl, sq = V0, math.sqrt(u[-1]), math.sqrt(q)
    continuous = math.log(abs(z0 - sq) * (zl + sq) / ((z0 + sq) * abs(zl - sq))) / (b * sq)
    assert p.straight_time == pytest.approx(continuous, rel=1e-7)     # the trapezoid's O(h^2) error
    assert p.evaluate(p.straight_line())["min_speed"] == pytest.approx(math.sqrt(min(u)), rel=1e-11)


@pytest.mark.parametrize("a, vehicle, limited", [
    (0.05, {}, True), (-0.05, {}, False),                        # default P: uphill power-limited, downhill v_max
    (0.0, {"p_max": 3000.0, "v_max": 8.0}, True),                # flat, but P < F v_max
    (0.2, {"p_max": 5000.0, "v_max": 12.0, "mu_rr": 0.3}, False),  # steep, but P > F v_max
])
def test_slope_limited_on_an_incline_runs_at_the_power_limit(a, vehicle, limited):
    """v = P / F with F = m g (mu cos + sin) + rho C_D A v_max^2 / 2 where F > P / v_max, else v_max."""
    p = problems.Problem(plane(a), 4, vehicle={"model": "slope-limited", **vehicle})
    mu, v_max = vehicle.get("mu_rr", MU), vehicle.get("v_max", V0)
    power = vehicle.get("p_max", V0 * (MU * MASS * G + F_DRAG))
    theta = math.atan(a)
    force = MASS * G * (mu * math.cos(theta) + math.sin(theta)) + 0.5 * RHO * CD * AREA * v_max ** 2
    speed = v_max if force <= power / v_max else power / force
    assert (speed < v_max) == limited
    assert p.straight_time == pytest.approx(5000 * math.hypot(1, a) / speed, rel=1e-12)
    assert p.evaluate(p.straight_line())["min_speed"] == pytest.approx(speed, rel=1e-12)


@pytest.mark.parametrize("model", MODELS)
def test_every_model_reports_the_worst_grade_angle(model):
    p = problems.Problem(plane(0.1), 4, vehicle={"model": model})
    assert p.evaluate(p.straight_line())["max_slope_deg"] == pytest.approx(math.degrees(math.atan(0.1)), rel=1e-12)


def test_an_incline_steeper_than_theta_max_is_infeasible():
    steep = problems.Problem(plane(math.tan(math.radians(30))), 3, vehicle={"model": "slope-limited"})
    y = steep.straight_line()
    assert not steep.feasible(y) and not steep.evaluate(y)["feasible"]
    assert steep.evaluate(y)["max_slope_deg"] == pytest.approx(30.0, rel=1e-12)
    assert steep.evaluate(y)["max_violation"] == 0.0          # still the keep-out intrusion [m]
    expected = math.tan(math.radians(30)) ** 2 - math.tan(math.radians(25)) ** 2
    np.testing.assert_allclose(steep.constraints(y), expected, rtol=1e-10)
    gentle = problems.Problem(plane(math.tan(math.radians(20))), 3, vehicle={"model": "slope-limited"})
    assert gentle.feasible(gentle.straight_line()) and gentle.evaluate(gentle.straight_line())["feasible"]
    assert np.all(gentle.constraints(gentle.straight_line()) < 0)


def test_the_slope_limit_holds_to_a_thousandth_of_a_degree():
    a = math.tan(math.radians(20))
    at_limit = problems.Problem(plane(a), 3, vehicle={"model": "slope-limited", "theta_max_deg": 20.0 - 0.5e-3})
    beyond = problems.Problem(plane(a), 3, vehicle={"model": "slope-limited", "theta_max_deg": 20.0 - 2e-3})
    assert at_limit.feasible(at_limit.straight_line()) and not beyond.feasible(beyond.straight_line())


@pytest.mark.parametrize("model", ["seed", "exact"])
def test_models_without_a_slope_limit_have_no_slope_constraints(model):
    p = problems.Problem(plane(math.tan(math.radians(30))), 3, vehicle={"model": model})
    y = p.straight_line()
    assert p.n_constraints == 0 and p.constraints(y).shape == (0,) and p.constraints_jac(y).shape == (0, 3)
    assert p.feasible(y) and p.evaluate(y)["max_slope_deg"] == pytest.approx(30.0, rel=1e-12)


# --- an independent implementation of the spec ---------------------------------------------------------------

def independent_path(terrain, n, y, m, start_y, goal_y):
    """Samples x_k, y_k, h_k of the polyline, written plainly with numpy and RectBivariateSpline."""
    spline = RectBivariateSpline(terrain.x, terrain.y, terrain.z, kx=3, ky=3, s=0)
    lx = terrain.x[-1] - terrain.x[0]
    xn = terrain.x[0] + np.arange(n + 2) * lx / (n + 1)
    xk = terrain.x[0] + np.arange(m) * lx / (m - 1)
    yk = np.interp(xk, xn, np.r_[start_y, y, goal_y])
    return xk, yk, spline.ev(xk, np.clip(yk, terrain.y[0], terrain.y[-1]))


def independent_exact(xk, yk, hk, torque=None, rho=RHO):
    """The spec's exact step in u = v^2, literally: u_{k+1} = a_k/b + (u_k - a_k/b) exp(-b ds_k), floored."""
    ds = np.sqrt(np.diff(xk) ** 2 + np.diff(yk) ** 2 + np.diff(hk) ** 2)
    f_drive = 4 * (R * (F_ROLL + 0.5 * rho * CD * AREA * V0 ** 2) / 4 if torque is None else torque) / R
    b = rho * CD * AREA / MASS
    u = [V0 ** 2]
    for step, dh in zip(ds, np.diff(hk)):
        a = 2 / MASS * (f_drive - F_ROLL) - 2 * G * dh / step
        u.append(max(a / b + (u[-1] - a / b) * math.exp(-b * step), V_MIN ** 2))
    slowness = 1 / np.sqrt(u)
    return np.sum(ds * (slowness[:-1] + slowness[1:]) / 2)


def independent_slope_limited(xk, yk, hk, p_max=None, v_max=None, theta_max_deg=25.0):
    """(time, worst slope constraint): theta_k = atan(dh/l), F_k, v_k and t = sum ds/v as the spec writes them."""
    v_max = V0 if v_max is None else v_max
    power = V0 * (F_ROLL + F_DRAG) if p_max is None else p_max
    dx, dy, dh = np.diff(xk), np.diff(yk), np.diff(hk)
    flat, ds = np.hypot(dx, dy), np.sqrt(dx ** 2 + dy ** 2 + dh ** 2)
    theta = np.arctan(dh / flat)
    force = MASS * G * (MU * np.cos(theta) + np.sin(theta)) + 0.5 * RHO * CD * AREA * v_max ** 2
    speed = np.where(force <= power / v_max, v_max, power / force)
    worst = np.max((dh / flat) ** 2 - math.tan(math.radians(theta_max_deg)) ** 2)
    return np.sum(ds / speed), worst


def independent_cases(seed, vehicle):
    """(problem, y, independent samples) on a ~5 m and a ~300 m relief terrain (non-uniform axes, off-centre ends)."""
    rng = np.random.default_rng(seed)
    for terrain in (random_terrain(seed, nx=20, ny=11, uniform=False), rugged_terrain(seed)):
        p = problems.Problem(terrain, 5, start_y=600.0, goal_y=1900.0, vehicle=vehicle)
        y = rng.uniform(0, 2500, 5)
        yield p, y, independent_path(terrain, 5, y, 1000, 600.0, 1900.0)


@pytest.mark.parametrize("seed, vehicle", [(0, {}), (1, {"rho": 1.2}), (2, {"torque": 47.0}), (3, {"torque": 60.0})])
def test_exact_model_matches_an_independent_evaluation(seed, vehicle):
    """With stalls on the rugged terrain, and an Earth-like air (b ds > 1e-3: the kernel's expm1 branch)."""
    for p, y, path in independent_cases(seed, {"model": "exact", **vehicle}):
        expected = independent_exact(*path, torque=vehicle.get("torque"), rho=vehicle.get("rho", RHO))
        assert p.mission_time(y) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("seed, vehicle", [(0, {}), (1, {"p_max": 2500.0, "v_max": 7.0}), (2, {"theta_max_deg": 40.0})])
def test_slope_limited_matches_an_independent_evaluation(seed, vehicle):
    for p, y, path in independent_cases(seed, {"model": "slope-limited", **vehicle}):
        expected, worst = independent_slope_limited(*path, **vehicle)
        assert p.mission_time(y) == pytest.approx(expected, rel=1e-9)
        assert p.constraints(y).max() == pytest.approx(worst, rel=1e-9)
        assert p.feasible(y) == (worst <= 0)


# --- gradients and Jacobians ---------------------------------------------------------------------------------

@pytest.mark.parametrize("seed, vehicle", [(0, {}), (1, {"rho": 1.2}), (2, {"torque": 50.0}), (3, {"torque": 46.0}),
                                           (4, {"v0": 6.0, "v_min": 1.0})])
def test_exact_gradient_matches_central_differences(seed, vehicle):
    terrain = random_terrain(seed, nx=25, ny=15, uniform=seed != 1)
    p = problems.Problem(terrain, 6, vehicle={"model": "exact", **vehicle})
    assert_gradient(p, np.random.default_rng(seed).uniform(300, 2200, 6))


@pytest.mark.parametrize("terrain, vehicle, h", [
    (random_terrain(1, nx=25, ny=15), {"torque": 45.0}, 1e-3),    # below cruise torque: it slows to a stall
    (rugged_terrain(5), {}, 2e-5),                                 # ~300 m relief: steep, so a smaller step
])
def test_exact_gradient_through_stalls_matches_central_differences(terrain, vehicle, h):
    """Floored samples pass no sensitivity back."""
    p = problems.Problem(terrain, 4, vehicle={"model": "exact", **vehicle})
    y = np.random.default_rng(5).uniform(300, 2200, 4)
    assert p.evaluate(y)["stalled"]
    assert_gradient(p, y, h=h)


@pytest.mark.parametrize("seed, vehicle", [(0, {}), (1, {"p_max": 2500.0, "v_max": 7.0}), (2, {"mu_rr": 0.2})])
def test_slope_limited_gradient_matches_central_differences_off_the_kinks(seed, vehicle):
    p = problems.Problem(random_terrain(seed, nx=25, ny=15), 6, vehicle={"model": "slope-limited", **vehicle})
    assert_gradient(p, np.random.default_rng(seed).uniform(300, 2200, 6))


def test_slope_limited_gradient_at_the_kink_is_the_v_max_branch():
    """H = c y, the level straight line: every interval sits at the kink F_k = P / v_max. Raising or lowering a
    waypoint turns the intervals on one side uphill, so both one-sided derivatives are m g c / P (the other side
    runs downhill at v_max, second order), while the returned gradient, the v_max branch's, is that of the 3D
    length / v_max: 0 at a straight line."""
    c = 0.02
    p = problems.Problem(plane(ay=c), 8, vehicle={"model": "slope-limited"})
    y = p.straight_line()
    value, grad = p.value_and_grad(y)
    np.testing.assert_allclose(grad, 0.0, atol=1e-15)
    one_sided = MASS * G * c / (V0 * (F_ROLL + F_DRAG))
    h = 1e-4
    for e in np.eye(8)[[0, 4, 7]]:
        assert (p.mission_time(y + h * e) - value) / h == pytest.approx(one_sided, rel=1e-4)
        assert (p.mission_time(y - h * e) - value) / h == pytest.approx(one_sided, rel=1e-4)


@pytest.mark.parametrize("seed", [0, 1])
def test_slope_constraint_jacobian_matches_central_differences(seed):
    """Rugged terrain, one waypoint off the map (the clamp holds its height: dh/dy = 0 there)."""
    p = problems.Problem(rugged_terrain(seed), 5, vehicle={"model": "slope-limited"})
    y = np.random.default_rng(seed).uniform(300, 2200, 5)
    y[2] = 2700.0
    jac = p.constraints_jac(y)
    assert jac.shape == (p.n_constraints, 5) == (999, 5)
    fd = central_differences(p.constraints, y, h=1e-4).T
    assert np.max(np.abs(jac - fd)) <= 1e-6 * np.max(np.abs(fd))


def test_slope_rows_follow_the_zone_rows():
    zones = [{"circle": [2500.0, 1000.0, 150.0]}]
    both = problems.Problem(rugged_terrain(2), 4, vehicle={"model": "slope-limited"}, zones=zones)
    zones_only = problems.Problem(rugged_terrain(2), 4, zones=zones)
    slopes_only = problems.Problem(rugged_terrain(2), 4, vehicle={"model": "slope-limited"})
    y = np.array([900.0, 1100.0, 1000.0, 1400.0])
    assert both.n_constraints == zones_only.n_constraints + slopes_only.n_constraints == 5 + 999
    np.testing.assert_array_equal(both.constraints(y), np.r_[zones_only.constraints(y), slopes_only.constraints(y)])
    np.testing.assert_array_equal(both.constraints_jac(y),
                                  np.vstack((zones_only.constraints_jac(y), slopes_only.constraints_jac(y))))
    assert both.max_violation(y) == zones_only.max_violation(y) > 0
    assert not both.feasible(y) and not both.evaluate(y)["feasible"]


# --- command line and configs --------------------------------------------------------------------------------

def test_eval_with_the_exact_model_end_to_end(capsys):
    code, out, _ = run_cli(capsys, "eval", "--problem", "gaussian", "--seed", "0", "--y", "1250,1300,1200",
                           "--vehicle", "model=exact", "--vehicle", "v0=8", "--grad", "--json")
    assert code == 0
    result = json.loads(out)
    p = problems.make("gaussian", n=3, seed=0, vehicle={"model": "exact", "v0": 8})
    y = np.array([1250.0, 1300.0, 1200.0])
    assert result["mission_time"] == pytest.approx(p.mission_time(y), rel=1e-12)
    assert result["gradient"] == pytest.approx(p.value_and_grad(y)[1].tolist(), rel=1e-12)
    assert result["max_slope_deg"] == pytest.approx(p.max_slope_deg(y), rel=1e-12)
    seed_out = run_cli(capsys, "eval", "--problem", "gaussian", "--seed", "0", "--y", "1250,1300,1200", "--json")[1]
    assert json.loads(seed_out)["mission_time"] != result["mission_time"]


def test_solve_with_the_slope_limited_model(capsys):
    code, out, _ = run_cli(capsys, "solve", "--problem", "gaussian", "--seed", "1", "--n", "3", "--solver", "sqp",
                           "--vehicle", "model=slope-limited", "--json")
    result = json.loads(out)
    assert code == 0 and result["feasible"] and result["mission_time"] <= result["straight_time"]


@pytest.mark.parametrize("argv, message", [
    (["--vehicle", "model=warp"], "unknown vehicle model 'warp'"),
    (["--vehicle", "model=exact", "--vehicle", "vmax=3"], "unknown vehicle parameter(s) vmax of model exact"),
    (["--vehicle", "v0"], "--vehicle expects KEY=VALUE"),
    (["--vehicle", "v0=-1"], "v0 must be positive"),
])
def test_bad_vehicle_arguments_exit_2_with_one_line(capsys, argv, message):
    code, out, err = run_cli(capsys, "eval", "--problem", "gaussian", "--y", "1250", *argv)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and message in err


def test_problems_lists_the_vehicle_models_with_defaults_and_units(capsys):
    code, out, _ = run_cli(capsys, "problems")
    assert code == 0
    for line in ("seed (default):", "exact:", "slope-limited:", "    theta_max_deg = 25.0 [deg]", "    v0 = 10.0 [m/s]",
                 "    p_max = None (= 3791.38) [W]", "    torque = None (= 47.3922) [N m]"):
        assert line in out


def test_toml_vehicle_tables_build_the_models():
    text = textwrap.dedent("""\
        n = 3
        m = 200
        solvers = ["sqp"]
        reference = false
        [[problems]]
        source = "gaussian"
        seed = 0
        vehicle = [{model = "exact"}, {model = "slope-limited", theta_max_deg = 20.0}, {torque = 50.0}]
        """)
    grid = grid_lib.expand(config_lib.parse(text))
    models = sorted((p.vehicle.MODEL, p.vehicle.slope_limit_deg) for p in grid.problems.values())
    assert models == [("exact", None), ("seed", None), ("slope-limited", 20.0)]
    with pytest.raises(config_lib.ConfigError, match=r"problems\[0\]\.vehicle.*unknown vehicle model 'warp'"):
        config_lib.parse(text.replace('"exact"', '"warp"'))


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("seed", [0, 3])
def test_speed_profile_integrates_to_the_kernels_mission_time(model, seed):
    """The numpy speeds (problems.speed_profile) against the compiled kernel: the trapezoid on 1/v (seed,
    exact) or the interval sum ds / v (slope-limited) is the mission time, and v at s = 0 is v0."""
    p = problems.make("gaussian", n=6, seed=seed, relief=20.0, vehicle={"model": model})
    y = p.straight_line() + np.random.default_rng(seed).uniform(-300, 300, p.n)
    rows = p._samples(y)
    x = np.linspace(p.start[0], p.goal[0], p.m)
    ds = np.sqrt(np.diff(x) ** 2 + np.diff(rows[0]) ** 2 + np.diff(rows[1]) ** 2)
    v = p.speeds(y)
    if model == "slope-limited":
        assert v.shape == (p.m - 1,) and np.all(v <= V0 * (1 + 1e-12))
        assert np.sum(ds / v) == pytest.approx(p.mission_time(y), rel=1e-11)
    else:
        assert v.shape == (p.m,) and v[0] == pytest.approx(V0, rel=1e-14)
        assert np.sum(ds * (1 / v[:-1] + 1 / v[1:]) / 2) == pytest.approx(p.mission_time(y), rel=1e-11)
        assert v.min() == pytest.approx(max(p.evaluate(y)["min_speed"], V_MIN), rel=1e-11)   # min_speed: unfloored
