"""The calibration's compiled loop (numba, cached on disk): imported by calibration.measure on first use."""
import numba


@numba.njit(cache=True)
def slowness_integral(h, ds, v0, g):
    """Trapezoid integral of 1 / (v0 - g h / v0), the shape of the mission-time loop."""
    total = 0.0
    prev = 1.0 / max(v0 - g * h[0] / v0, 0.5)
    for k in range(1, h.shape[0]):
        cur = 1.0 / max(v0 - g * h[k] / v0, 0.5)
        total += ds[k - 1] * 0.5 * (prev + cur)
        prev = cur
    return total
