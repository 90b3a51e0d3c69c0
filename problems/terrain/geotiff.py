"""GeoTIFF DEMs (HiRISE/CTX DTMs, USGS, Copernicus) as terrains, read with rasterio.

A projected CRS is used in its own linear unit converted to metres; a geographic CRS (degrees) is
converted to local metres at the window's centre latitude (METRES_PER_DEGREE of latitude, times the
cosine of the centre latitude for longitude). Rows are flipped so y grows northward. Axes are metres
east and north of the window's south-west node, which is (0, 0). Heights are in the file's unit x vscale.
"""
import math

import numpy as np

from roverbench.problems.errors import ProblemError
from roverbench.problems.terrain.surface import Terrain

METRES_PER_DEGREE = 111_320.0     # of latitude; a degree of longitude is this x cos(latitude)
SUFFIXES = (".tif", ".tiff")


def parse_crop(crop):
    """(x0, y0, x1, y1) from a tuple or an "x0,y0,x1,y1" string (metres from the DEM's south-west node);
    None for no crop."""
    if crop is None or crop == "":
        return None
    try:
        values = [float(v) for v in (crop.split(",") if isinstance(crop, str) else crop)]
    except (TypeError, ValueError):
        raise ProblemError(f"crop must be x0,y0,x1,y1 in metres, got {crop!r}") from None
    if len(values) != 4 or not all(map(math.isfinite, values)) or values[2] <= values[0] or values[3] <= values[1]:
        raise ProblemError(f"crop must be x0,y0,x1,y1 with x1 > x0 and y1 > y0, got {crop!r}")
    return tuple(values)


def load_geotiff(path, crop=None, vscale=1.0, assume_metres=False):
    """The Terrain of band 1 of a GeoTIFF, optionally cropped; nodata inside the window is an error."""
    try:
        import rasterio
    except ImportError:
        raise ProblemError("reading GeoTIFF needs rasterio: pip install 'roverbench[geotiff]'") from None
    try:
        with rasterio.open(path) as dataset:
            heights = dataset.read(1).astype(float)
            nodata, transform, crs = dataset.nodata, dataset.transform, dataset.crs
    except rasterio.errors.RasterioIOError as exc:
        raise ProblemError(f"terrain file {path} cannot be read as GeoTIFF ({exc})") from None
    if transform.b != 0 or transform.d != 0:
        raise ProblemError(f"terrain file {path} is rotated or sheared; only north-up rasters are supported")
    if nodata is not None:
        heights[heights == nodata] = np.nan
    if transform.e < 0:                      # rows run north to south: flip so y grows northward
        heights = heights[::-1, :]
    z = heights.T                            # z[i, j]: i east (columns), j north (rows)
    rows, cols = heights.shape
    lat_centre = transform.f + transform.e * rows / 2
    dx, dy = _cell_metres(path, crs, abs(transform.a), abs(transform.e), lat_centre, assume_metres)
    x, y = np.arange(cols) * dx, np.arange(rows) * dy
    window = parse_crop(crop)
    if window is not None:
        ix = (x >= window[0] - 1e-9) & (x <= window[2] + 1e-9)
        iy = (y >= window[1] - 1e-9) & (y <= window[3] + 1e-9)
        if ix.sum() < 4 or iy.sum() < 4:
            raise ProblemError(f"crop {crop} of {path} leaves fewer than 4 nodes per axis "
                               f"(the DEM is {x[-1]:.0f} x {y[-1]:.0f} m)")
        x, y, z = x[ix] - x[ix][0], y[iy] - y[iy][0], z[np.ix_(ix, iy)]
    bad = ~np.isfinite(z)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise ProblemError(f"terrain file {path}: {int(bad.sum())} nodata cell(s) inside the window, first at "
                           f"x = {x[i]:.0f} m, y = {y[j]:.0f} m (crop them out with crop=x0,y0,x1,y1)")
    return Terrain(x, y, vscale * z)


def _cell_metres(path, crs, step_x, step_y, lat_centre, assume_metres):
    """(dx, dy) of a cell in metres."""
    if crs is None:
        if not assume_metres:
            raise ProblemError(f"terrain file {path} has no CRS; pass assume_metres (--assume-metres) if its "
                               f"cells are in metres")
        return step_x, step_y
    if crs.is_geographic:
        return step_x * METRES_PER_DEGREE * math.cos(math.radians(lat_centre)), step_y * METRES_PER_DEGREE
    unit, factor = crs.linear_units_factor
    if not factor or factor <= 0:
        raise ProblemError(f"terrain file {path}: unknown linear unit {unit!r} of its CRS")
    return step_x * factor, step_y * factor
