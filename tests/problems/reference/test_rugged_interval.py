"""The reference's interval on rugged maps under the slope limit and the exact model: crater fields at full relief,
a steep ridge crossed at narrow passes and Jacksboro's real relief; t_ref is a feasible path read continuously,
and a finer computation lands within its interval."""
import functools

import numpy as np
import pytest

from roverbench import problems
from roverbench.problems.reference.compute import LADDER_STEPS, RADII, bands_for, compute_reference
from roverbench.problems.reference.continuous import read


def ridge():
    """2 x 1 km at 25 m cells: a ridge 80 m high across the map at x = 1000 with flanks up to 50 degrees, crossed
    at two narrow passes (y = 250 and 800, 40 m wide, 28 m high, 23 degrees); start and goal at y = 500."""
    x, y = np.linspace(0, 2000, 81), np.linspace(0, 1000, 41)
    X, Y = np.meshgrid(x, y, indexing="ij")
    passes = np.minimum(1.0, sum(np.exp(-((Y - yp) ** 2) / (2 * 40.0 ** 2)) for yp in (250.0, 800.0)))
    return problems.Terrain(x, y, 150 + 80 * (1 - 0.65 * passes) * np.exp(-((X - 1000) ** 2) / (2 * 40.0 ** 2)))


@functools.lru_cache(maxsize=None)
def case(name, model):
    """(problem, its reference, a finer computation: a further stencil radius, a band at half the finest band's
    spacing, one more polish doubling)."""
    vehicle = {"model": model}
    if name == "ridge":
        problem = problems.Problem(ridge(), 6, vehicle=vehicle)
    elif name == "jacksboro":
        problem = problems.make("jacksboro", n=6, vscale=1.0, vehicle=vehicle)
    else:
        problem = problems.make("craters", n=6, seed=int(name[-1]), vscale=1.0, vehicle=vehicle)
    bands = bands_for(problem)
    finer = compute_reference(problem, radii=RADII + (12,), bands=bands + ((2 * bands[-1][0], 0.5),),
                              ladder_steps=LADDER_STEPS + 1)
    return problem, compute_reference(problem), finer


SLOPE_LIMITED = ["craters 0", "craters 1", "craters 3", "ridge", "jacksboro"]
CASES = [(name, "slope-limited") for name in SLOPE_LIMITED] + [(name, "exact") for name in ("craters 0", "ridge",
                                                                                               "jacksboro")]


@pytest.mark.slow
@pytest.mark.parametrize("name, model", CASES)
def test_t_ref_is_a_feasible_path_read_continuously(name, model):
    problem, ref, _ = case(name, model)
    reading = read(problem, ref.path_xy, spacing=1.0)          # grades checked at 1 m spacing
    assert reading.feasible and read(problem, ref.path_xy).time == pytest.approx(ref.t_ref, rel=1e-12)
    if model == "slope-limited":
        assert reading.max_slope_deg <= 25.0
        assert ref.t_ref < problem.straight_time or not problem.feasible(problem.straight_line())


@pytest.mark.slow
@pytest.mark.parametrize("name, model", CASES)
def test_a_finer_computation_lands_within_the_interval(name, model):
    """Both are feasible paths: the finer one is no lower than t_ref_lower (the optimum is below it), and t_ref no
    lower than the finer one's lower end."""
    problem, ref, finer = case(name, model)
    assert ref.t_ref_lower <= finer.t_ref and finer.t_ref_lower <= ref.t_ref
    levels = 1 + len(bands_for(problem)) if model == "slope-limited" else 1    # the waypoint polish: the finest only
    assert ref.details["refinement"] and len(ref.details["resolution_polished"]) == levels


@pytest.mark.slow
@pytest.mark.parametrize("name", SLOPE_LIMITED)
def test_the_slope_limited_interval_is_at_most_a_tenth_of_a_percent(name):
    _, ref, _ = case(name, "slope-limited")
    assert ref.error_estimate <= 1e-3


@pytest.mark.slow
def test_the_ridge_is_crossed_at_a_pass():
    problem, ref, _ = case("ridge", "slope-limited")
    assert not problem.feasible(problem.straight_line())
    crossing = ref.path_xy[np.argmin(np.abs(ref.path_xy[:, 0] - 1000.0)), 1]
    assert min(abs(crossing - 250.0), abs(crossing - 800.0)) < 60.0
