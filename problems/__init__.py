"""roverbench problems: terrains, the seed rover, and the exact, fast mission-time objective."""
from roverbench.problems.errors import ProblemError
from roverbench.problems.problem import Problem
from roverbench.problems.terrain.geotiff import SUFFIXES as GEOTIFF_SUFFIXES
from roverbench.problems.terrain.sources import build_terrain, register_source, resolve_params, sources
from roverbench.problems.terrain.surface import Terrain, load_npz
from roverbench.problems.vehicle import SeedVehicle, make_vehicle
from roverbench.problems.zones.shapes import parse_zones

__all__ = ["Problem", "ProblemError", "SeedVehicle", "Terrain", "from_file", "load_npz", "make",
           "make_vehicle", "parse_zones", "register_source", "resolve_params", "sources"]


def make(source, n, *, m=1000, vehicle=None, start_y=None, goal_y=None, zones=None, **params):
    """Pose the problem with n waypoints on a terrain from a registered source (its params as keywords),
    optionally with keep-out zones ([{"circle": [cx, cy, r]}, {"polygon": [[x, y], ...]}])."""
    terrain, full = build_terrain(source, **params)
    return Problem(terrain, n, vehicle=vehicle, m=m, start_y=start_y, goal_y=goal_y, zones=zones,
                   source=source, source_params=full)


def from_file(path, n, *, crop=None, vscale=None, assume_metres=None, **kwargs):
    """Pose the problem on a terrain file: `.npz` (arrays x, y, z) or GeoTIFF `.tif` (read with rasterio;
    crop=(x0, y0, x1, y1) metres from its south-west node, vscale, assume_metres for a file without CRS)."""
    if str(path).lower().endswith(GEOTIFF_SUFFIXES):
        extra = {"crop": ",".join(map(str, crop)) if isinstance(crop, (tuple, list)) else crop,
                 "vscale": vscale, "assume_metres": assume_metres}
        return make("geotiff", n, path=str(path), **{k: v for k, v in extra.items() if v is not None}, **kwargs)
    given = [name for name, v in (("crop", crop), ("vscale", vscale), ("assume_metres", assume_metres)) if v]
    if given:
        raise ProblemError(f"{', '.join(given)} apply to GeoTIFF files, not to {path}")
    return make("file", n, path=str(path), **kwargs)
