"""The grid graph and the free polyline: stencils, edge costs, Dijkstra, the polyline's time and gradient."""
import numpy as np
import pytest

from roverbench import problems
from roverbench.problems.reference import objectives
from roverbench.problems.reference.bicubic import bicubic
from roverbench.problems.reference.continuous import read
from roverbench.problems.reference.edge_costs import SEED, EdgeModel, edge_model
from roverbench.problems.reference.freepath import CruisePolish
from roverbench.problems.reference.graph import SAMPLES_PER_CELL, Graph, Lattice, connectivity, stencil
from roverbench.problems.reference.polyline import resample


def small_problem(seed=4, **kwargs):
    """A 2 x 1 km seeded Gaussian map at 25 m cells (81 x 41 nodes)."""
    return problems.make("gaussian", n=6, seed=seed, size_x=2000.0, size_y=1000.0, smoothing=200.0, **kwargs)


def cruise(problem):
    return edge_model(problem)


def trapezoid(problem, a, b, samples):
    """The cruise slowness's trapezoid along a -> b at `samples` pieces, heights from the terrain's spline."""
    vehicle, terrain = problem.vehicle, problem.terrain
    t = np.linspace(0.0, 1.0, samples + 1)
    x, y = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
    h = terrain.height(x, y)
    w = 1.0 / np.maximum(vehicle.v0 - vehicle.climb * (h - terrain.height(*problem.start)), vehicle.v_min)
    ds = np.hypot(np.hypot(np.diff(x), np.diff(y)), np.diff(h))
    return float(np.sum(ds * (w[1:] + w[:-1]) / 2))


def graph_of(problem, radius):
    graph = Graph(problem.terrain, cruise(problem), problem.start, problem.goal, problem.zones)
    graph.grow(radius)
    return graph


@pytest.mark.parametrize("radius, neighbours", [(1, 8), (2, 16), (3, 32), (4, 48), (5, 80), (6, 96), (8, 176)])
def test_stencil_has_one_primitive_offset_per_undirected_direction(radius, neighbours):
    offsets = stencil(radius)
    assert connectivity(radius) == neighbours == 2 * len(offsets)
    assert len({tuple(o) for o in offsets} | {tuple(-o) for o in offsets}) == neighbours
    assert {tuple(o) for o in stencil(radius, 2)} == {tuple(o) for o in offsets} - {tuple(o) for o in stencil(2)}


def test_bad_stencil_radius_is_a_problem_error():
    with pytest.raises(problems.ProblemError, match="radius"):
        stencil(0)


def test_flat_edge_costs_are_plane_lengths_over_v0():
    terrain = problems.Terrain(np.linspace(0, 100, 5), np.linspace(0, 100, 5), np.full((5, 5), 7.0))
    tenth = EdgeModel(SEED, np.array([10.0, 0.0, 0.5, 7.0]), np.inf)        # slowness 0.1 s/m everywhere
    graph = Graph(terrain, tenth, (0.0, 50.0), (100.0, 50.0))
    graph.grow(3)
    tails, heads, costs = (np.concatenate(p) for p in zip(*graph.parts))
    a, b = graph.node_xy(tails), graph.node_xy(heads)
    assert np.allclose(costs, 0.1 * np.hypot(*(b - a).T), rtol=1e-13)
    assert graph.n_edges == costs.size == sum((5 - abs(di)) * (5 - abs(dj)) for di, dj in stencil(3))
    graph.grow(6)                                   # offsets longer than the 5 x 5 grid add nothing
    assert graph.n_edges == sum((5 - abs(di)) * (5 - abs(dj)) for di, dj in stencil(4))


def test_lattice_edge_costs_equal_the_pointwise_trapezoid():
    problem = small_problem()
    graph = graph_of(problem, 8)
    tails, heads, costs = (np.concatenate(p) for p in zip(*graph.parts))
    picks = np.random.default_rng(3).choice(np.flatnonzero(tails < graph.n_grid), 40, replace=False)
    for e in picks:
        a, b = graph.node_xy([tails[e], heads[e]])
        samples = int(np.ceil(SAMPLES_PER_CELL * np.hypot(*(b - a)) / 25.0 - 1e-9))
        assert costs[e] == pytest.approx(trapezoid(problem, a, b, samples), rel=1e-9)


def test_edge_cost_is_the_same_both_ways():
    problem = small_problem()
    a, b = np.array([[100.0, 200.0], [1000.0, 300.0]]), np.array([[175.0, 250.0], [1100.0, 250.0]])
    graph = graph_of(problem, 1)
    forth, back = graph._segment_costs(a, b)
    assert np.allclose(forth, graph._segment_costs(b, a)[0], rtol=1e-13) and np.allclose(forth, back, rtol=1e-13)


def test_denser_stencil_never_costs_more_and_polish_beats_the_graph():
    problem = small_problem()
    graph = Graph(problem.terrain, cruise(problem), problem.start, problem.goal)
    costs = []
    for radius in (1, 2, 3, 6):
        graph.grow(radius)
        dist, pred = graph.distances()
        costs.append(dist[0, graph.ends[1]])
        assert dist[1, graph.ends[0]] == pytest.approx(costs[-1], rel=1e-12)       # undirected
    assert costs == sorted(costs, reverse=True) and costs[-1] < problem.straight_time
    xy = graph.path(pred, graph.ends[1])
    assert read(problem, xy).time == pytest.approx(costs[-1], rel=1e-4)
    _, polished = CruisePolish(problem).polish(xy, 64)
    assert polished < costs[-1]


def test_off_node_endpoints_are_linked_into_the_graph():
    problem = small_problem(start_y=512.5, goal_y=333.3)
    graph = graph_of(problem, 2)
    dist, pred = graph.distances()
    xy = graph.path(pred, graph.ends[1])
    assert np.allclose(xy[0], problem.start) and np.allclose(xy[-1], problem.goal)
    assert dist[0, graph.ends[1]] < 1.05 * problem.straight_time


def test_path_through_a_node_is_the_best_path_via_it():
    problem = small_problem()
    graph = graph_of(problem, 3)
    dist, pred = graph.distances()
    via = 20 * problem.terrain.y.size + 5                       # the node at (500, 125)
    xy = graph.path(pred, via)
    assert [500.0, 125.0] in xy.tolist()
    assert read(problem, xy).time == pytest.approx(dist[0, via] + dist[1, via], rel=1e-4)


def test_edges_into_keep_out_zones_are_cut():
    zones = [{"circle": [1000.0, 500.0, 150.0]}, {"polygon": [[400, 100], [700, 150], [550, 450]]}]
    problem = small_problem(zones=zones)
    graph = graph_of(problem, 4)
    tails, heads, _ = (np.concatenate(p) for p in zip(*graph.parts))
    assert not np.any(graph.zones.crossing(graph.node_xy(tails), graph.node_xy(heads)))
    assert graph_of(small_problem(), 4).n_edges > graph.n_edges
    dist, pred = graph.distances()
    nodes = graph.node_xy(np.arange(graph.n_grid))
    depth = np.max([zone.segments(nodes, nodes)[0] for zone in problem.zones], axis=0)
    assert np.all(np.isinf(dist[:, depth > 1e-9])) and np.all(np.isfinite(dist[:, depth < -30.0]))


def cruise_time(problem, vertices, pieces=None, rounding=0.0):
    """The free-polyline cruise objective (reference.objectives) at `pieces` per segment: (time, gradient)."""
    vehicle = problem.vehicle
    pieces = np.full(len(vertices) - 1, 8, dtype=np.int64) if pieces is None else pieces
    return objectives.cruise(np.asarray(vertices, dtype=float), pieces, *bicubic(problem.terrain).table, vehicle.v0,
                             vehicle.climb, vehicle.v_min, float(problem.terrain.height(*problem.start)), rounding)


def test_free_polyline_time_equals_the_problem_objective_on_its_samples():
    problem = small_problem()
    y = problem.straight_line() + np.array([120.0, -80.0, 200.0, 50.0, -150.0, 30.0])
    samples = problem.path_xy(y)
    ones = np.ones(len(samples) - 1, dtype=np.int64)
    assert cruise_time(problem, samples, ones)[0] == pytest.approx(problem.mission_time(y), rel=1e-12)
    assert read(problem, samples, spacing=1e6).time == pytest.approx(problem.mission_time(y), rel=1e-12)


def test_free_polyline_gradient_matches_central_differences():
    problem = small_problem()
    rng = np.random.default_rng(0)
    vertices = resample(np.array([problem.start, (700.0, 300.0), (1400.0, 800.0), problem.goal]), 12)
    vertices[1:-1] += rng.normal(0.0, 30.0, (11, 2))
    _, grad = cruise_time(problem, vertices)
    step, numeric = 1e-4, np.zeros_like(vertices)
    for i in range(1, len(vertices) - 1):
        for d in range(2):
            shift = np.zeros_like(vertices)
            shift[i, d] = step
            ahead, behind = cruise_time(problem, vertices + shift)[0], cruise_time(problem, vertices - shift)[0]
            numeric[i, d] = (ahead - behind) / (2 * step)
    assert np.max(np.abs(numeric - grad)[1:-1]) < 1e-7 * np.max(np.abs(grad))


def test_resample_with_pins_puts_a_vertex_on_each_pin():
    line = np.array([[0.0, 0.0], [100.0, 0.0]])
    xy = resample(line, 10, pins=[33.3, 71.0])
    assert len(xy) == 11 and {33.3, 71.0} <= set(np.round(xy[:, 0], 9))
    assert np.allclose(resample(line, 4), [[0, 0], [25, 0], [50, 0], [75, 0], [100, 0]])


def test_a_band_lattice_has_equal_steps_when_the_map_is_not_a_multiple_of_its_spacing():
    """A 1001.3 x 500 m map at 9.3 m: a last sliver of a step would set every edge's sample count (and the graph
    would take minutes); equal steps of at most 9.3 m from edge to edge instead."""
    x, y = np.linspace(0.0, 1001.3, 12), np.linspace(0.0, 500.0, 6)
    terrain = problems.Terrain(x, y, np.zeros((x.size, y.size)))
    lattice = Lattice.band(terrain, 9.3, [np.array([[0.0, 250.0], [1001.3, 250.0]])], 20.0)
    for axis, extent in ((lattice.xs, 1001.3), (lattice.ys, 500.0)):
        steps = np.diff(axis)
        assert axis[0] == 0.0 and axis[-1] == pytest.approx(extent)
        assert steps.max() <= 9.3 and steps.min() == pytest.approx(steps.max())
        assert steps.size == int(np.ceil(extent / 9.3))
    assert lattice.spacing == pytest.approx(min(1001.3 / 108, 500.0 / 54))
