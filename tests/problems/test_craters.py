"""The `craters` source: seeded, D^-2 diameters, the simple-crater shape, crossable and rugged, named errors."""
import inspect

import numpy as np
import pytest
from scipy.optimize import minimize

from roverbench import problems
from roverbench.bench.cli.main import main
from roverbench.problems.terrain.craters import crater_field, crater_profile, sample_diameters


def build(**params):
    """A fresh crater terrain (the registry's builder, bypassing the build cache)."""
    return problems.sources()["craters"].build(**params)


def test_defaults_are_the_default_map_and_a_valid_terrain():
    terrain = build()
    assert terrain.z.shape == (201, 101) and terrain.x[1] - terrain.x[0] == pytest.approx(25.0)
    assert (terrain.x1, terrain.y1) == (5000.0, 2500.0)
    assert np.all(np.diff(terrain.x) > 0) and np.all(np.diff(terrain.y) > 0) and np.all(np.isfinite(terrain.z))
    assert build(cell=40.0).z.shape == (126, 63)


def test_same_seed_same_heights_other_seed_other_heights():
    assert build(seed=3).content_hash() == build(seed=3).content_hash() != build(seed=4).content_hash()


@pytest.mark.parametrize("d_max, exponent", [(1e9, 2.0), (500.0, 2.0), (400.0, 3.0)])
def test_diameters_follow_the_truncated_power_law(d_max, exponent):
    """Fraction above D among those above d_min: (D^-b - d_max^-b) / (d_min^-b - d_max^-b), 1/4 at 2 d_min
    untruncated."""
    d_min, count = 100.0, 40_000
    diameters = sample_diameters(np.random.default_rng(0), count, d_min, d_max, exponent)
    assert diameters.min() >= d_min and diameters.max() <= d_max
    for threshold in (1.5 * d_min, 2 * d_min, 3 * d_min):
        expected = (threshold ** -exponent - d_max ** -exponent) / (d_min ** -exponent - d_max ** -exponent)
        tolerance = 4 * np.sqrt(expected * (1 - expected) / count)
        assert np.mean(diameters > threshold) == pytest.approx(expected, abs=tolerance)
    if d_max > 1e8:
        assert np.mean(diameters > 2 * d_min) == pytest.approx(0.25, abs=0.01)


def test_crater_profile_exact_values():
    """D = 100: bowl -20 m at the centre, rim crest +4 m at r = 50, 4 (R/r)^3 outside."""
    r = np.array([0.0, 25.0, 50.0, 100.0, 150.0])
    np.testing.assert_allclose(crater_profile(r, 100.0), [-20.0, -14.0, 4.0, 0.5, 4 / 27], rtol=1e-12)
    assert crater_profile(50.0 - 1e-9, 100.0) == pytest.approx(4.0)
    np.testing.assert_allclose(crater_profile([0.0, 50.0], 100.0, depth_ratio=0.1, rim_ratio=0.02), [-10.0, 2.0])


def test_one_crater_with_known_centre():
    x, y = np.linspace(0, 1000, 101), np.linspace(0, 500, 51)
    z = crater_field(x, y, [(500.0, 250.0)], [200.0])
    assert z.min() == z[50, 25] == pytest.approx(-40.0) and z.max() == pytest.approx(8.0)
    assert z[60, 25] == pytest.approx(8.0) and z[50, 35] == pytest.approx(8.0)


def test_one_crater_field_scales_by_vscale_on_the_base():
    """count=1, d_min=d_max=D: bottom 0.2 D vscale below the base, rim crest 0.04 D vscale above it."""
    terrain = build(seed=1, size_x=2000.0, size_y=1000.0, cell=10.0, count=1, d_min=400.0, d_max=400.0,
                    vscale=0.5, mean=100.0)
    assert terrain.z.min() == pytest.approx(100.0 - 0.2 * 400 * 0.5, abs=0.1)
    assert terrain.z.max() == pytest.approx(100.0 + 0.04 * 400 * 0.5, abs=0.1)
    assert np.all(build(count=0, mean=7.0).z == 7.0)


def test_default_field_is_crossable_and_rugged():
    """Straight lines over seeds 0-9 never stall; L-BFGS-B from nearby starts stops in several basins."""
    made = [problems.make("craters", seed=s, n=6, m=400) for s in range(10)]
    assert not any(p.evaluate(p.straight_line())["stalled"] for p in made)
    p = made[0]
    lo, hi = p.bounds
    rng = np.random.default_rng(0)
    ends = {round(minimize(p.value_and_grad, np.clip(p.straight_line() + rng.normal(0, 300, p.n), lo, hi), jac=True,
                           method="L-BFGS-B", bounds=list(zip(lo, hi))).fun, 1) for _ in range(6)}
    assert len(ends) >= 3


def test_every_parameter_is_registered_and_listed(capsys):
    signature = inspect.signature(problems.sources()["craters"].build)
    params = problems.sources()["craters"].params
    assert list(params) == list(signature.parameters) and None not in params.values()
    assert main(["problems"]) == 0
    out = capsys.readouterr().out
    assert "craters: " in out and all(f"    {key} = {value!r}" in out for key, value in params.items())


@pytest.mark.parametrize("params, message", [
    ({"d_min": 0.0}, "d_min must be a finite number > 0"),
    ({"d_min": 200.0, "d_max": 100.0}, "d_max must be a finite number >= 200"),
    ({"count": -1}, "count must be a non-negative integer"),
    ({"count": 2.5}, "count must be a non-negative integer"),
    ({"vscale": 0.0}, "vscale must be a finite number > 0"),
    ({"vscale": -1.0}, "vscale must be a finite number > 0"),
    ({"sfd_exponent": 0.0}, "sfd_exponent must be a finite number > 0"),
    ({"depth_ratio": -0.1}, "depth_ratio must be a finite number >= 0"),
    ({"rim_ratio": float("nan")}, "rim_ratio must be a finite number >= 0"),
    ({"seed": -1}, "seed must be a non-negative integer"),
    ({"cell": 5000.0}, "need 4 nodes per axis"),
])
def test_bad_parameters_are_one_line_errors(params, message):
    with pytest.raises(problems.ProblemError, match=message) as error:
        problems.make("craters", n=3, **params)
    assert "\n" not in str(error.value)
