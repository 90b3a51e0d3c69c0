"""Table 2, the status counts and the per-terrain best-known check, on the synthetic store's known numbers."""
import numpy as np
import pandas as pd
import pytest

from roverbench.reports import Options, load_store
from roverbench.reports.data.numbers import sig, spread
from roverbench.reports.sections import success_by_terrain
from roverbench.reports.sections.best_known import best_known_check
from roverbench.reports.sections.tables import status_table, table2
from roverbench.reports.table_io import to_markdown, write_csv
from support.report_store import MULTISTART, PAPER, make_store


def drop_rows(path, query):
    """Remove the runs rows matching `query` from a synthetic store."""
    raw = pd.read_parquet(path / "runs")
    raw.drop(index=raw.query(query).index).to_parquet(path / "runs" / "part-0.parquet", index=False)
    return path


def test_table2_prints_each_terrain_with_few_terrains(tmp_path):
    store = load_store(make_store(tmp_path / "s", traces=False, iterates=False))
    art = table2(store, Options(), tmp_path)
    raw = pd.read_csv(tmp_path / "table2.csv").set_index("solver")
    assert list(raw.index) == [*PAPER, MULTISTART] and art.files == ["table2.csv", "table2.md"]
    sqp = raw.loc["sqp"]
    # N = 6 times: terrain 0 518.5 s, terrain 1 537.5 * 1.02 = 548.25 s (trapped), terrain 2 556.5 s
    assert sqp["mission_time_median"] == pytest.approx(548.25)
    assert sqp["mission_time_q25"] == pytest.approx(533.375) and sqp["mission_time_q75"] == pytest.approx(552.375)
    assert sqp["total_time_median"] == pytest.approx(0.3)           # 0.3 s * N / 6
    # gap to t_ref = straight - 30 - ts: 1.667 %, 3.64 %, 1.55 % on terrains 0, 1, 2: the median is terrain 0's
    assert sqp["gap_median"] == pytest.approx((518.5 - 510.0) / 510.0)
    # gap to f_L: 0 on terrains 0 and 2, 2 % on the trap; the median (0) hides it, the worst does not
    assert sqp["gap_best_median"] == 0.0 and sqp["gap_best_worst"] == pytest.approx(0.02)
    # SA: per terrain the median of its two seeds; on terrain 2 seed 1 is 0.4 % above 556.5 s, so 556.5 * 1.002
    assert raw.loc["sa", "mission_time_q75"] == pytest.approx((548.25 + 556.5 * 1.002) / 2)
    assert raw.loc["sa", "cells"] == 6 and raw.loc[MULTISTART, "gap_best_median"] == 0.0
    # success = the Moré–Wild test at tau = 1e-3: sqp misses terrain 1 (2 % trap); SA passes terrain 0 (1e-5 miss,
    # allowed 1e-3 * (540 - 518.5) s) with both seeds and terrain 2 with seed 0 only
    assert raw.loc["sqp", ["success", "success_rate"]].tolist() == [2, pytest.approx(2 / 3)]
    assert raw.loc["sa", "success"] == 3 and raw.loc[MULTISTART, "success_rate"] == 1.0
    assert raw.loc["sa", "mission_time_worst"] == pytest.approx(556.5 * 1.004)
    # improvement over the straight line 540, 560, 580 s: 21.5, 11.75 (trapped), 23.5 s; the worst is the least
    assert raw.loc["sqp", "improvement_worst"] == pytest.approx(560.0 - 548.25)
    md = (tmp_path / "table2.md").read_text()
    # three terrains: each terrain's value, no interpolated quartiles; a deterministic solver has no hidden worst run
    # budget 500 N; time to target: the final point (no traces), never on the trap; charged: 30 N values and 15 N
    # gradients at 1.5 = 315 at N = 6 (the CSV keeps each count)
    assert ("| sqp | Constrained, SQP | 3,000 (500·N) | 2/3 (67 %) | 518.50 / 548.25 / 556.50 | 21.50 / 11.75 / 23.50 "
            "| 0.30 / 0.30 / 0.30 | 0.30 / never / 0.30 | 315 / 315 / 315 | 1.67 / 3.64 / 1.55 | 0.00 / 2.00 / 0.00 |"
            ) in md
    assert sqp[["nfev_median", "ngev_median", "evals_median", "budget"]].tolist() == [180, 90, 315, 3000]
    assert sqp["time_to_target_worst"] == np.inf and sqp["evals_to_target_median"] == 315
    # SA's two seeds hide a worse run: 556.5 * 1.004 = 558.73 s, 0.40 % above f_L
    assert ("| sa (ours) | Simulated Annealing (simulannealbnd) | 3,000 (500·N) | 3/6 (50 %) | 518.51 / 548.25 / "
            "557.61 (worst 558.73) |") in md
    assert "0.00 / 2.00 / 0.20 (worst 2.00)" in md
    assert "in the order gaussian seed 0 / gaussian seed 1 / gaussian seed 2" in art.caption


def test_table2_with_many_terrains_prints_quartiles_and_the_worst(tmp_path):
    store = load_store(make_store(tmp_path / "s", solvers=["sqp"], ns=[6], terrain_seeds=range(6), traces=False,
                                  iterates=False))
    table2(store, Options(), tmp_path)
    # 518.5 + 19 ts, terrain 1 trapped at 548.25: sorted 518.5, 548.25, 556.5, 575.5, 594.5, 613.5
    # median 566, q25 548.25 + 0.25 * 8.25 = 550.31, q75 575.5 + 0.75 * 19 = 589.75
    assert "| 566.00 [550.31, 589.75] (worst 613.50) |" in (tmp_path / "table2.md").read_text()


def test_table2_keeps_every_solver_and_counts_infeasible_as_failure(tmp_path):
    path = make_store(tmp_path / "s", solvers=["sqp", "quasi-newton"], failed={("quasi-newton", 0, 6, 0): "infeasible"},
                      traces=False, iterates=False)
    store = load_store(drop_rows(path, "solver == 'sqp' and n == 6"))
    art = table2(store, Options(), tmp_path)
    assert "sqp has no cell at N = 6 (it ran at N = 3, 10)" in art.note
    md = (tmp_path / "table2.md").read_text()
    assert "| sqp | Constrained, SQP | – | not run at N = 6 |" in md
    # the infeasible 523.69 s is faster than nothing: it is no value and no success
    assert "| quasi-newton | Unconstrained, Quasi-Newton | 3,000 (500·N) | 1/3 (33 %) | – / 548.25 / 556.50 |" in md


def test_table2_falls_back_to_nearest_n_and_notes_missing_reference(tmp_path):
    store = load_store(make_store(tmp_path / "s", ns=[4, 8], reference=False, traces=False, iterates=False))
    art = table2(store, Options(), tmp_path)
    assert "the table is at N = 4" in art.note and "gap to t_ref column is empty" in art.note
    assert pd.read_csv(tmp_path / "table2.csv")["gap_median"].isna().all()


def test_best_known_check_covers_every_solver(tmp_path):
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
    # a solver outside the paper's five has its column too
    assert raw[f"{MULTISTART}_reached"].all() and raw["solvers_reached"].tolist() == [6, 1, 5]
    assert "On 1 of 3 terrains every paper scheme reached" in art.caption
    assert "On 1 they agreed with each other yet all missed it, by up to 2.00 %" in art.caption
    md = (tmp_path / "best_known_check.md").read_text()
    header = (f"| Terrain | Best-known f_L [s] | f_L found by | {' | '.join(PAPER)} | {MULTISTART} | Paper's schemes "
              "| Every solver |")
    assert header in md and "| gaussian seed 1 | 537.50 | the polish of the reference path | +2.00 % (10.8 s) |" in md
    assert raw["f_L_by"].tolist() == ["reference"] * 3
    assert "| reached | 4 of 5 reached | 5 of 6 reached |" in md


def test_best_known_check_says_why_a_cell_is_empty(tmp_path):
    path = make_store(tmp_path / "s", solvers=["sqp", "sa"], ns=[6], failed={("sqp", 0, 6, 0): "timeout"},
                      traces=False, iterates=False)
    store = load_store(drop_rows(path, "solver == 'sa' and terrain_seed == 2"))
    best_known_check(store, Options(), tmp_path)
    md = (tmp_path / "best_known_check.md").read_text()
    assert "| gaussian seed 0 | 518.50 | the polish of the reference path | no feasible result (timeout) | reached |" \
        in md
    assert "| gaussian seed 2 | 556.50 | the polish of the reference path | reached | not run |" in md


def test_best_known_check_without_paper_schemes_or_reference(tmp_path):
    store = load_store(make_store(tmp_path / "s", solvers=[MULTISTART], ns=[6], reference=False,
                                  traces=False, iterates=False))
    art = best_known_check(store, Options(), tmp_path)
    assert "none of the paper's five schemes" in art.note and "no best-known values" in art.note
    assert "no global solver" not in art.note
    assert pd.read_csv(tmp_path / "best_known_check.csv")["all_reached"].all()
    # without a global solver f_L can only come from the solvers shown, unless the reference's polish found it
    paper_only = load_store(make_store(tmp_path / "p", solvers=PAPER, ns=[6], reference=False, traces=False,
                                       iterates=False))
    art = best_known_check(paper_only, Options(), tmp_path)
    assert "no global solver (multistart, reference-polish) ran" in art.note
    assert "On 3 of 3 terrain and N pairs the best path known was found by one of the solvers ranked here " \
        "(interior-point on 3)" in art.caption
    assert pd.read_csv(tmp_path / "best_known_check.csv")["f_L_by"].tolist() == ["interior-point seed 0"] * 3
    polished = load_store(make_store(tmp_path / "q", solvers=PAPER, ns=[6], traces=False, iterates=False))
    assert "no global solver" not in best_known_check(polished, Options(), tmp_path).note


def test_status_counts_show_every_failure(tmp_path):
    failed = {("sqp", 2, 10, 0): "error", ("sa", 0, 3, 1): "timeout", ("active-set", 0, 6, 0): "infeasible",
              ("sa", 1, 6, 0): "budget", ("quasi-newton", 1, 3, 0): "limit"}
    store = load_store(make_store(tmp_path / "s", failed=failed, traces=False, iterates=False))
    status_table(store, Options(), tmp_path)
    counts = pd.read_csv(tmp_path / "status_counts.csv").set_index("solver")
    assert list(counts.columns[:6]) == ["converged", "limit", "budget", "infeasible", "error", "timeout"]
    assert counts.loc["quasi-newton", ["converged", "limit", "total"]].tolist() == [8, 1, 9]
    assert counts.loc["sqp", ["converged", "error", "no value", "total"]].tolist() == [8, 1, 1, 9]
    assert counts.loc["sa", ["converged", "budget", "timeout", "no value", "total"]].tolist() == [16, 1, 1, 1, 18]
    assert counts.loc["active-set", ["converged", "infeasible", "no value"]].tolist() == [8, 1, 0]
    assert counts["total"].sum() == 63


def test_numbers_are_rounded_to_meaning():
    assert [sig(v) for v in (0.012345, 3.456, 62.107485843999996, 1234.5, 0.0)] == ["0.012", "3.5", "62", "1234", "0"]
    assert spread([1.0, np.nan], sig) == "1.0 / –"
    assert spread([1.0, 2.0, 3.0, 4.0, 5.0], sig) == "3.0 [2.0, 4.0]" and spread([np.nan], sig) == "–"


def test_markdown_escapes_pipes_and_blanks_nan():
    md = to_markdown(pd.DataFrame({"a": ["x|y"], "b": [np.nan]}))
    assert md == "| a | b |\n|---|---|\n| x\\|y |  |\n"


def test_success_by_terrain_counts_every_n_and_seed_per_terrain(tmp_path):
    """By the synthetic store's misses at every N: terrain 1 traps the paper schemes (sa included) 2 % above f_L,
    sa's seed 1 ends 0.4 % above it on terrain 2 (allowed: 1e-3 of the 23.5 s gap), multistart reaches it on all."""
    store = load_store(make_store(tmp_path / "s", traces=False, iterates=False))
    art = success_by_terrain.table(store, Options(), tmp_path)
    raw = pd.read_csv(tmp_path / "success_by_terrain.csv").set_index(["terrain", "solver"])
    assert raw.loc[("gaussian seed 0", "sa"), ["success", "judged"]].tolist() == [6, 6]
    assert raw.loc[("gaussian seed 1", "sa"), ["success", "judged"]].tolist() == [0, 6]
    assert raw.loc[("gaussian seed 2", "sa"), ["success", "judged"]].tolist() == [3, 6]
    assert raw.loc[("gaussian seed 1", "sqp"), "success_rate"] == 0.0
    assert raw.loc[("gaussian seed 1", MULTISTART), "success_rate"] == 1.0
    md = (tmp_path / "success_by_terrain.md").read_text()
    assert "| gaussian seed 2 | " + "3/3 (100 %) | " * 4 + "3/6 (50 %) | 3/3 (100 %) |" in md
    assert art.files == ["success_by_terrain.csv", "success_by_terrain.md"]


def test_a_table_arrow_cannot_type_is_written_by_pandas(tmp_path):
    """A column mixing numbers and text (arrow has no type for it) still makes a CSV that reads back the same."""
    frame = pd.DataFrame({"solver": ["sqp", "sa"], "value": [1.5, "none yet"], "reached": [True, False]})
    write_csv(frame, tmp_path / "mixed.csv")
    back = pd.read_csv(tmp_path / "mixed.csv")
    assert back["value"].tolist() == ["1.5", "none yet"] and back["reached"].tolist() == [True, False]
