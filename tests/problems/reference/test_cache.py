"""Reference caching by content (memory and disk), the seeded N-waypoint optimum, and non-cruise torque."""
import json

import numpy as np
import pytest

from roverbench import problems
from roverbench.problems.reference import cache as reference_cache
from roverbench.problems.reference import compute as reference_module
from roverbench.problems.reference.compute import reference, reference_key, reference_seeded_optimum


def small_problem(n=6, **kwargs):
    return problems.make("gaussian", n=n, seed=2, size_x=2000.0, size_y=1000.0, smoothing=200.0, **kwargs)


def level_problem(n=6):
    """small_problem's map without relief: its reference takes a fraction of a second, for the tests of the cache's
    mechanics, which compute in a cache of their own."""
    return small_problem(n, relief=0.0)


def test_reference_is_computed_once_and_reused_from_memory_and_disk(reference_cache_in_tmp, monkeypatch):
    tmp_path = reference_cache_in_tmp
    problem = level_problem()
    first = reference(problem)
    files = list((tmp_path / "reference").glob("ref-*.json"))
    assert len(files) == 1 and not list((tmp_path / "reference").glob(".*.tmp"))

    def no_recompute(_):
        raise AssertionError("recomputed")
    monkeypatch.setattr(reference_module, "compute_reference", no_recompute)
    assert reference(problem.with_n(20)).t_ref == first.t_ref            # memory; any n
    reference_cache.forget()
    again = reference(problem)                                           # disk
    assert again.t_ref == first.t_ref and np.array_equal(again.path_xy, first.path_xy)


def test_key_depends_on_terrain_vehicle_and_endpoints_not_on_n():
    problem = small_problem()
    assert reference_key(problem) == reference_key(problem.with_n(40))
    assert reference_key(problem) != reference_key(small_problem(goal_y=300.0))
    assert reference_key(problem) != reference_key(small_problem(vehicle={"v0": 9.0}))
    assert reference_key(problem) != reference_key(problems.make("gaussian", n=6, seed=3, size_x=2000.0,
                                                                 size_y=1000.0, smoothing=200.0))


def test_a_corrupt_cache_file_is_recomputed(reference_cache_in_tmp):
    tmp_path = reference_cache_in_tmp
    problem = level_problem()
    folder = tmp_path / "reference"
    folder.mkdir()
    (folder / f"{reference_key(problem)}.json").write_text("{not json")
    ref = reference(problem)
    assert json.loads((folder / f"{reference_key(problem)}.json").read_text())["t_ref"] == ref.t_ref


def test_seeded_optimum_is_a_local_optimum_between_t_ref_and_the_straight_line(reference_cache_shared):
    problem = small_problem()
    ref = reference(problem)
    y, t = reference_seeded_optimum(problem, ref)
    assert t == pytest.approx(problem.mission_time(y), rel=1e-15)
    assert ref.t_ref <= t <= problem.straight_time
    _, grad = problem.value_and_grad(y)
    assert np.max(np.abs(grad)) < 1e-5                                   # a local optimum
    assert reference_seeded_optimum(problem)[1] == t                       # cached by problem key


def test_fine_waypoint_optimum_from_the_reference_matches_t_ref(reference_cache_shared):
    problem = small_problem()
    ref = reference(problem)
    _, t = reference_seeded_optimum(problem.with_n(127), ref)
    assert t == pytest.approx(ref.t_ref, rel=1e-4)


def test_non_cruise_torque_gives_a_flagged_best_effort_reference(reference_cache_shared):
    problem = small_problem(vehicle={"torque": 50.0})
    ref = reference(problem)
    assert ref.details["exact"] is False and "not a global minimum" in ref.details["note"]
    assert ref.t_ref < problem.straight_time
    assert ref.error_estimate < 5e-4
    assert reference_key(problem) == reference_key(small_problem(vehicle={"torque": 50.0}, m=500))   # read continuously
