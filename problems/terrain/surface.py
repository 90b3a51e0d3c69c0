"""A height grid and its bicubic interpolating spline H(x, y) (the spec's terrain)."""
import functools
import hashlib
import zipfile

import numpy as np

from roverbench.problems.errors import ProblemError

MIN_NODES = 4


def _real_array(name, values):
    """values as a float array; complex, text, dates and objects are refused by name."""
    values = np.asarray(values)
    real = np.issubdtype(values.dtype, np.floating) or np.issubdtype(values.dtype, np.integer)
    if values.dtype == bool or not real:
        raise ProblemError(f"terrain {name} must hold real numbers, got dtype {values.dtype}")
    return values.astype(float)


def _check_axis(name, axis):
    axis = _real_array(f"axis {name}", axis)
    if axis.ndim != 1:
        raise ProblemError(f"terrain axis {name} must be 1-D, got shape {axis.shape}")
    if axis.size < MIN_NODES:
        raise ProblemError(f"terrain axis {name} needs at least {MIN_NODES} nodes, got {axis.size}")
    if not np.all(np.isfinite(axis)):
        raise ProblemError(f"terrain axis {name} contains NaN or inf")
    if not np.all(np.diff(axis) > 0):
        raise ProblemError(f"terrain axis {name} must be strictly increasing")
    return axis


class Terrain:
    """Heights z[i, j] = H(x[i], y[j]) on a rectilinear grid, interpolated by the bicubic spline."""

    def __init__(self, x, y, z):
        self.x = _check_axis("x", x)
        self.y = _check_axis("y", y)
        z = _real_array("z", z)
        if z.shape != (self.x.size, self.y.size):
            raise ProblemError(f"terrain z has shape {z.shape}, expected (len(x), len(y)) = "
                               f"{(self.x.size, self.y.size)}")
        if not np.all(np.isfinite(z)):
            raise ProblemError("terrain z contains NaN or inf")
        self.z = z
        self.x0, self.x1 = float(self.x[0]), float(self.x[-1])
        self.y0, self.y1 = float(self.y[0]), float(self.y[-1])
        self._sample_columns = {}

    @functools.cached_property
    def spline(self):
        """The bicubic interpolating spline (scipy's RectBivariateSpline, s = 0), built on first use: a process
        that only keys problems (the run's client) never imports scipy.interpolate."""
        from scipy.interpolate import RectBivariateSpline

        return RectBivariateSpline(self.x, self.y, self.z, kx=3, ky=3, s=0)

    def _clamp(self, px, py):
        return np.clip(px, self.x0, self.x1), np.clip(py, self.y0, self.y1)

    def height(self, px, py):
        """H at points (clamped to the map)."""
        return self.spline.ev(*self._clamp(px, py))

    def gradient(self, px, py):
        """(dH/dx, dH/dy) of the clamped height: zero across an edge where a point lies off the map."""
        cx, cy = self._clamp(px, py)
        gx = np.where(cx == np.asarray(px, dtype=float), self.spline.ev(cx, cy, dx=1), 0.0)
        gy = np.where(cy == np.asarray(py, dtype=float), self.spline.ev(cx, cy, dy=1), 0.0)
        return gx, gy

    def columns_in_y(self, xs):
        """Piecewise cubics in y of H(x_k, .) for fixed x_k: (breaks (B,), coefficients (B-1, len(xs), 4)).

        coefficients[i, k] = (c3, c2, c1, c0) of H(x_k, y) = c3 t^3 + c2 t^2 + c1 t + c0, t = y - breaks[i];
        interval-major, so neighbouring samples of a path read neighbouring memory.
        """
        from scipy.interpolate import BSpline

        tx, ty = self.spline.get_knots()                        # full knot vectors, ends repeated 4 times
        coef = self.spline.get_coeffs().reshape(self.x.size, self.y.size)
        basis = BSpline.design_matrix(np.clip(xs, self.x0, self.x1), tx, 3)
        columns = basis @ coef                                  # (len(xs), ny) B-spline coefficients in y
        spline_y = BSpline(ty, columns.T, 3)
        breaks = ty[3:ty.size - 3]                               # distinct knots: the polynomial pieces
        taylor = [spline_y(breaks[:-1], nu=d) / factorial for d, factorial in ((3, 6), (2, 2), (1, 1), (0, 1))]
        return breaks, np.ascontiguousarray(np.stack(taylor, axis=-1))

    def sample_x(self, m):
        """The m equally spaced x from x0 to x1: a problem's sample points (its dx is (x1 - x0) / (m - 1))."""
        return self.x0 + np.arange(m) * ((self.x1 - self.x0) / (m - 1))

    def sample_columns(self, m):
        """columns_in_y at sample_x(m), computed once per m."""
        if m not in self._sample_columns:
            self._sample_columns[m] = self.columns_in_y(self.sample_x(m))
        return self._sample_columns[m]

    def content_hash(self):
        """Stable hash of the grid values."""
        digest = hashlib.sha256()
        for array in (self.x, self.y, self.z):
            digest.update(np.ascontiguousarray(array, dtype="<f8").tobytes())
        return digest.hexdigest()[:16]


def load_npz(path):
    """Read a terrain `.npz` with arrays x, y, z (no pickles)."""
    try:
        with open(path, "rb") as handle:
            if handle.read(4) != b"PK\x03\x04":            # an npz is a zip archive
                raise ProblemError(f"terrain file {path} is not an npz archive (a zip of arrays x, y, z)")
        with np.load(path, allow_pickle=False) as data:
            missing = [k for k in ("x", "y", "z") if k not in data.files]
            if missing:
                raise ProblemError(f"terrain file {path} lacks array(s) {', '.join(missing)}")
            return Terrain(data["x"], data["y"], data["z"])
    except FileNotFoundError:
        raise ProblemError(f"terrain file {path} not found") from None
    except ValueError as exc:
        if isinstance(exc, ProblemError):
            raise
        raise ProblemError(f"terrain file {path} is not a plain npz of numeric arrays ({exc})") from None
    except (OSError, zipfile.BadZipFile, EOFError) as exc:
        raise ProblemError(f"terrain file {path} cannot be read ({exc})") from None
