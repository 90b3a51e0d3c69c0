"""The gate's success rule is the report's (results/anchors.py): a feasible start where the straight line crosses a
zone, f_L never capped by an infeasible value, one target for both stores; numbers from support.report_store."""
import numpy as np
import pandas as pd
import pytest

from roverbench.bench.compare.checks import success_targets
from roverbench.bench.compare.store import load_runs
from roverbench.bench.results import anchors
from support.report_store import crossed_store

# crossed_store: terrain 5 from the largest first feasible value 640 s to f_L 574.46 s, terrain 6 from its feasible
# straight line 560 s to 540 s
TARGETS = {5: 574.46 + 1e-3 * (640.0 - 574.46), 6: 540.0 + 1e-3 * 20.0}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return load_runs(crossed_store(tmp_path_factory.mktemp("g") / "s"))


def test_the_gate_measures_from_a_feasible_start(runs):
    targets = success_targets(runs, runs, 1e-3)
    assert targets.tolist() == pytest.approx([TARGETS[t] for t in runs["terrain_seed"]])
    # the run that set terrain 5's f_L (574.46 s) succeeds; measured from the straight line's 548.22 s it could not
    reached = dict(zip(runs["key"], runs["mission_time"].to_numpy() <= targets))
    assert reached["sa|5|0"] and reached["COBYLA|5|0"] and not reached["sqp|5|0"]


def test_an_older_baseline_shares_the_current_store_s_target(runs):
    older = runs.drop(columns=["straight_feasible", "first_feasible"])
    # the current store says the line crosses a zone and holds the first values: one target for both stores
    assert success_targets(older, runs, 1e-3).tolist() == pytest.approx(success_targets(runs, runs, 1e-3).tolist())
    # neither store says: the straight line is taken as feasible, f_L capped at its time (the rule before)
    assert success_targets(older, older, 1e-3)[runs["terrain_seed"].to_numpy() == 5].tolist() == \
        pytest.approx([548.22] * 4)


def test_failed_runs_and_infeasible_points_never_anchor_or_bound():
    frame = pd.DataFrame({"key": list("abcd"), "problem": "p", "n": 4, "straight_time": 500.0,
                          "straight_feasible": False, "first_feasible": [620.0, 610.0, np.nan, 900.0],
                          "mission_time": [580.0, 570.0, 400.0, 560.0], "best_known_n": np.nan,
                          "status": ["converged", "budget", "infeasible", "error"], "feasible": [True, True, False,
                                                                                              True]})
    start = anchors.start_values(frame, ["problem", "n"])
    # f0: the largest first feasible value, 900 s (an error run still evaluated that feasible point); never the
    # infeasible straight line
    assert start["f0"].tolist() == [900.0] * 4 and set(start["anchor"]) == {anchors.FIRST}
    # f_L: 570 s, not the infeasible 400 s nor the error run's 560 s
    assert anchors.best_values(frame, ["problem", "n"]).tolist() == [570.0] * 4
    assert anchors.targets([900.0], [570.0], 0.1).tolist() == pytest.approx([603.0])
    # nothing feasible known: no target, so nothing passes
    assert np.isnan(anchors.targets([np.nan], [570.0], 0.1)).all() and np.isnan(anchors.targets([600.0], [np.nan],
                                                                                                 0.1)).all()


def test_leave_one_out_drops_the_row_s_own_solver():
    frame = pd.DataFrame({"key": list("abcd"), "problem": "p", "n": 4, "solver": ["x", "x", "y", "z"],
                          "status": "converged", "mission_time": [500.0, 505.0, 510.0, 520.0],
                          "best_known_n": 500.0, "best_known_by": "x seed 0"})
    # x found f_L: without it the best is y's 510 s; y and z keep x's 500 s (its point and best_known_n)
    assert anchors.best_values_without_own(frame, ["problem", "n"], "solver").tolist() == [510.0, 510.0, 500.0,
                                                                                           500.0]
    reference = frame.assign(best_known_n=490.0, best_known_by="reference")
    assert anchors.best_values_without_own(reference, ["problem", "n"], "solver").tolist() == [490.0] * 4
    # an older store without best_known_by: a stored value below every point came from the reference
    unnamed = reference.drop(columns="best_known_by")
    assert anchors.best_values_without_own(unnamed, ["problem", "n"], "solver").tolist() == [490.0] * 4
    alone = frame.assign(solver="x", best_known_by="x seed 0")
    assert anchors.best_values_without_own(alone, ["problem", "n"], "solver").isna().all()


def test_leave_one_out_keeps_the_reference_seeded_optimum_when_a_solver_beat_it():
    """x found f_L = 500 s; the reference-seeded optimum, 503 s, is worse than x's but better than y's 510 s: x is
    judged against 503 s (the reference's value, independent of x), not against y's 510 s."""
    frame = pd.DataFrame({"key": list("abcd"), "problem": "p", "n": 4, "solver": ["x", "x", "y", "z"],
                          "status": "converged", "mission_time": [500.0, 505.0, 510.0, 520.0],
                          "best_known_n": 500.0, "best_known_by": "x seed 0", "reference_seeded": 503.0})
    assert anchors.best_values_without_own(frame, ["problem", "n"], "solver").tolist() == [503.0, 503.0, 500.0,
                                                                                           500.0]
