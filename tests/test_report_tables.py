"""Table 2, the status counts and the per-terrain best-known check, on the synthetic store's known numbers."""
import numpy as np
import pandas as pd
import pytest
from test_report_store import MULTISTART, PAPER, make_store

from roverbench.reports import Options, load_store
from roverbench.reports.tables import best_known_check, status_table, table2, to_markdown


def test_table2_medians_and_spread_at_n6(tmp_path):
    store = load_store(make_store(tmp_path / "s", traces=False, iterates=False))
    art = table2(store, Options(), tmp_path)
    raw = pd.read_csv(tmp_path / "table2.csv").set_index("solver")
    assert list(raw.index) == [*PAPER, MULTISTART] and art.files == ["table2.csv", "table2.md"]
    sqp = raw.loc["sqp"]
    # N = 6 times: terrain 0 518.5 s, terrain 1 537.5 * 1.02 = 548.25 s (trapped), terrain 2 556.5 s
    assert sqp["mission_time_median"] == pytest.approx(548.25)
    assert sqp["mission_time_q25"] == pytest.approx(533.375)        # halfway between 518.5 and 548.25
    assert sqp["mission_time_q75"] == pytest.approx(552.375)        # halfway between 548.25 and 556.5
    assert sqp["wall_time_median"] == pytest.approx(0.3)            # 0.3 s * N / 6
    # gap to t_ref = straight - 30 - ts: 1.667 %, 3.64 %, 1.55 % on terrains 0, 1, 2: the median is terrain 0's
    assert sqp["gap_median"] == pytest.approx((518.5 - 510.0) / 510.0)
    # SA: per terrain the median of its two seeds; on terrain 2 seed 1 is 0.4 % above 556.5 s, so 556.5 * 1.002
    assert raw.loc["sa", "mission_time_q75"] == pytest.approx((548.25 + 556.5 * 1.002) / 2)
    assert raw.loc["sa", "cells"] == 6 and raw.loc[MULTISTART, "gap_best_median"] == 0.0
    # success = the Moré–Wild test at tau = 1e-3: sqp misses terrain 1 (2 % trap); SA passes terrain 0 (1e-5 miss,
    # allowed 1e-3 * (540 - 518.5) s) with both seeds and terrain 2 with seed 0 only
    assert raw.loc["sqp", ["success", "success_rate"]].tolist() == [2, pytest.approx(2 / 3)]
    assert raw.loc["sa", "success"] == 3 and raw.loc[MULTISTART, "success_rate"] == 1.0
    # the worst run: sqp's terrain 2 (556.5 s); SA's seed 1 on terrain 2, 0.4 % above it
    assert raw.loc["sqp", "mission_time_worst"] == 556.5
    assert raw.loc["sa", "mission_time_worst"] == pytest.approx(556.5 * 1.004)
    # improvement over the straight line 540, 560, 580 s: 21.5, 11.75 (trapped), 23.5 s; the worst is the least
    assert raw.loc["sqp", "improvement_worst"] == pytest.approx(560.0 - 548.25)
    md = (tmp_path / "table2.md").read_text()
    assert "| sqp | Constrained, SQP | 2/3 | 548.25 [533.38, 552.38] (worst 556.50) |" in md
    assert "| sa (ours) | Simulated Annealing (simulannealbnd) | 3/6 |" in md and "| ok" not in md


def test_table2_falls_back_to_nearest_n_and_notes_missing_reference(tmp_path):
    store = load_store(make_store(tmp_path / "s", ns=[4, 8], reference=False, traces=False, iterates=False))
    art = table2(store, Options(), tmp_path)
    assert "the table is at N = 4" in art.note and "gap column is empty" in art.note
    assert pd.read_csv(tmp_path / "table2.csv")["gap_median"].isna().all()


def test_best_known_check_says_who_reached_and_by_how_much(tmp_path):
    store = load_store(make_store(tmp_path / "s", traces=False, iterates=False))
    art = best_known_check(store, Options(), tmp_path)
    raw = pd.read_csv(tmp_path / "best_known_check.csv")
    assert list(raw["terrain"]) == ["gaussian seed 0", "gaussian seed 1", "gaussian seed 2"]
    assert list(raw["all_reached"]) == [True, False, False]
    assert list(raw["schemes_agree"]) == [True, True, False]
    # terrain 1: the five schemes agree on a basin 2 % above the best-known 537.5 s (found by multistart)
    assert raw.loc[1, "sqp_miss_pct"] == pytest.approx(2.0) and raw.loc[1, "f_L"] == 537.5
    # terrain 2: SA's median over its seeds (0 and 0.4 %) misses by 0.2 % > the 0.1 % tolerance
    assert raw.loc[2, "sa_miss_pct"] == pytest.approx(0.2) and not raw.loc[2, "sa_reached"]
    assert MULTISTART not in "".join(raw.columns)
    assert "On 1 of 3 terrains every scheme reached" in art.caption
    assert "On 1 the schemes agreed with each other yet all missed it, by up to 2.00 %" in art.caption
    md = (tmp_path / "best_known_check.md").read_text()
    assert "| gaussian seed 1 | 537.50 | +2.00 % (10.8 s) |" in md and "| 4 of 5 reached |" in md


def test_best_known_check_without_paper_schemes_or_reference(tmp_path):
    store = load_store(make_store(tmp_path / "s", solvers=[MULTISTART], ns=[6], reference=False,
                                  traces=False, iterates=False))
    art = best_known_check(store, Options(), tmp_path)
    assert "none of the paper's five schemes" in art.note and "no best_known_n" in art.note
    assert "no global-family solver" not in art.note
    assert pd.read_csv(tmp_path / "best_known_check.csv")["all_reached"].all()
    paper_only = load_store(make_store(tmp_path / "p", solvers=PAPER, ns=[6], traces=False, iterates=False))
    assert "no global-family solver (multistart, reference-polish) ran" in best_known_check(
        paper_only, Options(), tmp_path).note


def test_status_counts_show_every_failure(tmp_path):
    failed = {("sqp", 2, 10, 0): "error", ("sa", 0, 3, 1): "timeout", ("active-set", 0, 6, 0): "infeasible",
              ("sa", 1, 6, 0): "budget"}
    store = load_store(make_store(tmp_path / "s", failed=failed, traces=False, iterates=False))
    status_table(store, Options(), tmp_path)
    counts = pd.read_csv(tmp_path / "status_counts.csv").set_index("solver")
    assert list(counts.columns[:5]) == ["converged", "budget", "infeasible", "error", "timeout"]
    assert counts.loc["sqp", ["converged", "error", "no value", "total"]].tolist() == [8, 1, 1, 9]
    assert counts.loc["sa", ["converged", "budget", "timeout", "no value", "total"]].tolist() == [16, 1, 1, 1, 18]
    assert counts.loc["active-set", ["converged", "infeasible", "no value"]].tolist() == [8, 1, 0]
    assert counts["total"].sum() == 63


def test_markdown_escapes_pipes_and_blanks_nan():
    md = to_markdown(pd.DataFrame({"a": ["x|y"], "b": [np.nan]}))
    assert md == "| a | b |\n|---|---|\n| x\\|y |  |\n"
