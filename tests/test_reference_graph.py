"""The grid graph and the free polyline: stencils, edge costs, Dijkstra, the polyline's time and gradient."""
import numpy as np
import pytest

from roverbench import problems
from roverbench.problems.reference import slowness_model
from roverbench.problems.reference_graph import grid_edges, segment_costs, shortest_path, stencil
from roverbench.problems.reference_path import path_time, polish, resample


def small_problem(seed=4, **kwargs):
    """A 2 x 1 km seeded Gaussian map at 25 m cells (81 x 41 nodes)."""
    return problems.make("gaussian", n=6, seed=seed, size_x=2000.0, size_y=1000.0, smoothing=200.0, **kwargs)


def cruise(problem):
    slowness = slowness_model(problem)
    return lambda h: slowness(h)[0]


@pytest.mark.parametrize("connectivity, half", [(8, 4), (16, 8), (32, 16), (48, 24)])
def test_stencil_has_one_primitive_offset_per_undirected_direction(connectivity, half):
    offsets = stencil(connectivity)
    assert len(offsets) == half
    assert len({tuple(o) for o in offsets} | {tuple(-o) for o in offsets}) == connectivity


def test_unknown_connectivity_is_a_problem_error():
    with pytest.raises(problems.ProblemError, match="connectivity"):
        stencil(12)


def test_flat_edge_costs_are_plane_lengths_over_v0():
    terrain = problems.Terrain(np.linspace(0, 100, 5), np.linspace(0, 100, 5), np.full((5, 5), 7.0))
    tails, heads, costs, radii = grid_edges(terrain, lambda h: 0 * h + 0.1, 32)
    ny = terrain.y.size
    dx = terrain.x[heads // ny] - terrain.x[tails // ny]
    dy = terrain.y[heads % ny] - terrain.y[tails % ny]
    assert np.allclose(costs, 0.1 * np.hypot(dx, dy), rtol=1e-13)
    assert set(radii) == {1, 2, 3}


def test_edge_cost_is_the_same_both_ways():
    problem = small_problem()
    a, b = np.array([[100.0, 200.0], [1000.0, 300.0]]), np.array([[175.0, 250.0], [1100.0, 250.0]])
    forth = segment_costs(problem.terrain, cruise(problem), a, b, 12)
    back = segment_costs(problem.terrain, cruise(problem), b, a, 12)
    assert np.allclose(forth, back, rtol=1e-13)


def test_denser_stencil_never_costs_more_and_polish_beats_the_graph():
    problem = small_problem()
    w = cruise(problem)
    edges = grid_edges(problem.terrain, w, 32)
    paths = {c: shortest_path(problem.terrain, w, problem.start, problem.goal, c, edges) for c in (8, 16, 32)}
    assert paths[32].time <= paths[16].time <= paths[8].time
    assert paths[32].time < problem.straight_time
    _, polished, _ = polish(problem.terrain, slowness_model(problem), paths[32].xy, 64)
    assert polished < paths[32].time


def test_off_node_endpoints_are_linked_into_the_graph():
    problem = small_problem(start_y=512.5, goal_y=333.3)
    w = cruise(problem)
    path = shortest_path(problem.terrain, w, problem.start, problem.goal, 16)
    assert np.allclose(path.xy[0], problem.start) and np.allclose(path.xy[-1], problem.goal)
    assert path.time < 1.05 * problem.straight_time


def test_free_polyline_time_equals_the_problem_objective_on_its_samples():
    problem = small_problem()
    y = problem.straight_line() + np.array([120.0, -80.0, 200.0, 50.0, -150.0, 30.0])
    samples = problem.path_xy(y)
    assert path_time(problem.terrain, slowness_model(problem), samples, per_segment=1) == pytest.approx(
        problem.mission_time(y), rel=1e-12)


def test_free_polyline_gradient_matches_central_differences():
    problem = small_problem()
    slowness = slowness_model(problem)
    rng = np.random.default_rng(0)
    vertices = resample(np.array([problem.start, (700.0, 300.0), (1400.0, 800.0), problem.goal]), 12)
    vertices[1:-1] += rng.normal(0.0, 30.0, (11, 2))
    _, grad = path_time(problem.terrain, slowness, vertices, want_grad=True)
    step, numeric = 1e-4, np.zeros_like(vertices)
    for i in range(1, len(vertices) - 1):
        for d in range(2):
            shift = np.zeros_like(vertices)
            shift[i, d] = step
            numeric[i, d] = (path_time(problem.terrain, slowness, vertices + shift)
                             - path_time(problem.terrain, slowness, vertices - shift)) / (2 * step)
    assert np.max(np.abs(numeric - grad)[1:-1]) < 1e-7 * np.max(np.abs(grad))
