"""Terrain sources: a registry of named builders (seeded random maps, crater fields, files, a real DEM)."""
import functools
import importlib.metadata
import inspect
import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from roverbench.problems import memory
from roverbench.problems.errors import ProblemError
from roverbench.problems.terrain.craters import crater_field, sample_diameters
from roverbench.problems.terrain.geotiff import METRES_PER_DEGREE, load_geotiff, parse_crop
from roverbench.problems.terrain.surface import Terrain, load_npz


@dataclass(frozen=True)
class Source:
    """A named terrain builder and its parameters with their defaults."""

    name: str
    build: object
    params: dict
    doc: str


_SOURCES = {}
ENTRY_POINT_GROUP = "roverbench.sources"    # installed packages' sources: NAME = module:builder


def register_source(name, build, doc=None):
    """Register `build(**params) -> Terrain` (any callable); its keyword defaults are the source's parameters,
    the first line of `doc` (or of its docstring, if any) its description."""
    try:
        signature = inspect.signature(build)
    except (TypeError, ValueError):
        raise ProblemError(f"terrain source {name!r}: {build!r} is not a callable with a signature") from None
    params = {p.name: (None if p.default is inspect.Parameter.empty else p.default)
              for p in signature.parameters.values()
              if p.kind not in (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)}
    text = doc or inspect.getdoc(build) or ""
    _SOURCES[name] = Source(name, build, params, next(iter(text.splitlines()), ""))
    return build


@functools.cache
def _entry_point_sources():
    """Register the sources installed packages declare (group roverbench.sources), once per process, so that
    workers know them too; a broken entry point is skipped with a warning."""
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        try:
            register_source(ep.name, ep.load())
        except Exception as exc:  # any import-time failure of a third-party package
            warnings.warn(f"roverbench: skipped terrain source {ep.name} ({ep.value}): {type(exc).__name__}: "
                          f"{exc}", stacklevel=2)


def sources():
    """Every registered source by name (installed packages' entry points included)."""
    _entry_point_sources()
    return dict(_SOURCES)


def resolve_params(name, params):
    """The source and its full parameter dict (defaults filled); unknown names raise."""
    if name not in _SOURCES:
        _entry_point_sources()
    if name not in _SOURCES:
        raise ProblemError(f"unknown terrain source {name!r}; known: {', '.join(sorted(_SOURCES))}")
    source = _SOURCES[name]
    unknown = sorted(set(params) - set(source.params))
    if unknown:
        raise ProblemError(f"unknown parameter(s) {', '.join(unknown)} for terrain source {name!r}; "
                           f"known: {', '.join(source.params)}")
    return source, {**source.params, **params}


def build_terrain(name, **params):
    """Build a terrain from a registered source; returns (terrain, full params)."""
    source, full = resolve_params(name, params)
    missing = [k for k, v in full.items() if v is None]
    if missing:
        raise ProblemError(f"terrain source {name!r} needs parameter(s) {', '.join(missing)}")
    for key, value in full.items():
        if not isinstance(value, (bool, int, float, str, np.integer, np.floating)):
            raise ProblemError(f"terrain parameter {key} must be a number or a string, got {value!r}")
    if name in ("file", "geotiff"):        # a file can change between calls: never cached
        return source.build(**full), full
    return _cached_build(name, tuple(sorted(full.items()))), full


@lru_cache(maxsize=32)
def _cached_build(name, items):
    return _SOURCES[name].build(**dict(items))


def _number(name, value, minimum=-np.inf, strict=False):
    """A finite real parameter above minimum (strictly if strict), or a ProblemError naming it."""
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool) \
        and np.isfinite(value) and (value > minimum if strict else value >= minimum)
    if not ok:
        bound = "" if minimum == -np.inf else f" {'>' if strict else '>='} {minimum:g}"
        raise ProblemError(f"terrain parameter {name} must be a finite number{bound}, got {value!r}")
    return float(value)


def _positive(name, value):
    return _number(name, value, 0.0, strict=True)


def _non_negative_integer(name, value):
    """An integer parameter >= 0, or a ProblemError naming it."""
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 0:
        raise ProblemError(f"terrain parameter {name} must be a non-negative integer, got {value!r}")
    return int(value)


def _grid(size_x, size_y, cell):
    """The axes of a size_x by size_y map [m] with nodes every cell metres (at least 4 per axis)."""
    size_x, size_y, cell = _positive("size_x", size_x), _positive("size_y", size_y), _positive("cell", cell)
    nx, ny = round(size_x / cell) + 1, round(size_y / cell) + 1
    if min(nx, ny) < 4:
        raise ProblemError(f"terrain cell {cell} m is too coarse for a {size_x} x {size_y} m map "
                           "(need 4 nodes per axis)")
    memory.require(nx * ny * memory.TERRAIN_BYTES_PER_NODE, f"a {size_x:g} x {size_y:g} m map at {cell:g} m cells "
                   f"({nx:,} x {ny:,} nodes)", "use a coarser cell or a smaller map")
    return np.linspace(0.0, size_x, nx), np.linspace(0.0, size_y, ny)


def gaussian(seed=0, size_x=5000.0, size_y=2500.0, cell=25.0, smoothing=400.0, mean=150.0, relief=5.0):
    """Seeded white noise smoothed by a Gaussian kernel, scaled to a mean and a standard deviation [m]."""
    seed = _non_negative_integer("seed", seed)
    x, y = _grid(size_x, size_y, cell)
    smoothing, relief = _number("smoothing", smoothing, 0.0), _number("relief", relief, 0.0)
    mean = _number("mean", mean)
    noise = np.random.default_rng(seed).standard_normal((x.size, y.size))
    from scipy.ndimage import gaussian_filter  # 0.5 s to import: a rerun that builds no terrain skips it

    field = gaussian_filter(noise, sigma=(smoothing / (x[1] - x[0]), smoothing / (y[1] - y[0])))
    spread = field.std()
    shape = (field - field.mean()) / spread if relief > 0 and spread > 0 else np.zeros_like(field)
    return Terrain(x, y, mean + relief * shape)


def craters(seed=0, size_x=5000.0, size_y=2500.0, cell=25.0, count=200, d_min=100.0, d_max=500.0,
            sfd_exponent=2.0, depth_ratio=0.2, rim_ratio=0.04, vscale=0.2, mean=150.0, relief=0.0,
            smoothing=400.0):
    """Seeded Mars-like crater field: power-law diameters, bowl and rim, heights x vscale, on a base [m].

    seed: numpy.random.default_rng seed of the diameters and centres (and of the background's noise);
    size_x, size_y, cell: the map and its grid [m], as in gaussian; count: number of craters, centres
    uniform over the map (craters may overlap its edges); d_min, d_max: diameter range [m], cumulative
    N(>D) proportional to D^-sfd_exponent; depth_ratio, rim_ratio: bowl depth and rim-crest height per
    diameter (simple craters: 0.2 and 0.04); vscale: multiplies every crater height; mean, relief,
    smoothing: the pre-crater surface, the gaussian source with these parameters (relief 0: flat at mean).
    """
    count, d_min = _non_negative_integer("count", count), _positive("d_min", d_min)
    d_max = _number("d_max", d_max, d_min)
    exponent, vscale = _positive("sfd_exponent", sfd_exponent), _positive("vscale", vscale)
    depth_ratio, rim_ratio = _number("depth_ratio", depth_ratio, 0.0), _number("rim_ratio", rim_ratio, 0.0)
    base = gaussian(seed, size_x, size_y, cell, smoothing, mean, relief)
    rng = np.random.default_rng(seed)
    diameters = sample_diameters(rng, count, d_min, d_max, exponent)
    centres = rng.uniform((base.x0, base.y0), (base.x1, base.y1), size=(count, 2))
    field = crater_field(base.x, base.y, centres, diameters, depth_ratio, rim_ratio)
    return Terrain(base.x, base.y, base.z + vscale * field)


def file(path=None):
    """A `.npz` file with arrays x, y, z (z[i, j] = H(x[i], y[j]), metres)."""
    return load_npz(path)


def geotiff(path=None, crop="", vscale=1.0, assume_metres=False):
    """A GeoTIFF DEM (band 1) with rasterio: crop "x0,y0,x1,y1" m from its south-west node, heights x vscale.

    A projected CRS is taken in metres, a geographic one converted at the centre latitude; a file without a
    CRS is refused unless assume_metres. Nodata inside the window is an error.
    """
    parse_crop(crop)
    return load_geotiff(path, crop=crop, vscale=_positive("vscale", vscale), assume_metres=bool(assume_metres))


JACKSBORO_LAT = 36.5896   # mid-latitude of the DEM [deg], for the longitude spacing


def jacksboro(x_offset=8000.0, y_offset=8000.0, size_x=10000.0, size_y=5000.0, vscale=0.02):
    """matplotlib's Jacksboro fault DEM (3 arc-second, Tennessee), cropped, heights scaled by vscale.

    Axes in metres east/north of the DEM's south-west corner (~74.5 m x 92.7 m cells); the crop is
    the window [x_offset, x_offset+size_x] x [y_offset, y_offset+size_y]. The real relief (~800 m)
    stalls the seed rover (it climbs at most v0^2/g = 27 m), so heights are multiplied by vscale.
    """
    from matplotlib import cbook

    x_offset, y_offset = _number("x_offset", x_offset, 0.0), _number("y_offset", y_offset, 0.0)
    size_x, size_y, vscale = _positive("size_x", size_x), _positive("size_y", size_y), _positive("vscale", vscale)
    with cbook.get_sample_data("jacksboro_fault_dem.npz") as dem:
        elevation = dem["elevation"].astype(float)        # rows north to south, columns west to east
        step_deg = float(dem["dy"])
    z_full = elevation[::-1, :].T                          # z[i, j]: i east, j north
    dy = step_deg * METRES_PER_DEGREE
    dx = dy * np.cos(np.radians(JACKSBORO_LAT))
    x_all, y_all = np.arange(z_full.shape[0]) * dx, np.arange(z_full.shape[1]) * dy
    ix = (x_all >= x_offset - 1e-9) & (x_all <= x_offset + size_x + 1e-9)
    iy = (y_all >= y_offset - 1e-9) & (y_all <= y_offset + size_y + 1e-9)
    if ix.sum() < 4 or iy.sum() < 4:
        raise ProblemError(f"jacksboro crop x=[{x_offset}, {x_offset + size_x}] y=[{y_offset}, {y_offset + size_y}] "
                           f"leaves fewer than 4 nodes per axis (DEM is {x_all[-1]:.0f} x {y_all[-1]:.0f} m)")
    x, y = x_all[ix] - x_all[ix][0], y_all[iy] - y_all[iy][0]
    return Terrain(x, y, vscale * z_full[np.ix_(ix, iy)])


register_source("gaussian", gaussian)
register_source("file", file)
register_source("jacksboro", jacksboro)
register_source("geotiff", geotiff)
register_source("craters", craters)
