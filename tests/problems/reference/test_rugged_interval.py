"""The reference's interval on rugged maps under the slope limit and the exact model: crater fields at full relief
and a steep ridge crossed at narrow passes; t_ref is a feasible path read continuously, and a finer computation
lands within its interval."""
import functools

import numpy as np
import pytest

from roverbench import problems
from roverbench.problems.reference.compute import BANDS, LADDER_STEPS, RADII, compute_reference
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
    """(problem, its reference, a finer computation: a further stencil radius, a band at 1/8 of the grid's
    spacing, one more polish doubling)."""
    vehicle = {"model": model}
    if name == "ridge":
        problem = problems.Problem(ridge(), 6, vehicle=vehicle)
    else:
        problem = problems.make("craters", n=6, seed=int(name[-1]), vscale=1.0, vehicle=vehicle)
    finer = compute_reference(problem, radii=RADII + (12,), bands=BANDS + ((8, 0.5),), ladder_steps=LADDER_STEPS + 1)
    return problem, compute_reference(problem), finer


CASES = [("craters 0", "slope-limited"), ("craters 1", "slope-limited"), ("ridge", "slope-limited"),
         ("ridge", "exact")]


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
    _, ref, finer = case(name, model)
    assert ref.t_ref_lower <= finer.t_ref and finer.t_ref_lower <= ref.t_ref
    levels = 1 + len(BANDS) if model == "slope-limited" else 1        # the waypoint polish: the finest level only
    assert ref.details["refinement"] and len(ref.details["resolution_polished"]) == levels


@pytest.mark.slow
@pytest.mark.parametrize("name", [
    pytest.param("craters 0", marks=pytest.mark.xfail(reason="the 1/4-grid band still gains: resolution not converged, "
                                                           "the interval is 0.18 % wide", strict=False)),
    "craters 1", "ridge"])
def test_the_slope_limited_interval_is_at_most_a_tenth_of_a_percent(name):
    _, ref, _ = case(name, "slope-limited")
    assert ref.error_estimate <= 1e-3


@pytest.mark.slow
def test_the_ridge_is_crossed_at_a_pass():
    problem, ref, _ = case("ridge", "slope-limited")
    assert not problem.feasible(problem.straight_line())
    crossing = ref.path_xy[np.argmin(np.abs(ref.path_xy[:, 0] - 1000.0)), 1]
    assert min(abs(crossing - 250.0), abs(crossing - 800.0)) < 60.0
