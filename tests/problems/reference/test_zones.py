"""The reference with keep-out zones: cut out of the graph, kept out of the polish, known optima around them."""
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from roverbench import problems
from roverbench.bench import references
from roverbench.bench.cli.main import main
from roverbench.problems.reference.compute import reference, reference_key, reference_seeded_optimum
from roverbench.problems.reference.polyline import resample
from roverbench.problems.reference.zones import FreeZones, separating_planes
from roverbench.problems.zones.shapes import parse_zones

LX, LY, V0 = 2000.0, 1000.0, problems.SeedVehicle().v0
SQUARE = {"polygon": [[900, 300], [1100, 300], [1100, 700], [900, 700]]}
CIRCLE = {"circle": [1000.0, 500.0, 200.0]}


def flat(zones, **kwargs):
    """Flat ground, 2 x 1 km at 25 m cells: every optimum is the shortest plane path around the zones."""
    x, y = np.linspace(0, LX, 81), np.linspace(0, LY, 41)
    return problems.Problem(problems.Terrain(x, y, np.full((81, 41), 150.0)), 6, zones=zones, **kwargs)


def outside_segments(zone, rng, count=400):
    """Random segments near the zone that miss it."""
    a, b = rng.uniform(500, 1500, (count, 2)), rng.uniform(500, 1500, (count, 2))
    a[:, 1] -= 500
    b[:, 1] -= 500
    keep = zone.segments(a, b)[0] < 0
    return a[keep], b[keep]


@pytest.mark.parametrize("spec", [CIRCLE, SQUARE, {"polygon": [[700, 350], [1300, 350], [1000, 800]]}])
def test_separating_planes_hold_both_ends_and_miss_the_zone(spec):
    zone = parse_zones([spec])[0]
    a, b = outside_segments(zone, np.random.default_rng(1))
    n, offset = separating_planes(zone, a, b)
    assert len(a) > 100
    assert np.all(np.einsum("sd,sd->s", n, a) >= offset - 1e-9) and np.all(np.einsum("sd,sd->s", n, b) >= offset - 1e-9)
    angle = np.linspace(0, 2 * np.pi, 720)
    boundary = (zone.centre + zone.r * np.column_stack((np.cos(angle), np.sin(angle))) if "circle" in spec
                else np.vstack([resample(np.vstack((zone.vertices, zone.vertices[:1])), 400)]))
    assert np.all(n @ boundary.T <= offset[:, None] + 1e-9)


def test_offsets_within_the_bounds_keep_every_segment_out():
    zones = FreeZones(parse_zones([CIRCLE, {"polygon": [[300, 600], [600, 600], [450, 900]]}]))
    base = resample(np.array([[0.0, 500.0], [800.0, 260.0], [1200.0, 260.0], [2000.0, 500.0]]), 64)
    normals = np.tile([0.0, 1.0], (63, 1))
    lo, hi = zones.offset_bounds(base, normals)
    assert zones.max_violation(base) == 0.0 and np.all(lo <= 0) and np.all(hi >= 0)
    rng = np.random.default_rng(2)
    for _ in range(50):
        shift = np.clip(rng.normal(0.0, 300.0, 63), lo, hi)
        moved = base.copy()
        moved[1:-1] += shift[:, None] * normals
        assert zones.max_violation(moved) <= 1e-9
    assert np.isfinite(hi).sum() > 20            # the circle above and the triangle bound the upward moves


def test_around_a_circle_is_two_tangents_and_an_arc(reference_cache_shared):
    problem = flat([CIRCLE])
    ref = reference(problem)
    d, r = LX / 2, 200.0
    exact = (2 * math.sqrt(d * d - r * r) + r * (math.pi - 2 * math.acos(r / d))) / V0
    assert exact < ref.t_ref <= exact * (1 + ref.error_estimate) and ref.error_estimate < 2e-4
    assert ref.details["max_violation"] <= 1e-3 and problem.straight_time < exact
    assert np.max(np.abs(ref.path_xy[:, 1] - LY / 2)) == pytest.approx(r, rel=0.01)     # hugs the circle
    assert len(ref.details["basins"]) == 2                                                # above and below
    assert ref.details["basin_spread"] < 1e-4                    # mirror images, equal to the coarse polish


@pytest.mark.parametrize("spec, length", [
    (SQUARE, 2 * math.hypot(900, 200) + 200),                                  # round two corners
    pytest.param({"polygon": [[700, 350], [1300, 350], [1000, 800]]}, 2 * math.hypot(700, 150) + 600,
                 marks=pytest.mark.slow),                                      # the same rule, in CI's slow run
])
def test_around_a_polygon_is_the_taut_string_over_its_corners(spec, length, reference_cache_shared):
    ref = reference(flat([spec]))
    assert ref.t_ref == pytest.approx(length / V0, rel=1e-7)
    assert ref.details["max_violation"] <= 1e-9


def test_zones_key_the_cache_and_the_seeded_optimum_stays_out(reference_cache_shared):
    plain, boxed = flat(None), flat([SQUARE])
    assert len({reference_key(plain), reference_key(boxed), reference_key(flat([CIRCLE]))}) == 3
    assert reference(boxed).t_ref > reference(plain).t_ref
    y, t = reference_seeded_optimum(boxed)
    assert boxed.feasible(y) and reference(boxed).t_ref <= t < 1.01 * reference(boxed).t_ref


def test_reference_command_takes_zones(tmp_path, capsys, reference_cache_shared):
    path = tmp_path / "zones.json"
    path.write_text(json.dumps([CIRCLE]))
    args = ["reference", "--problem", "gaussian", "--param", "relief=0", "--param", "size_x=2000",
            "--param", "size_y=1000", "--zones", str(path), "--n", "3", "--json"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["zones"] == 1 and out["max_violation"] <= 1e-3 and out["t_ref"] > LX / V0


def test_grid_problems_with_zones_get_a_reference_job(reference_cache_in_tmp):
    problem = flat([CIRCLE])
    grid = SimpleNamespace(problems={"p": problem}, cells=[SimpleNamespace(problem_key="p", recipe=("r",))])
    known, jobs = references.plan(grid)
    assert [job.key for job in jobs] == [reference_key(problem)] and not known.t_ref
