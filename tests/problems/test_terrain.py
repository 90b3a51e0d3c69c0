"""The terrain spline matches scipy's bicubic interpolating spline; bad grids are rejected."""
import numpy as np
import pytest
from scipy.interpolate import RectBivariateSpline

from roverbench import problems
from roverbench.problems.kernels.seed import _height
from support.terrains import random_terrain

GRIDS = [
    dict(nx=12, ny=9, uniform=True),
    dict(nx=12, ny=9, uniform=False),
    dict(nx=5, ny=30, uniform=False),
    dict(nx=40, ny=4, uniform=True),
]


@pytest.mark.parametrize("grid", GRIDS)
def test_height_and_gradient_match_rect_bivariate_spline(grid):
    terrain = random_terrain(7, **grid)
    reference = RectBivariateSpline(terrain.x, terrain.y, terrain.z, kx=3, ky=3, s=0)
    rng = np.random.default_rng(0)
    px, py = rng.uniform(0, 5000, 500), rng.uniform(0, 2500, 500)
    np.testing.assert_allclose(terrain.height(px, py), reference.ev(px, py), rtol=1e-9)
    gx, gy = terrain.gradient(px, py)
    np.testing.assert_allclose(gx, reference.ev(px, py, dx=1), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(gy, reference.ev(px, py, dy=1), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("grid", GRIDS)
def test_kernel_pieces_match_rect_bivariate_spline(grid):
    """The per-sample cubic pieces the kernel evaluates give the same H and dH/dy."""
    terrain = random_terrain(11, **grid)
    reference = RectBivariateSpline(terrain.x, terrain.y, terrain.z, kx=3, ky=3, s=0)
    rng = np.random.default_rng(1)
    xs = np.linspace(0, 5000, 300)
    ys = np.concatenate((rng.uniform(0, 2500, 298), [0.0, 2500.0]))
    breaks, coef = terrain.columns_in_y(xs)
    scale = (breaks.size - 2) / (breaks[-1] - breaks[0])
    got = np.array([_height(coef, breaks, scale, k, ys[k]) for k in range(xs.size)])
    np.testing.assert_allclose(got[:, 0], reference.ev(xs, ys), rtol=1e-9)
    np.testing.assert_allclose(got[:, 1], reference.ev(xs, ys, dy=1), rtol=1e-9, atol=1e-12)


def test_heights_are_clamped_to_the_map():
    terrain = random_terrain(2)
    assert terrain.height(2500.0, -100.0) == pytest.approx(terrain.height(2500.0, 0.0))
    assert terrain.height(6000.0, 1000.0) == pytest.approx(terrain.height(5000.0, 1000.0))


GOOD = dict(x=np.linspace(0, 3, 4), y=np.linspace(0, 4, 5), z=np.zeros((4, 5)))


@pytest.mark.parametrize("change, message", [
    (dict(z=np.where(np.eye(4, 5) > 0, np.nan, 0.0)), "NaN or inf"),
    (dict(z=np.full((4, 5), np.inf)), "NaN or inf"),
    (dict(x=np.array([0.0, 2.0, 1.0, 3.0])), "strictly increasing"),
    (dict(y=np.array([0.0, 1.0, 1.0, 2.0, 3.0])), "strictly increasing"),
    (dict(x=np.linspace(0, 2, 3), z=np.zeros((3, 5))), "at least 4"),
    (dict(z=np.zeros((5, 4))), "expected (len(x), len(y))"),
    (dict(x=np.zeros((2, 2))), "1-D"),
    (dict(y=np.array([0.0, 1.0, np.nan, 3.0, 4.0])), "NaN or inf"),
    (dict(z=np.zeros((4, 5)) + 1j), "real numbers"),
    (dict(x=np.array(["a", "b", "c", "d"])), "real numbers"),
])
def test_bad_grids_raise_a_problem_error(change, message):
    with pytest.raises(problems.ProblemError, match=message.replace("(", r"\(").replace(")", r"\)")):
        problems.Terrain(**{**GOOD, **change})


def test_problem_error_is_a_value_error():
    assert issubclass(problems.ProblemError, ValueError)


def test_npz_with_a_pickle_is_rejected(tmp_path):
    path = tmp_path / "pickled.npz"
    np.savez(path, x=GOOD["x"], y=GOOD["y"], z=np.array([{"a": 1}], dtype=object))
    with pytest.raises(problems.ProblemError, match="not a plain npz"):
        problems.load_npz(path)


def test_gradient_is_zero_across_the_edge_off_the_map():
    terrain = random_terrain(5)
    gx, gy = terrain.gradient(np.array([2500.0, 6000.0]), np.array([-10.0, 1000.0]))
    assert gy[0] == 0.0 and gx[0] != 0.0 and gx[1] == 0.0 and gy[1] != 0.0


def test_truncated_and_non_npz_files_are_named(tmp_path):
    good = tmp_path / "good.npz"
    np.savez(good, **GOOD)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[:100])
    with pytest.raises(problems.ProblemError, match="cannot be read"):
        problems.load_npz(truncated)
    plain = tmp_path / "plain.npz"
    with open(plain, "wb") as handle:
        np.save(handle, np.zeros(3))
    with pytest.raises(problems.ProblemError, match="not an npz archive"):
        problems.load_npz(plain)


def test_npz_missing_arrays_and_missing_file(tmp_path):
    path = tmp_path / "partial.npz"
    np.savez(path, x=GOOD["x"], y=GOOD["y"])
    with pytest.raises(problems.ProblemError, match="lacks array"):
        problems.load_npz(path)
    with pytest.raises(problems.ProblemError, match="not found"):
        problems.load_npz(tmp_path / "absent.npz")
