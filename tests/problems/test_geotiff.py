"""GeoTIFF DEMs: projected and geographic CRS, rows flipped northward, nodata, crop, no CRS; the same grid
as an npz gives the same problem to 1e-9."""
import math

import numpy as np
import pytest

import roverbench
from roverbench.bench.cli.main import main

rasterio = pytest.importorskip("rasterio")

ROWS, COLS, CELL = 30, 50, 25.0


def heights(seed=0):
    """Rows north to south as a GeoTIFF stores them; heights rise northward by 0.1 m per row."""
    rng = np.random.default_rng(seed)
    north_up = 150.0 + rng.normal(0.0, 2.0, (ROWS, COLS))
    return north_up + 0.1 * np.arange(ROWS)[::-1, None]


def write(path, z, crs="EPSG:32633", step=CELL, west=500000.0, north=4000000.0, nodata=None):
    transform = rasterio.Affine(step, 0.0, west, 0.0, -step, north)
    with rasterio.open(path, "w", driver="GTiff", height=z.shape[0], width=z.shape[1], count=1, dtype="float64",
                       crs=crs, transform=transform, nodata=nodata) as dataset:
        dataset.write(z, 1)
    return path


def npz_twin(tmp_path, z, dx, dy):
    """The same grid written independently as npz: x east, y north, z[i, j] = H(x[i], y[j])."""
    path = tmp_path / "twin.npz"
    np.savez(path, x=np.arange(z.shape[1]) * dx, y=np.arange(z.shape[0]) * dy, z=z[::-1, :].T)
    return path


def same_problem(a, b):
    assert np.allclose(a.terrain.x, b.terrain.x, rtol=0, atol=1e-9) and np.allclose(a.terrain.y, b.terrain.y, atol=1e-9)
    assert np.array_equal(a.terrain.z, b.terrain.z)
    for y in (a.straight_line(), a.straight_line() + np.array([40.0, -60.0, 80.0, -20.0])):
        assert a.mission_time(y) == pytest.approx(b.mission_time(y), rel=1e-9)


def test_projected_crs_in_metres_matches_its_npz_twin(tmp_path):
    z = heights()
    tif = roverbench.from_file(write(tmp_path / "utm.tif", z), n=4)
    same_problem(tif, roverbench.from_file(npz_twin(tmp_path, z, CELL, CELL), n=4))
    assert tif.terrain.z[0, -1] > tif.terrain.z[0, 0]        # y grows northward: the north rows are higher


def test_geographic_crs_becomes_local_metres_at_the_centre_latitude(tmp_path):
    z, step, north = heights(1), 1.0 / 3600.0, 36.6            # 1 arc-second cells
    tif = roverbench.from_file(write(tmp_path / "geo.tif", z, crs="EPSG:4326", step=step, west=-84.0, north=north), n=4)
    centre = north - step * ROWS / 2
    dy = step * 111_320.0
    same_problem(tif, roverbench.from_file(npz_twin(tmp_path, z, dy * math.cos(math.radians(centre)), dy), n=4))


def test_nodata_inside_the_window_is_an_error_and_a_crop_avoids_it(tmp_path):
    z = heights(2)
    z[0, 0] = -9999.0                                           # the north-west corner
    path = write(tmp_path / "hole.tif", z, nodata=-9999.0)
    with pytest.raises(roverbench.ProblemError, match="1 nodata cell"):
        roverbench.from_file(path, n=4)
    cropped = roverbench.from_file(path, n=4, crop=(0.0, 0.0, 1000.0, 600.0), vscale=2.0)
    assert cropped.terrain.x[-1] == 1000.0 and cropped.terrain.y[-1] == 600.0
    assert cropped.terrain.z[0, 0] == pytest.approx(2.0 * z[-1, 0])     # south-west node, heights x vscale


def test_a_file_without_crs_needs_assume_metres(tmp_path):
    path = write(tmp_path / "bare.tif", heights(3), crs=None)
    with pytest.raises(roverbench.ProblemError, match="no CRS"):
        roverbench.from_file(path, n=4)
    assert roverbench.from_file(path, n=4, assume_metres=True).terrain.x[1] == CELL
    with pytest.raises(roverbench.ProblemError, match="apply to GeoTIFF"):
        roverbench.from_file(tmp_path / "x.npz", n=4, crop=(0, 0, 1, 1))


def test_cli_reads_a_geotiff_terrain(tmp_path, capsys):
    path = write(tmp_path / "utm.tif", heights())
    assert main(["eval", "--terrain", str(path), "--y", "300,300,300", "--param", "crop=0,0,1000,700", "--json"]) == 0
    assert '"mission_time"' in capsys.readouterr().out
    bare = write(tmp_path / "bare.tif", heights(), crs=None)
    assert main(["eval", "--terrain", str(bare), "--y", "300,300,300"]) == 2
    assert "no CRS" in capsys.readouterr().err
    assert main(["eval", "--terrain", str(bare), "--assume-metres", "--y", "300,300,300"]) == 0
