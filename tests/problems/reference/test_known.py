"""The continuous reference on terrains with known answers: flat, a hill on the line, valleys to follow."""
import numpy as np
import pytest

from roverbench import problems
from roverbench.problems.reference.compute import compute_reference, sample_at_x
from roverbench.problems.reference.continuous import read
from roverbench.problems.reference.polyline import resample

LX, LY, CELL = 2000.0, 1000.0, 25.0
V0 = problems.SeedVehicle().v0


def grid_terrain(height):
    """A 2 x 1 km map at 25 m cells with z = height(X, Y)."""
    x, y = np.linspace(0, LX, round(LX / CELL) + 1), np.linspace(0, LY, round(LY / CELL) + 1)
    X, Y = np.meshgrid(x, y, indexing="ij")
    return problems.Terrain(x, y, height(X, Y))


def hill(yc, amplitude=8.0, sigma=250.0):
    """A Gaussian hill at (1000, yc): 8 m high, enough to make a detour pay."""
    return grid_terrain(lambda X, Y: 150 + amplitude * np.exp(-((X - 1000) ** 2 + (Y - yc) ** 2) / (2 * sigma ** 2)))


def distance_to(X, Y, corners):
    """Distance from each (X, Y) to the polyline through corners."""
    d = np.full(X.shape, np.inf)
    for a, b in zip(corners[:-1], corners[1:]):
        ab = b - a
        t = np.clip(((X - a[0]) * ab[0] + (Y - a[1]) * ab[1]) / (ab @ ab), 0, 1)
        d = np.minimum(d, np.hypot(X - a[0] - t * ab[0], Y - a[1] - t * ab[1]))
    return d


def valley(corners, depth, width):
    """A valley of Gaussian cross-section along a polyline: floor 150 m, walls `depth` higher."""
    return grid_terrain(lambda X, Y: 150 + depth * (1 - np.exp(-distance_to(X, Y, corners) ** 2 / (2 * width ** 2))))


def test_flat_ground_is_the_straight_line_exactly():
    problem = problems.Problem(grid_terrain(lambda X, Y: 150.0 + 0 * X), 6)
    ref = compute_reference(problem)
    assert ref.t_ref == pytest.approx(LX / V0, rel=1e-12)
    assert all(level["time"] == pytest.approx(LX / V0, rel=1e-12) for level in ref.details["graph"])
    assert [level["connectivity"] for level in ref.details["graph"]] == [16, 32, 48]     # converged at once
    assert np.allclose(ref.path_xy[:, 1], LY / 2, atol=1e-9)
    assert ref.error_estimate < 1e-12


def test_flat_ground_off_node_endpoints_give_the_straight_segment():
    problem = problems.Problem(grid_terrain(lambda X, Y: 150.0 + 0 * X), 6, start_y=510.0, goal_y=440.0)
    ref = compute_reference(problem)
    assert ref.t_ref == pytest.approx(np.hypot(LX, 70.0) / V0, rel=1e-9)
    line = 510.0 - 70.0 * ref.path_xy[:, 0] / LX
    assert np.max(np.abs(ref.path_xy[:, 1] - line)) < 1e-3


def test_symmetric_hill_has_two_equal_detours():
    problem = problems.Problem(hill(LY / 2), 6)
    ref = compute_reference(problem)
    deviation = ref.path_xy[:, 1] - LY / 2
    assert np.max(np.abs(deviation)) > 150                       # goes round, not over
    assert np.all(deviation >= -1e-6) or np.all(deviation <= 1e-6)  # one side
    assert ref.t_ref < problem.straight_time - 2.0
    mirrored = ref.path_xy * [1, -1] + [0, LY]
    assert read(problem, mirrored).time == pytest.approx(read(problem, ref.path_xy).time, rel=1e-12)


def test_mirrored_off_centre_hills_give_mirrored_references():
    up = compute_reference(problems.Problem(hill(LY / 2 + 30), 6))
    down = compute_reference(problems.Problem(hill(LY / 2 - 30), 6))
    assert up.t_ref == pytest.approx(down.t_ref, rel=1e-9)
    assert up.error_estimate < 5e-4 and down.error_estimate < 5e-4
    xs = np.linspace(0, LX, 201)
    y_up, y_down = sample_at_x(up.path_xy, xs), sample_at_x(down.path_xy, xs)
    assert np.max(y_up) < LY / 2 + 1e-6                      # away from the hill's side
    assert np.max(np.abs(y_up - (LY - y_down))) < 0.5


def test_optimum_follows_a_curved_valley():
    xs = np.linspace(0, LX, 4001)
    centre = np.column_stack((xs, LY / 2 + 250 * np.sin(np.pi * xs / 1000)))
    problem = problems.Problem(valley(centre, depth=10.0, width=60.0), 6)
    ref = compute_reference(problem)
    along = read(problem, centre).time
    assert along == pytest.approx(np.sum(np.hypot(*np.diff(centre, axis=0).T)) / V0, rel=1e-3)
    assert 0.98 * along < ref.t_ref < along                   # cuts the bends a little, never leaves
    assert np.max(np.abs(sample_at_x(centre, ref.path_xy[:, 0]) - ref.path_xy[:, 1])) < 40.0
    assert ref.t_ref < 0.8 * problem.straight_time
    assert ref.error_estimate < 5e-4


def test_a_z_valley_makes_the_reference_turn_back_in_x():
    corners = np.array([(0, 200), (1600, 200), (400, 800), (2000, 800)], dtype=float)
    problem = problems.Problem(valley(corners, depth=30.0, width=40.0), 6, start_y=200, goal_y=800)
    ref = compute_reference(problem)
    xy = ref.path_xy
    assert not ref.details["x_monotone"]
    assert np.max(np.maximum.accumulate(xy[:, 0]) - xy[:, 0]) > 500      # goes back > 500 m in x
    along = read(problem, resample(corners, 4000)).time
    assert 0.8 * along < ref.t_ref < along                    # cuts the sharp corners of the Z
    assert ref.error_estimate < 5e-4
    assert ref.t_ref < problem.straight_time / 5
