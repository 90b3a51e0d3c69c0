"""Keep-out zones: exact constraint values and Jacobians, the exact polyline violation, bad input, keys."""
import json

import numpy as np
import pytest
from scipy.optimize import minimize

import roverbench
from roverbench.bench.cli.main import main
from support.terrains import one_circle_case
from support.zones import dense_violation

FLAT = {"relief": 0.0}
SQUARE = [[1000.0, 500.0], [1500.0, 500.0], [1500.0, 1300.0], [1000.0, 1300.0]]
ZONES = [{"circle": [2500.0, 1250.0, 300.0]}, {"polygon": SQUARE},
         {"polygon": [[3500, 1000], [4200, 1100], [3900, 1700]]}]


def test_max_violation_is_the_exact_polyline_intrusion():
    p = roverbench.make("gaussian", n=6, zones=ZONES, **FLAT)
    rng = np.random.default_rng(4)
    for y in [p.straight_line(), *rng.uniform(200.0, 2300.0, (20, 6))]:
        assert p.max_violation(y) == pytest.approx(dense_violation(p, y, ZONES), abs=0.2)
    assert p.max_violation(p.straight_line()) == pytest.approx(300.0)    # through the circle's centre


def test_constraint_jacobian_matches_central_differences():
    p = roverbench.make("gaussian", n=6, zones=ZONES, **FLAT)
    rng = np.random.default_rng(0)
    h = 1e-5
    for y in rng.uniform(300.0, 2200.0, (50, 6)):
        jac = p.constraints_jac(y)
        fd = np.column_stack([(p.constraints(y + h * e) - p.constraints(y - h * e)) / (2 * h) for e in np.eye(6)])
        assert jac.shape == (p.n_constraints, 6) == (7 * 3, 6)
        assert np.abs(jac - fd).max() < 1e-6


def test_one_circle_on_flat_ground_has_the_derived_optimum():
    """The fixed-x polyline around one circle (conftest.one_circle_case derives it) is what SLSQP finds
    with the exact constraint Jacobian."""
    p, y_star, t_star = one_circle_case()
    assert p.max_violation([y_star]) == pytest.approx(0.0, abs=1e-9)
    res = minimize(p.mission_time, [1550.0], method="SLSQP", jac=lambda y: p.value_and_grad(y)[1],
                   constraints={"type": "ineq", "fun": lambda y: -p.constraints(y),
                                "jac": lambda y: -p.constraints_jac(y)},
                   options={"ftol": 1e-12})
    assert res.x[0] == pytest.approx(y_star, abs=1e-4)
    assert p.mission_time(res.x) == pytest.approx(t_star, rel=1e-9)


def test_polygon_constraint_is_the_signed_penetration_depth():
    p = roverbench.make("gaussian", n=1, m=1001, zones=[{"polygon": SQUARE}], **FLAT)
    # waypoint at (2500, y): the first segment runs from (0, 1250) to (2500, y); it crosses x = 1000..1500
    y = 1250.0
    assert p.constraints([y])[0] == pytest.approx(50.0)      # the line y = 1250 is 50 m below the top edge
    assert p.constraints([y])[1] < 0                          # the second segment never comes near
    assert p.evaluate([y])["max_violation"] == pytest.approx(50.0) and not p.evaluate([y])["feasible"]


def test_zones_are_part_of_the_key_and_nothing_changes_without_them():
    plain = roverbench.make("gaussian", n=6, seed=3)
    assert roverbench.make("gaussian", n=6, seed=3, zones=[]).key == plain.key
    zoned = plain.with_zones(ZONES)
    assert zoned.key != plain.key and zoned.with_n(4).zone_specs == zoned.zone_specs
    assert plain.evaluate(plain.straight_line())["max_violation"] == 0.0 and plain.n_constraints == 0
    assert zoned.mission_time(zoned.straight_line()) == plain.mission_time(plain.straight_line())


@pytest.mark.parametrize("zones, message", [
    ([{"circle": [0.0, 1250.0, 50.0]}], "start"),
    ([{"circle": [5000.0, 1250.0, 50.0]}], "goal"),
    ([{"circle": [1, 2]}], "zone 0: circle"),
    ([{"circle": [1, 2, -3]}], "r > 0"),
    ([{"polygon": [[0, 0], [1, 0], [0, 1], [1, 1]]}], "not convex"),
    ([{"polygon": [[0, 0], [1, 1]]}], "3 or more"),
    ([{"square": [1, 2]}], "zone 0"),
    ({"circle": [1, 2, 3]}, "zones must be a list"),
])
def test_bad_zones_are_one_line_errors(zones, message):
    with pytest.raises(roverbench.ProblemError, match=message) as error:
        roverbench.make("gaussian", n=3, zones=zones)
    assert "\n" not in str(error.value)


def test_cli_zones_file(tmp_path, capsys):
    path = tmp_path / "zones.json"
    path.write_text(json.dumps(ZONES))
    code = main(["eval", "--problem", "gaussian", "--param", "relief=0", "--y", "1250,1250,1250", "--zones",
                 str(path), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["max_violation"] == pytest.approx(300.0) and out["feasible"] is False
    path.write_text("[{circle")
    assert main(["eval", "--problem", "gaussian", "--y", "1,2,3", "--zones", str(path)]) == 2
    assert "not JSON" in capsys.readouterr().err
    inside = tmp_path / "inside.json"
    inside.write_text(json.dumps([{"circle": [0.0, 1250.0, 10.0]}]))
    assert main(["eval", "--problem", "gaussian", "--y", "1,2,3", "--zones", str(inside)]) == 2
    assert "start" in capsys.readouterr().err


def test_placed_circles_sit_on_the_unconstrained_optimum(reference_cache_shared):
    from roverbench.problems.reference.compute import reference
    from roverbench.problems.zones.placement import place_circles

    p = roverbench.make("gaussian", n=6, seed=2, size_x=2000.0, size_y=1000.0, smoothing=200.0)
    zones = place_circles(p, 3, 60.0, seed=1, on="optimum")
    path = np.asarray(reference(p).path_xy)
    for zone in zones:
        cx, cy, r = zone["circle"]
        assert np.interp(cx, path[:, 0], path[:, 1]) == pytest.approx(cy)
    assert place_circles(p, 3, 60.0, seed=1, on="optimum") == zones
    with pytest.raises(roverbench.ProblemError, match="'on'"):
        place_circles(p, 3, 60.0, seed=1, on="middle")
