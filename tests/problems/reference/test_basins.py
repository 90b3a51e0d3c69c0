"""Distinct corridors and the basin rule: which corridors get polished, when the search may stop, what it misses."""
import numpy as np
import pytest

from roverbench import problems
from roverbench.problems.reference.basins import SAFETY, corridors, explore, via_nodes
from roverbench.problems.reference.edge_costs import edge_model
from roverbench.problems.reference.graph import Graph


def line(y):
    """A straight 1 km corridor at height y (distinct corridors lie far apart)."""
    return np.array([[0.0, y], [1000.0, y]])


def fake_polish(times):
    """polish_one that returns the corridor unchanged with a known time (by its y)."""
    return lambda xy: (xy, times[xy[0, 1]], 64)


def test_corridors_are_polished_until_none_can_beat_the_best():
    candidates = [(100.0, line(0)), (100.2, line(100)), (100.5, line(200)), (101.0, line(300))]
    polished = []
    times = {0: 99.9, 100: 100.1, 200: 99.0, 300: 98.0}

    def polish_one(xy):
        polished.append(xy[0, 1])
        return fake_polish(times)(xy)

    basins, shortfall = explore(iter(candidates), polish_one, separation=10.0)
    # the first corridor gains 0.1 %, so a later one may gain up to SAFETY * 0.1 %: 100.2 may, 100.5 may not
    assert SAFETY == 3.0 and polished == [0, 100] and shortfall == 0.0
    assert [b.time for b in basins] == [99.9, 100.1] and basins[0].graph_time == 100.0


def test_the_limit_leaves_a_shortfall_as_the_basin_error():
    candidates = [(100.0, line(0)), (100.2, line(100))]
    basins, shortfall = explore(iter(candidates), fake_polish({0: 99.9, 100: 100.1}), 10.0, limit=1)
    reach = 100.2 * (1 - SAFETY * 0.1 / 100.0)
    assert len(basins) == 1 and shortfall == pytest.approx((99.9 - reach) / 99.9, rel=1e-12)


def test_seeds_are_polished_first_and_nearby_results_are_one_basin():
    times = {0: 99.9, 5: 99.8, 100: 99.7}
    basins, _ = explore(iter([(100.0, line(0)), (100.05, line(100))]), fake_polish(times), 10.0,
                        seeds=[(101.0, line(5))])
    assert [(b.graph_time, b.time) for b in basins] == [(100.05, 99.7), (100.0, 99.8)]   # 0 and 5: one basin


def test_a_hill_on_the_line_gives_two_mirror_corridors_of_equal_cost():
    x, y = np.linspace(0, 2000, 81), np.linspace(0, 1000, 41)
    X, Y = np.meshgrid(x, y, indexing="ij")
    terrain = problems.Terrain(x, y, 150 + 8 * np.exp(-((X - 1000) ** 2 + (Y - 500) ** 2) / (2 * 250.0 ** 2)))
    problem = problems.Problem(terrain, 6)
    graph = Graph(terrain, edge_model(problem), problem.start, problem.goal)
    graph.grow(4)
    dist, pred = graph.distances()
    costs, nodes = via_nodes(graph, dist)
    assert costs[0] == pytest.approx(dist[0, graph.ends[1]], rel=1e-12) and np.all(np.diff(costs) >= 0)
    (c1, above), (c2, below) = list(corridors(graph, dist, pred))[:2]
    assert c1 == pytest.approx(c2, rel=1e-9)
    high, low = sorted((above, below), key=lambda xy: -np.max(xy[:, 1]))
    assert np.min(high[:, 1]) >= 500 >= np.max(low[:, 1])                     # one each side of the hill
    assert np.max(high[:, 1]) - 500 == pytest.approx(500 - np.min(low[:, 1]))   # mirror images
