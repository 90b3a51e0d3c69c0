"""What runs cost and were allowed: budgets in the labels and in Table 2, charged evaluations, the reference's time,
time to target, and runs whose wall time is not the solver's; numbers computed by hand from the synthetic stores."""
import numpy as np
import pandas as pd
import pytest

from roverbench.reports import Options, load_store
from roverbench.reports.sections import timing
from roverbench.reports.sections.findings import findings
from roverbench.reports.sections.profiles import cost_table, profile_hits
from roverbench.reports.sections.tables import table2
from support.first_hit import first_hit_store
from support.report_store import make_store


def rewrite(path, change):
    """Apply `change` to the runs table of a one-part synthetic store."""
    raw = pd.read_parquet(path / "runs")
    change(raw).to_parquet(path / "runs" / "part-0.parquet", index=False)
    return path


def test_a_solver_run_at_two_budgets_is_two_solvers(tmp_path):
    def second_budget(raw):
        sa = raw[raw["solver"] == "sa"]
        # a 6x budget that reaches f_L with both seeds on every terrain but the trap
        more = sa.assign(key=sa["key"] + "|big", budget=3000 * sa["n"],
                         mission_time=np.where(sa["terrain_seed"] == 1, sa["mission_time"], sa["best_known_n"]))
        return pd.concat([raw, more], ignore_index=True)
    store = load_store(rewrite(make_store(tmp_path / "s", solvers=["sqp", "sa"], ns=[6], traces=False,
                                          iterates=False), second_budget))
    assert store.labels == ["sqp", "sa [budget 500·N]", "sa [budget 3000·N]"]
    table2(store, Options(), tmp_path)
    raw = pd.read_csv(tmp_path / "table2.csv").set_index("solver")
    # not pooled: 3 of 6 runs at 500 N (test_tables), 4 of 6 at 3000 N (both seeds on terrains 0 and 2)
    assert raw.loc["sa [budget 500·N]", ["cells", "success", "budget"]].tolist() == [6, 3, 3000]
    assert raw.loc["sa [budget 3000·N]", ["cells", "success", "budget"]].tolist() == [6, 4, 18000]
    md = (tmp_path / "table2.md").read_text()
    assert "| sa [budget 3000·N] | Simulated Annealing (simulannealbnd) | 18,000 (3000·N) | 4/6 (67 %) |" in md
    # the profiles keep each budget's own first hits instead of the better of the two
    costs = cost_table(profile_hits(store, Options()), "evals", store.labels)
    assert np.isinf(costs["sa [budget 500·N]"]).sum() == 3 and np.isinf(costs["sa [budget 3000·N]"]).sum() == 2
    [line] = [f for f in findings(store, Options())[1] if f.startswith("Budgets")]
    assert line.startswith("Budgets differ at N = 6 waypoints: 3,000 (500·N) charged evaluations for sqp and "
                           "sa [budget 500·N]; 18,000 (3000·N) charged evaluations for sa [budget 3000·N]")
    assert line.endswith("sa ran at several budgets, each shown as its own solver.")


def test_table2_and_the_findings_say_when_budgets_differ_between_solvers(tmp_path):
    def paper(raw):
        return raw.assign(budget=np.where(raw["solver"] == "sa", 3000, 500) * raw["n"])
    store = load_store(rewrite(make_store(tmp_path / "s", solvers=["sqp", "sa"], ns=[6], traces=False,
                                          iterates=False), paper))
    assert store.labels == ["sqp", "sa"]                  # one budget each: no label changes
    table2(store, Options(), tmp_path)
    md = (tmp_path / "table2.md").read_text()
    assert "| sqp | Constrained, SQP | 3,000 (500·N) |" in md and "| sa (ours) | Simulated Annealing " \
        "(simulannealbnd) | 18,000 (3000·N) |" in md
    assert any(f.startswith("Budgets differ at N = 6 waypoints: 3,000 (500·N) charged evaluations for sqp; 18,000 "
                            "(3000·N) charged evaluations for sa") for f in findings(store, Options())[1])


def test_evaluations_are_the_charged_total_with_each_count_in_the_csv(tmp_path):
    def constrained(raw):
        sqp = raw["solver"] == "sqp"
        # 180 values, 90 gradients at 0.43, 40 constraint values at 1.2 and 20 Jacobians at 1.91 at N = 6
        return raw.assign(ncev=np.where(sqp, 40, 0), ncgev=np.where(sqp, 20, 0),
                          charged=np.where(sqp, 180 + 0.43 * 90 + 1.2 * 40 + 1.91 * 20, raw["charged"]))
    store = load_store(rewrite(make_store(tmp_path / "s", solvers=["sqp"], ns=[6], traces=False, iterates=False),
                               constrained))
    table2(store, Options(), tmp_path)
    sqp = pd.read_csv(tmp_path / "table2.csv").set_index("solver").loc["sqp"]
    assert sqp["evals_median"] == pytest.approx(304.9)
    assert sqp[["nfev_median", "ngev_median", "ncev_median", "ncgev_median"]].tolist() == [180, 90, 40, 20]
    assert "| 305 / 305 / 305 |" in (tmp_path / "table2.md").read_text()


def test_an_older_store_is_charged_nfev_plus_g_ngev_with_a_note(tmp_path):
    store = load_store(rewrite(make_store(tmp_path / "s", solvers=["sqp"], ns=[6], traces=False, iterates=False),
                               lambda raw: raw.assign(charged=np.nan)))
    assert any("3 run or trace row(s) have no charged evaluation count" in note for note in store.notes)
    table2(store, Options(grad_cost=2.0), tmp_path)
    # 180 values + 2.0 x 90 gradients
    assert pd.read_csv(tmp_path / "table2.csv").set_index("solver").loc["sqp", "evals_median"] == 360.0


def test_time_to_target_beside_time_to_stop_with_the_reference_s_time(tmp_path):
    store = load_store(first_hit_store(tmp_path / "s"))
    table2(store, Options(paths_n=4), tmp_path)
    raw = pd.read_csv(tmp_path / "table2.csv").set_index("solver")
    # dual_annealing stops at 12 s on both seeds, but seed 0 reached 500.1 s at 0.3 s and seed 1 by its final point
    assert raw.loc["dual_annealing", ["total_time_median", "time_to_target_median"]].tolist() == \
        pytest.approx([12.0, (0.3 + 12.0) / 2])
    # reference-polish: its 0.02 s solve and the 3 s reference; first hit at 0.01 s + 3 s
    assert raw.loc["reference-polish", ["total_time_median", "time_to_target_median"]].tolist() == \
        pytest.approx([3.02, 3.01])
    # quasi-newton reached 500.02 s (within the target) at 0.04 s of its 0.05 s
    assert raw.loc["quasi-newton", ["total_time_median", "time_to_target_median"]].tolist() == [0.05, 0.04]
    assert "| 0.050 | 0.040 |" in (tmp_path / "table2.md").read_text()


def test_runs_whose_wall_time_is_not_the_solver_s_are_flagged(tmp_path):
    def waited(raw):
        slow = raw["key"] == "sqp|1|6|0"
        return raw.assign(wall_time=np.where(slow, 3.0 * raw["cpu_time"], raw["wall_time"]))
    store = load_store(rewrite(make_store(tmp_path / "s", solvers=["sqp", "sa"], ns=[6], traces=False,
                                          iterates=False), waited))
    # sa seed 1 takes 0.1 s more wall than its 2 s of CPU (1.05x): not flagged; sqp's 0.9 s for 0.3 s is
    [art] = timing.artifacts(store, Options(), tmp_path)
    flagged = pd.read_csv(tmp_path / "wall_vs_cpu.csv")
    assert flagged[["solver", "terrain", "ratio"]].values.tolist() == [["sqp", "gaussian seed 1", pytest.approx(3.0)]]
    assert art.title == "Runs whose time is not the solver's (1 of 9)"
    assert any(f.startswith("1 of 9 runs took more than 1.5× their processor time in wall time (sqp;")
               for f in findings(store, Options())[1])
    assert timing.artifacts(load_store(make_store(tmp_path / "t", solvers=["sqp"], ns=[6], traces=False,
                                                  iterates=False)), Options(), tmp_path) == []
