"""Native keep-out handling: known optima around circles, inactive zones change nothing, the side each solver
takes, and the must-hold four-circle case through `roverbench solve --zones`."""
import json
import math

import numpy as np
import pytest

from roverbench import problems, solvers
from roverbench.bench.cell.solve import solve_one
from roverbench.bench.cli.main import main
from roverbench.problems.zones.shapes import FEASIBLE_VIOLATION
from support.terrains import one_circle_case
from support.zones import dense_violation

NATIVE = ["sqp", "interior-point", "scp", "COBYLA", "COBYQA", "nlopt:LD_SLSQP", "nlopt:LD_MMA", "nlopt:LD_CCSAQ",
          "nlopt:LN_COBYLA", "nlopt:AUGLAG", "nlopt:AUGLAG_EQ[local=LD_MMA]", "sa"]
GRADIENT_SCHEMES = ["sqp", "scp", "nlopt:LD_SLSQP", "nlopt:LD_MMA", "nlopt:LD_CCSAQ", "nlopt:AUGLAG"]


@pytest.fixture(scope="module")
def circle():
    return one_circle_case()


@pytest.mark.parametrize("name, mode", [("sqp", "native"), ("nlopt:LD_SLSQP", "native"), ("nlopt:LD_LBFGS", "penalty"),
                                        ("nlopt:AUGLAG", "native"), ("nlopt:AUGLAG_EQ", "penalty"),
                                        ("nlopt:AUGLAG_EQ[local=LN_COBYLA]", "native"), ("quasi-newton", "penalty")])
def test_the_mode_follows_the_algorithm(name, mode):
    plugin, _ = solvers.resolve(name)
    assert ("native" if plugin.handles_constraints else "penalty") == mode


@pytest.mark.parametrize("gradient", ["exact", "fd"])
@pytest.mark.parametrize("name", NATIVE)
def test_native_solvers_reach_the_derived_optimum_feasible(circle, name, gradient):
    plugin, _ = solvers.resolve(name)
    if gradient == "fd" and not plugin.uses_gradient:
        pytest.skip("derivative-free: no gradient mode")
    if gradient == "fd" and name == "nlopt:AUGLAG":
        pytest.skip("NLopt fails (code -1) in LD_LBFGS's line search on the differenced augmented Lagrangian")
    problem, y_star, t_star = circle
    out = solve_one(problem, name, seed=0, gradient=gradient)
    assert out.constraint_mode == "native" and out.status in ("converged", "budget"), out.message
    assert out.evaluation["max_violation"] <= FEASIBLE_VIOLATION
    assert out.evaluation["mission_time"] == pytest.approx(t_star, rel=1e-6)
    assert out.y[0] == pytest.approx(y_star, abs=0.05)
    assert out.ncev > 0 and (out.ncgev > 0) == plugin.uses_gradient and "penalty" not in out.message


def test_isres_reaches_the_derived_optimum_more_loosely(circle):
    """GN_ISRES (stochastic, global) ranks feasibility natively but polishes slowly: 1.5e-6 to 2.9e-5 above
    t* at 3000 evaluations (seeds 0-2), so it is held to 1e-4."""
    problem, y_star, t_star = circle
    out = solve_one(problem, "nlopt:GN_ISRES", seed=0, budget=3000)
    assert out.constraint_mode == "native" and out.evaluation["max_violation"] <= FEASIBLE_VIOLATION
    assert out.evaluation["mission_time"] == pytest.approx(t_star, rel=1e-4)


def test_scp_steps_elastically_when_the_linearization_is_infeasible():
    """A circle of 600 m: the first linearization needs a 590 m move, more than the 250 m trust region."""
    problem, y_star, t_star = one_circle_case(r=600.0)
    out = solve_one(problem, "scp")
    assert out.status == "converged" and out.evaluation["max_violation"] <= FEASIBLE_VIOLATION
    assert out.evaluation["mission_time"] == pytest.approx(t_star, rel=1e-9)


@pytest.fixture(scope="module")
def clear_zone():
    """Gaussian seed 8, N = 6, and a circle 350 m clear of the straight line and 600 m of the unconstrained optimum."""
    free = problems.make("gaussian", n=6, seed=8)
    return free, free.with_zones([{"circle": [2500.0, 700.0, 200.0]}])


@pytest.mark.parametrize("name, rel", [*((name, 1e-9) for name in GRADIENT_SCHEMES), ("interior-point", 1e-7)])
def test_a_zone_the_optimum_avoids_changes_nothing(clear_zone, name, rel):
    """The same mission time as without the zone; interior-point's zone run starts from a smaller barrier
    parameter, and its zone-free run stops 6.6e-8 above the optimum (gtol on the barrier problem)."""
    free, zoned = clear_zone
    without, with_zone = solve_one(free, name), solve_one(zoned, name)
    assert zoned.constraints(with_zone.y).max() < -500.0 and zoned.constraints(without.y).max() < -500.0
    assert with_zone.evaluation["mission_time"] == pytest.approx(without.evaluation["mission_time"], rel=rel)


SIDES = [{"circle": [1250.0, 1270.0, 200.0]}, {"circle": [3750.0, 1230.0, 200.0]}]
BELOW_ABOVE, ABOVE_ABOVE = (-1, 1), (1, 1)     # side of each circle's centre, at its x


@pytest.fixture(scope="module")
def two_sides():
    """Flat ground, N = 3 (waypoints at the circles' x), circle A 20 m above the straight line, B 20 m below:
    (problem, the zigzag's derived time, sa's same-side route)."""
    problem = problems.make("gaussian", n=3, m=1001, zones=SIDES, relief=0.0)
    return problem, _zigzag_time(problem), solve_one(problem, "sa", seed=0)


def _zigzag_time(problem):
    """Below A, above B, both segments at each tangent; the case is point-symmetric about (2500, 1250), so
    y2 = 1250 and the drop u to y1 solves 1250 (20 + u) = r hypot(1250, u); four segments of hypot(1250, u)."""
    a, r = 1250.0 ** 2, 200.0
    drop = np.roots([a - r * r, 2 * a * 20.0, a * 20.0 ** 2 - r * r * a]).real.max()
    return 4 * math.hypot(1250.0, drop) / problem.vehicle.v0


def _sides(y):
    return tuple(np.sign(np.array(y)[[0, 2]] - [1270.0, 1230.0]))


@pytest.mark.parametrize("name, sides", [
    *((name, BELOW_ABOVE) for name in ["sqp", "interior-point", "scp", "COBYQA", "nlopt:LD_SLSQP", "nlopt:LD_MMA",
                                       "nlopt:LD_CCSAQ", "nlopt:AUGLAG", "quasi-newton", "active-set", "L-BFGS-B"]),
    *((name, ABOVE_ABOVE) for name in ["COBYLA", "nlopt:LN_COBYLA", "Nelder-Mead"]),
])
def test_each_deterministic_solver_takes_its_side(two_sides, name, sides):
    """From the straight line the gradient schemes pass each circle on its near side (the zigzag); the
    linear-model and simplex methods go over both, sa's route (or its mirror image, as fast)."""
    problem, zigzag, same_side = two_sides
    out = solve_one(problem, name, budget=5000)     # in charged evaluations: penalty rounds pay for c(y) too
    assert out.evaluation["feasible"] and _sides(out.y) == sides, out.message
    expected = zigzag if sides == BELOW_ABOVE else same_side.evaluation["mission_time"]
    assert out.evaluation["mission_time"] == pytest.approx(expected, rel=1e-6)


def test_one_side_for_both_circles_is_the_faster_route(two_sides):
    problem, zigzag, same_side = two_sides
    assert same_side.evaluation["feasible"] and _sides(same_side.y) in ((1, 1), (-1, -1))
    assert same_side.evaluation["mission_time"] < zigzag - 1.9        # 503.330 s against 505.278 s


FOUR = [{"circle": [700.0, 1220.0, 250.0]}, {"circle": [1500.0, 1220.0, 250.0]},
        {"circle": [4050.0, 1220.0, 250.0]}, {"circle": [4650.0, 1220.0, 250.0]}]
FOUR_ARGS = ["--problem", "gaussian", "--seed", "8", "--n", "6"]


@pytest.fixture(scope="module")
def four_circles():
    """Gaussian seed 8, N = 6, four circles of 250 m centred 30 m below the straight line, where the
    unconstrained optimum runs 50-310 m above it."""
    return problems.make("gaussian", n=6, seed=8, zones=FOUR)


BEST_OF = ["sqp", "interior-point", "scp", "sa", "nlopt:LD_SLSQP"]
GLOBAL_CHECK = ["multistart[reference=false]", "dual_annealing"]   # find nothing better (slow test below)


def best_feasible(problem, names):
    runs = [solve_one(problem, name, seed=0) for name in names]
    return min(out.evaluation["mission_time"] for out in runs if out.evaluation["feasible"])


@pytest.fixture(scope="module")
def four_circles_best(four_circles):
    """(The four-circle problem, its best feasible mission time over five solvers, about 549.615 s): the local
    schemes and sa agree to a few 1e-4 s, and the global solvers land in the same basin."""
    return four_circles, best_feasible(four_circles, BEST_OF)


@pytest.mark.slow
def test_the_global_solvers_find_no_better_four_circle_path(four_circles_best):
    problem, best = four_circles_best
    # Same basin, same optimum to 1e-5 relative (5 ms): a different polish may gain a few 1e-4 s, a missed
    # basin would gain seconds.
    assert best_feasible(problem, GLOBAL_CHECK) >= best * (1 - 1e-5)


def test_the_four_circles_cross_the_straight_line_and_the_unconstrained_optimum(four_circles):
    problem = four_circles
    free = problem.with_zones(None)
    local, best = solve_one(free, "sqp"), solve_one(free, "multistart[reference=false]")
    assert local.evaluation["mission_time"] == pytest.approx(best.evaluation["mission_time"], rel=1e-9)
    for y in (problem.straight_line(), local.y):
        assert min(dense_violation(problem, y, [zone]) for zone in FOUR) > 50.0


# sa through the command line repeats the fixture's sa solve (sa on a zone in every run: the derived-optimum test)
@pytest.mark.parametrize("name, within", [("sqp", 1e-3), ("interior-point", 1e-3), ("scp", 1e-3),
                                          pytest.param("sa", 1e-2, marks=pytest.mark.slow)])
def test_solve_with_zones_returns_a_feasible_near_best_path(four_circles_best, tmp_path, capsys, name, within):
    """Feasible by an independent dense distance check, within 0.1 % of the best feasible
    value any solver found (sa: 1 %)."""
    problem, best = four_circles_best
    path = tmp_path / "zones.json"
    path.write_text(json.dumps(FOUR))
    assert main(["solve", *FOUR_ARGS, "--zones", str(path), "--solver", name, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["feasible"] and dense_violation(problem, out["y"], FOUR) <= FEASIBLE_VIOLATION
    assert best <= out["mission_time"] <= best * (1 + within)


def test_slsqp_cut_by_roundoff_before_any_feasible_point_returns_its_last_one_judged_infeasible():
    """suite.toml's gaussian seed 4 with four 150 m circles on the straight line, N = 8: LD_SLSQP stops on
    RoundoffLimited without ever meeting the constraints. Its last point comes back, and the harness judges it (an
    infeasible row with a point, not an error row without one)."""
    circles = [[1119.8885154376605, 1250.0, 150.0], [2319.0398102037097, 1250.0, 150.0],
               [2740.099757949771, 1250.0, 150.0], [4167.9059044607775, 1250.0, 150.0]]
    problem = problems.make("gaussian", n=8, seed=4, zones=[{"circle": c} for c in circles])
    outcome = solve_one(problem, "nlopt:LD_SLSQP", seed=0, budget=24000)
    assert outcome.status == "infeasible"
    assert "no point met the constraints, the last one returned" in outcome.message
    assert outcome.evaluation["max_violation"] > FEASIBLE_VIOLATION
