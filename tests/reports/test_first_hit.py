"""First-hit costs from the traces: a hand-made store whose every first hit is computed by hand below."""

import numpy as np
import pandas as pd
import pytest

from roverbench.reports import Options, load_store
from roverbench.reports.data.first_hit import (
    PRECISIONS,
    first_hits,
    grad_cost,
    more_wild_targets,
    precision_targets,
    records,
    run_order,
)
from support.first_hit import first_hit_store


def hits_of(store, targets, g):
    return first_hits(records(store, g), targets).set_index(["key", "target"])


def test_more_wild_first_hit_is_the_first_record_below_the_target(tmp_path):
    store = load_store(first_hit_store(tmp_path / "s"))
    hits = hits_of(store, more_wild_targets(store.runs, 1e-3), grad_cost(store, Options()))
    evals = hits["evals"].droplevel("target")
    # target 500 + 1e-3 (600 - 500) = 500.1 s (490.11 s at N = 9); g = 1.5 from meta.json
    assert evals["da0"] == 300 + 1.5 * 20           # 500.04 s at nfev 300, ngev 20: not its final 12000
    assert evals["da1"] == 12000 + 1.5 * 300        # its trace stops at 501 s: its final point counts
    assert evals["qn"] == 40 + 1.5 * 40 and evals["qn9"] == 60 + 1.5 * 50
    assert evals["rp"] == 10 + 1.5 * 5
    wall = hits["wall"].droplevel("target")
    assert wall["da0"] == 0.3 and wall["da1"] == 12.0 and wall["qn"] == 0.04
    assert wall["rp"] == pytest.approx(0.01 + 3.0)  # the reference's 3 s go to the wall time of its user


def test_precision_targets_and_unreached_ones(tmp_path):
    store = load_store(first_hit_store(tmp_path / "s"))
    hits = hits_of(store, precision_targets(store.runs), 1.5)
    assert len(hits) == 5 * 7 and PRECISIONS[0] == 0.1 and PRECISIONS[-1] == pytest.approx(1e-7)
    # f_L + ε (f(x0) − f_L) = 500 + ε 100: 510, 501, 500.1, 500.01, 500.001, ... s (the start, 600 s, reaches none)
    assert hits.loc["da0", "evals"].tolist() == [330.0, 330.0, 330.0] + [9600.0] * 4   # 500.04 s, then 500 s
    assert hits.loc["da1", "evals"].tolist() == [4150.0, 4150.0] + [12450.0] * 5       # 501 s, then its final point
    assert hits.loc["qn", "evals"].tolist() == [50.0, 100.0, 100.0] + [np.inf] * 4     # 510 s, then 500.02 s
    assert hits.loc["qn9", "evals"].tolist() == [135.0] * 7                             # 490 + ε 110: 490 s at once


def test_grad_cost_from_meta_from_options_and_by_default(tmp_path):
    store = load_store(first_hit_store(tmp_path / "a"))
    assert grad_cost(store, Options()) == 1.5 and grad_cost(store, Options(grad_cost=2.0)) == 2.0
    target = more_wild_targets(store.runs, 1e-3)
    assert hits_of(store, target, 2.0).loc[("da0", 1e-3), "evals"] == 300 + 2.0 * 20
    bare = load_store(first_hit_store(tmp_path / "b", grad_cost=None))
    assert grad_cost(bare, Options()) == 1.0
    assert any("meta.json has no grad_cost" in note for note in bare.notes)
    assert hits_of(bare, more_wild_targets(bare.runs, 1e-3), 1.0).loc[("da0", 1e-3), "evals"] == 320.0
    odd = load_store(first_hit_store(tmp_path / "c", grad_cost="fast"))
    assert grad_cost(odd, Options()) == 1.0 and any("unusable grad_cost 'fast'" in note for note in odd.notes)


def test_forward_differences_and_infeasible_final_points(tmp_path):
    changes = {"qn": {"gradient": "fd"}, "qn9": {"gradient": "fd"}, "da1": {"status": "infeasible"}}
    store = load_store(first_hit_store(tmp_path / "s", **changes))
    evals = hits_of(store, more_wild_targets(store.runs, 1e-3), 1.5)["evals"].droplevel("target")
    assert evals["qn"] == 40.0                  # fd gradients are nfev already: no charge on top
    assert evals["da1"] == np.inf               # an infeasible final point reaches nothing


def test_older_traces_take_n_and_seed_from_runs_and_count_no_gradients(tmp_path):
    store = load_store(first_hit_store(tmp_path / "s", legacy_traces=True))
    assert "the traces have no ngev (an older store): gradient evaluations before a first hit count as 0" in store.notes
    assert store.traces.groupby("key")["n"].first().to_dict() == {"da0": 4, "da1": 4, "qn": 4, "qn9": 9, "rp": 4}
    evals = hits_of(store, more_wild_targets(store.runs, 1e-3), 1.5)["evals"].droplevel("target")
    assert evals["da0"] == 300.0 and evals["da1"] == 12000 + 1.5 * 300   # the final point keeps its runs ngev


def test_a_failed_run_reaches_no_target_whatever_its_trace_passed(tmp_path):
    from roverbench.reports.data.first_hit import run_hits
    store = load_store(first_hit_store(tmp_path / "s", da0={"status": "timeout"}))
    hits = run_hits(store, Options(), more_wild_targets(store.runs, 1e-3)).set_index("key")
    # da0's trace passed 500.1 s at 330 evaluations, but the run timed out: a miss in every verdict
    assert hits.loc["da0", "evals"] == np.inf and hits.loc["da1", "evals"] == 12000 + 1.5 * 300
    # its trace still draws its anytime curve
    assert hits_of(store, more_wild_targets(store.runs, 1e-3), 1.5).loc[("da0", 1e-3), "evals"] == 330.0


def test_a_first_hit_is_the_earliest_record_at_or_below_the_target_even_after_a_worse_final_point():
    """A run whose returned point (evals 30) is worse than its best record (evals 20): a target between the two is
    first hit at 20, not 30; wall time is taken as its own least; a target never reached is inf."""
    recs = pd.DataFrame({"key": ["a", "a", "a", "b"], "evals": [10.0, 20.0, 30.0, 5.0], "wall": [1.0, 2.0, 3.0, 0.5],
                         "best_mission_time": [100.0, 90.0, 95.0, 50.0]})
    targets = pd.DataFrame({"key": ["a", "a", "a", "a", "b", "b"], "target": [1, 2, 3, 4, 1, 2],
                            "f_target": [100.0, 96.0, 90.0, 89.0, 50.0, np.nan]})
    hits = first_hits(recs, targets)
    assert hits["evals"].tolist() == [10.0, 20.0, 20.0, np.inf, 5.0, np.inf]
    assert hits["wall"].tolist() == [1.0, 2.0, 2.0, np.inf, 0.5, np.inf]
    assert hits[["key", "target", "f_target"]].equals(targets)


def test_records_out_of_order_are_ranked_by_run_then_cost():
    """Runs stored apart and records stored out of cost order come out grouped by run, each in rising cost (NaN
    last), as a full lexicographic sort orders them."""
    run = np.array([2, 0, 0, 2, 1, 0, 1, 2])
    cost = np.array([5.0, 1.0, 3.0, 1.0, np.nan, 2.0, 0.5, 7.0])
    order = run_order(run, cost)
    assert order.tolist() == np.lexsort((cost, run)).tolist() == [1, 5, 2, 6, 4, 3, 0, 7]
