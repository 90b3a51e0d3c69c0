"""The reference on rugged maps (crater fields, Jacksboro): the right basin, an honest error estimate, never
above what the global solvers find."""
import functools

import pytest

from roverbench import problems, solvers
from roverbench.bench.cell.solve import solve_one
from roverbench.problems.reference import cache as reference_cache
from roverbench.problems.reference.basins import MAX_CORRIDORS
from roverbench.problems.reference.compute import compute_reference, reference_key, reference_seeded_optimum
from roverbench.problems.reference.edge_costs import edge_model
from roverbench.problems.reference.freepath import CruisePolish
from roverbench.problems.reference.graph import Graph

MAPS = [("craters", seed) for seed in range(10)] + [("jacksboro", None)]


@functools.lru_cache(maxsize=None)
def rugged(source, seed):
    """The map's N = 6 problem and its reference (computed once per session)."""
    problem = problems.make(source, n=6) if seed is None else problems.make(source, seed=seed, n=6)
    return problem, compute_reference(problem)


def finer(problem):
    """A much finer computation: the 368-connected graph, twice the corridors, the best one polished at 1024
    segments, and the N = 120 waypoint optimum from it; the least of them [s]."""
    fine = compute_reference(problem, radii=(10, 12), limit=2 * MAX_CORRIDORS)
    _, polished = CruisePolish(problem).polish(fine.path_xy, 1024)
    _, waypoints = reference_seeded_optimum(problem.with_n(120), fine, cache=False)
    return min(fine.t_ref, polished, waypoints)


def old_method(problem):
    """The first reference method: the 32-connected shortest path polished at 64, 128, 256 segments (least time)."""
    graph = Graph(problem.terrain, edge_model(problem), problem.start, problem.goal)
    graph.grow(3)
    _, pred = graph.distances()
    xy, times = graph.path(pred, graph.ends[1]), []
    for segments in (64, 128, 256):
        xy, t = CruisePolish(problem).polish(xy, segments)
        times.append(t)
    return min(times)


# 7 s, nearly all of it the crater map's reference. Every run checks that the reference takes the better of two
# corridors (test_known.py, mirrored hills); the slow error-estimate test below holds this map's t_ref to a much
# finer computation within 0.018 %, tighter than the 0.12 % the wrong corridor costs.
@pytest.mark.slow
def test_the_32_connected_corridor_is_a_wrong_basin_the_reference_avoids():
    """Crater seed 3: the corridor the 16/32-connected graphs agree on polishes 0.12 % above the optimum."""
    problem, ref = rugged("craters", 3)
    assert old_method(problem) > ref.t_ref * 1.001
    assert len(ref.details["basins"]) >= 2
    assert [level["connectivity"] for level in ref.details["graph"]][:3] == [16, 32, 48]


@pytest.mark.slow
@pytest.mark.parametrize("source, seed", MAPS)
def test_error_estimate_covers_a_much_finer_computation(source, seed):
    problem, ref = rugged(source, seed)
    assert finer(problem) >= ref.t_ref_lower      # a feasible path: above the optimum, so above t_ref_lower


@pytest.mark.slow
@pytest.mark.parametrize("source, seed", MAPS)
def test_the_seed_model_interval_is_at_most_a_tenth_of_a_percent(source, seed):
    _, ref = rugged(source, seed)
    assert ref.converged and ref.error_estimate <= 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("n", [6, 12, 30])
@pytest.mark.parametrize("source, seed", MAPS)
def test_no_global_solver_beats_the_reference(source, seed, n, reference_cache_in_tmp):
    """dual_annealing, sa and multistart at 4x their default budgets never go below t_ref_lower (t_ref is a
    feasible path's time, an upper bound: a solver may beat it, never the interval's lower end)."""
    problem, ref = rugged(source, seed)
    reference_cache.store(reference_key(problem), ref.to_record())      # multistart starts from it
    problem = problem.with_n(n)
    for name in ("dual_annealing", "sa", "multistart"):
        plugin, _ = solvers.resolve(name)
        outcome = solve_one(problem, name, seed=seed or 0, budget=plugin.default_budget(n) * 4)
        assert outcome.evaluation["feasible"]
        assert outcome.evaluation["mission_time"] >= ref.t_ref_lower, (name, outcome.evaluation["mission_time"])
