"""OMPL's planners on the free formulation: analytic optima reached, the harness's reading decides, the public
conformance suite passes, and a missing ompl is one line naming the extra."""
import math
import sys

import numpy as np
import pytest

from roverbench import problems, solvers
from roverbench.bench.cell.segments import CountedSegments
from roverbench.bench.cell.solve import solve_one
from roverbench.bench.cli.main import main
from roverbench.problems import free
from roverbench.testing import run_checks
from support.terrains import across_closed_form, plane_across, plane_along

# (planner, budget): RRT* and its informed variant need more samples than BIT* and PRM* for 1 % on the tilted plane
PLANNERS = [("rrtstar", 10_000), ("informed-rrtstar", 10_000), ("bitstar", 1_000), ("prmstar", 1_000)]


@pytest.fixture
def ompl():
    return pytest.importorskip("ompl")


def own_path(problem, name, budget, seed=1):
    """The planner's own returned path, read by the free formulation (without the harness's straight fallback)."""
    plugin, options = solvers.resolve(name)
    objective = CountedSegments(problem, budget)
    objective.start()
    result = plugin.solve(objective, options, seed)
    return free.evaluate(problem, result.y), objective


@pytest.mark.parametrize("name, budget", PLANNERS)
def test_on_flat_ground_a_planner_is_within_one_percent_of_the_straight_line(ompl, name, budget):
    p = problems.make("gaussian", n=6, m=200, relief=0.0)
    evaluation, objective = own_path(p, name, budget)
    assert evaluation["feasible"] and objective.charged <= budget
    assert 5000.0 / 10.0 * (1 - 1e-9) <= evaluation["mission_time"] <= 1.01 * 5000.0 / 10.0


@pytest.mark.parametrize("name, budget", PLANNERS)
def test_across_a_tilted_plane_a_planner_is_within_one_percent_of_the_closed_form(ompl, name, budget):
    t_star, _ = across_closed_form(0.01)       # 447.0 s against the straight line's 500 s
    out = solve_one(problems.Problem(plane_across(0.01), 6, m=200), name, seed=1, budget=budget, formulation="free")
    assert out.status in ("budget", "converged") and "straight segment returned" not in out.message
    assert t_star * (1 - 1e-4) <= out.evaluation["mission_time"] <= 1.01 * t_star
    assert out.trace[0].best == pytest.approx(500.0, rel=1e-9) and out.trace[-1].best == pytest.approx(
        out.evaluation["mission_time"], rel=1e-9)
    assert all(np.diff([point.best for point in out.trace]) < 0)


def sampled(path, spacing):
    """The path's points with each segment cut into equal pieces no longer than `spacing`."""
    pieces = [np.linspace(a, b, max(1, math.ceil(math.dist(a, b) / spacing)) + 1)[:-1]
              for a, b in zip(path[:-1], path[1:])]
    return np.vstack(pieces + [path[-1:]])


@pytest.mark.slow
@pytest.mark.parametrize("name, budget", PLANNERS)
def test_up_a_plane_too_steep_for_the_straight_line_a_planner_zigzags_within_the_slope_limit(ompl, name, budget):
    grade, limit = 0.6, 25.0        # 31 deg up the straight line, past the slope-limited rover's 25
    p = problems.Problem(plane_along(grade), 6, m=200, vehicle={"model": "slope-limited", "theta_max_deg": limit})
    out = solve_one(p, name, seed=1, budget=budget, formulation="free")
    assert out.charged <= budget
    if "straight segment returned" in out.message:      # no path found: said so, not passed off as feasible
        assert out.status == "infeasible" and not out.evaluation["feasible"]
        return
    assert out.status in ("budget", "converged") and out.evaluation["feasible"]
    samples = sampled(np.reshape(out.y, (-1, 2)), 5000 / 199)
    rise = np.diff(150 + grade * samples[:, 0])       # the plane's own heights, not the spline's
    assert np.degrees(np.arctan(np.max(np.abs(rise) / np.hypot(*np.diff(samples, axis=0).T)))) <= limit + 1e-3
    # A segment climbing at most tan(limit) covers at most tan(limit) / grade of its length along x, so a path
    # is at least 5000 grade / tan(limit) long, and no interval is faster than v_max (10 m/s): 643.4 s, past
    # the problem's admissible bound, distance over the speed bound (500 s).
    bound = 5000 * grade / math.tan(math.radians(limit + 1e-3)) / 10.0
    assert out.evaluation["mission_time"] >= bound > 5000 / 10.0


@pytest.mark.slow       # 1.1 s for the first planner (the crater map and its slope-limited kernels), 0.1 s after
@pytest.mark.parametrize("name", [name for name, _ in PLANNERS])
def test_on_a_steep_slope_limited_crater_map_a_planner_ends_within_its_budget(ompl, name):
    p = problems.make("craters", n=6, m=200, seed=0, vscale=1.0, vehicle={"model": "slope-limited"})
    out = solve_one(p, name, seed=1, budget=30, formulation="free")
    assert 0 < out.charged <= 30 and out.status in ("budget", "infeasible")
    assert out.evaluation["feasible"] == (out.status == "budget")      # the straight segment is 47.7 deg steep


def test_a_planner_keeps_out_of_zones(ompl):
    p = problems.make("gaussian", n=6, m=200, seed=0, zones=[{"circle": [2500.0, 1250.0, 400.0]}])
    out = solve_one(p, "rrtstar", seed=2, budget=3000, formulation="free")
    assert out.status == "budget" and out.evaluation["feasible"] and out.evaluation["max_violation"] <= 1e-3
    assert "straight segment" not in out.message       # the straight one crosses the circle


def test_a_planner_path_slower_than_the_straight_segment_gives_way_to_it(ompl):
    out = solve_one(problems.make("gaussian", n=3, m=200, relief=0.0), "rrtstar", seed=1, budget=30,
                    formulation="free")
    assert "straight segment returned" in out.message
    assert np.allclose(np.reshape(out.y, (-1, 2)), [[0.0, 1250.0], [5000.0, 1250.0]])
    assert out.evaluation["mission_time"] == pytest.approx(500.0, rel=1e-12)


def test_a_planner_answers_the_free_formulation_only(ompl):
    with pytest.raises(solvers.SolverError, match="free formulation only"):
        solve_one(problems.make("gaussian", n=3, m=200), "rrtstar")


@pytest.mark.parametrize("name", [pytest.param("rrtstar"), pytest.param("informed-rrtstar"),
                                  pytest.param("bitstar", marks=pytest.mark.slow),
                                  pytest.param("prmstar", marks=pytest.mark.slow)])
def test_a_planner_passes_the_public_conformance_suite(ompl, name):
    failed = [f"{r.name}: {r.detail}" for r in run_checks(name) if not r.passed]
    assert not failed, failed


def test_a_waypoint_solver_answers_the_free_formulation_through_its_polyline():
    p = problems.make("gaussian", n=3, m=200, relief=0.0)
    out = solve_one(p, "sqp", budget=300, formulation="free")
    path = np.reshape(out.y, (-1, 2))
    assert path.shape == (5, 2) and np.allclose(path[1:-1, 0], p.x_nodes)
    length = np.hypot(*np.diff(path, axis=0).T).sum()
    assert out.evaluation["mission_time"] == pytest.approx(length / 10.0, rel=1e-12)


def test_without_ompl_a_planner_is_one_line_naming_the_extra(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ompl", None)          # import ompl now raises ImportError
    out = solve_one(problems.make("gaussian", n=3, m=200), "rrtstar", formulation="free")
    assert out.status == "error" and out.raised is ImportError
    assert out.message == "ImportError: the planners need ompl: pip install 'roverbench[planners]'"
    assert main(["check-plugin", "rrtstar"]) == 2
    err = capsys.readouterr().err
    assert err == ("roverbench: error: rrtstar: ImportError: the planners need ompl: "
                   "pip install 'roverbench[planners]'\n")
