"""The free formulation: any polyline timed by the vehicle model at the sample spacing, against analytic cases."""
import math

import numpy as np
import pytest

from roverbench import problems
from roverbench.problems import free
from support.terrains import across_closed_form, plane_across

V0 = 10.0


def flat(m=200, **kwargs):
    return problems.make("gaussian", n=3, m=m, relief=0.0, **kwargs)


def test_a_flat_polyline_takes_its_length_over_v0():
    p = flat()
    path = np.array([p.start, (1200.0, 300.0), (1300.0, 2400.0), (4100.0, 900.0), p.goal])
    out = free.evaluate(p, path)
    length = np.hypot(*np.diff(path, axis=0).T).sum()
    assert out["mission_time"] == pytest.approx(length / V0, rel=1e-12)
    assert out["straight_time"] == pytest.approx(5000.0 / V0, rel=1e-12)
    assert out["feasible"] and out["bound_violation"] == 0.0 and out["vertices"] == 5


def test_the_across_plane_geodesic_takes_the_closed_form_time():
    """The closed form's own arc, as a fine polyline, read by the free formulation: the model and the closed form
    agree (to the polyline's chord error), so the planners' test below compares with the right number."""
    alpha = 0.01
    t_star, excursion = across_closed_form(alpha)
    p = problems.Problem(plane_across(alpha), 3, m=1000)
    k = 3.71 * alpha / (V0 * math.sqrt(1 + alpha * alpha))
    y0 = V0 / k
    radius = math.hypot(2500.0, y0)
    theta = np.linspace(math.atan2(y0, -2500.0), math.atan2(y0, 2500.0), 2001)
    x, big_y = 2500.0 + radius * np.cos(theta), radius * np.sin(theta)
    y = 1250.0 - (big_y - y0) / math.sqrt(1 + alpha * alpha)      # farther from v = 0 is downhill: smaller y
    path = np.column_stack((x, y))
    path[0], path[-1] = p.start, p.goal
    assert 1250.0 - y.min() == pytest.approx(excursion, rel=1e-9) and y.min() > 0
    assert free.evaluate(p, path)["mission_time"] == pytest.approx(t_star, rel=1e-5)


def test_a_segment_reads_at_the_sample_spacing():
    p = flat()
    reading = free.Segments(p)
    time, pieces, valid = reading(0.0, 1250.0, 1000.0, 1250.0)
    assert free.spacing(p) == pytest.approx(5000.0 / 199)
    assert (pieces, valid) == (math.ceil(1000.0 / (5000.0 / 199)), True)
    assert time == pytest.approx(100.0, rel=1e-12)
    assert reading(0.0, 1250.0, 5001.0, 1250.0)[2] is False      # off the map


def test_zones_and_the_slope_limit_make_a_segment_invalid():
    p = flat(zones=[{"circle": [2500.0, 1250.0, 200.0]}])
    reading = free.Segments(p)
    assert not reading(0.0, 1250.0, 5000.0, 1250.0)[2] and reading(0.0, 1250.0, 5000.0, 2000.0)[2]
    assert not reading.point_valid(2500.0, 1300.0) and reading.point_valid(2500.0, 1500.0)
    steep = problems.Problem(plane_across(math.tan(math.radians(30.0))), 3, m=200, vehicle={"model": "slope-limited"})
    across, along = free.Segments(steep)(2500.0, 500.0, 2500.0, 2000.0), free.Segments(steep)(0.0, 1250.0, 5000.0,
                                                                                               1250.0)
    assert not across[2] and along[2]          # 30 degrees across the plane, level along it


def test_a_time_that_depends_on_the_path_before_has_no_segment_reading():
    with pytest.raises(problems.ProblemError, match="exact model"):
        free.Segments(flat(vehicle={"model": "exact"}))
    assert free.additive(flat(vehicle={"model": "slope-limited"})) and not free.additive(
        flat(vehicle={"torque": 60.0}))


@pytest.mark.parametrize("path, message", [
    ([[0.0, 1250.0]], "shape"),
    ([[0.0, 1250.0], [4000.0, 1250.0]], "its goal vertex is"),
    ([[1.0, 1250.0], [5000.0, 1250.0]], "its start vertex is"),
    ([[0.0, 1250.0], [np.nan, 3.0], [5000.0, 1250.0]], "NaN"),
])
def test_a_bad_path_is_one_line_naming_it(path, message):
    with pytest.raises(problems.ProblemError, match=message):
        free.evaluate(flat(), path)


def test_the_speed_bound_is_above_every_speed_on_the_map():
    p = problems.Problem(plane_across(0.01), 3)
    lowest = 150 - 0.01 * 1250.0
    assert free.speed_bound(p) >= V0 - 3.71 / V0 * (lowest - 150.0) - 1e-9
    assert free.speed_bound(problems.Problem(plane_across(0.01), 3, vehicle={"model": "slope-limited"})) == V0
