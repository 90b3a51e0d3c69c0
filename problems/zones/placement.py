"""Seeded keep-out zones placed where they bind: circles centred on the straight line or on the
unconstrained optimum (the continuous reference path), so that a solver must go around them."""
import numpy as np

from roverbench.problems.errors import ProblemError

ON = ("straight", "optimum")
MARGIN = 0.1        # fraction of the map length kept free at each end (start and goal stay outside)


def placement_version(place):
    """The version of what a placement {count, radius, seed, on} follows: the reference method's for circles on
    the optimum (they move when it changes), None on the straight line."""
    if place.get("on", "straight") != "optimum":
        return None
    from roverbench.problems.reference import REFERENCE_VERSION

    return f"reference-{REFERENCE_VERSION}"


def place_circles(problem, count, radius, seed, on="straight"):
    """`count` circles of `radius` m, centres at seeded x along the chosen path, one per equal slot of the
    free length (jittered inside it, spaced at least a diameter apart when the slots allow), as zone dicts."""
    if on not in ON:
        raise ProblemError(f"zone placement 'on' must be one of {', '.join(ON)}, got {on!r}")
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ProblemError(f"zone placement count must be an integer >= 1, got {count!r}")
    if not (isinstance(radius, (int, float)) and radius > 0):
        raise ProblemError(f"zone placement radius must be > 0 m, got {radius!r}")
    x0, x1 = problem.start[0], problem.goal[0]
    lo, hi = x0 + MARGIN * (x1 - x0) + radius, x1 - MARGIN * (x1 - x0) - radius
    if hi <= lo:
        raise ProblemError(f"zone placement radius {radius} m leaves no room between the map's ends")
    rng = np.random.default_rng(seed)
    width = (hi - lo) / count
    jitter = max(0.0, width / 2 - radius)
    xs = lo + (np.arange(count) + 0.5) * width + rng.uniform(-1.0, 1.0, count) * jitter
    path = _path(problem, on)
    ys = np.interp(xs, path[:, 0], path[:, 1])
    return [{"circle": [float(x), float(y), float(radius)]} for x, y in zip(xs, ys)]


def _path(problem, on):
    """(k, 2) polyline, x increasing: the straight line or the unconstrained reference path."""
    if on == "straight":
        return np.array([problem.start, problem.goal], dtype=float)
    from roverbench.problems.reference.compute import reference

    path = np.asarray(reference(problem.with_zones(None)).path_xy, dtype=float)
    return path[np.argsort(path[:, 0], kind="stable")]
