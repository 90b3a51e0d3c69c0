"""What verdicts are judged against: a feasible start where the straight line crosses a zone, who found f_L,
leave-one-out, failed runs as misses, reference users ranked apart; numbers from the hand-made stores."""
import pandas as pd
import pytest

from roverbench.reports import Options, load_store
from roverbench.reports.data.aggregate import converged, more_wild_target, usable
from roverbench.reports.data.targets import for_options
from roverbench.reports.sections.best_known import best_known_check
from roverbench.reports.sections.class_sections import class_table
from roverbench.reports.sections.findings import findings
from roverbench.reports.sections.tables import table2
from roverbench.reports.sections.targets_table import targets_table
from support.report_store import MULTISTART, crossed_store, make_store

# crossed_store: terrain 5's straight line (548.22 s) crosses three zones; the largest first feasible value of its
# runs is COBYLA's 640 s and f_L = 574.46 s (sa seed 0): target 574.46 + 1e-3 (640 - 574.46) = 574.52554 s.
# Terrain 6: straight line 560 s feasible, f_L 540 s (the reference's polish): target 540 + 1e-3 * 20 = 540.02 s.
PASSED = {"sa|5|0": True, "sa|5|1": False, "sqp|5|0": False, "COBYLA|5|0": True,
          "sa|6|0": True, "sa|6|1": False, "sqp|6|0": True, "COBYLA|6|0": False}


@pytest.fixture(scope="module")
def crossed(tmp_path_factory):
    return load_store(crossed_store(tmp_path_factory.mktemp("c") / "s"))


def by_key(store, values):
    return dict(zip(store.runs["key"], values))


def test_the_start_is_feasible_where_the_straight_line_crosses_a_zone(crossed):
    runs = crossed.runs.set_index("key")
    assert runs.loc["sa|5|0", ["f0", "anchor"]].tolist() == [640.0, "first feasible points"]
    assert runs.loc["sa|6|0", ["f0", "anchor"]].tolist() == [560.0, "straight line"]
    targets = by_key(crossed, more_wild_target(crossed.runs, 1e-3))
    assert targets["sqp|5|0"] == pytest.approx(574.52554) and targets["sqp|6|0"] == pytest.approx(540.02)
    # the run that set f_L succeeds (measured from the straight line with f_L capped at it, nobody would)
    assert by_key(crossed, converged(crossed.runs, 1e-3)) == PASSED


def test_the_report_names_each_terrain_s_anchor_and_who_found_f_l(crossed, tmp_path):
    art = targets_table(crossed, Options(), tmp_path)
    md = (tmp_path / "targets.md").read_text()
    assert ("| gaussian seed 5 + 3 zones | 4 | not feasible | 640.00 | the slowest first feasible point of the runs | "
            "574.46 | sa seed 0 | 574.526 | 0.0655 |") in md
    assert ("| gaussian seed 6 | 4 | feasible | 560.00 | the straight line | 540.00 | the polish of the reference "
            "path | 540.020 | 0.02 |") in md
    assert "(sa on 1)" in art.caption
    lines = findings(crossed, Options())[1]
    assert ("On 1 of 2 terrain and N pairs the straight line is not a feasible path (it crosses a keep-out zone or a "
            "slope too steep): gaussian seed 5 + 3 zones (N = 4). There a run's progress is measured from the slowest "
            "first feasible path the solvers found there instead of from the straight line.") in lines
    [success] = [line for line in lines if line.startswith("Success")]
    # 2 of 4 sa runs, 1 of 2 each for sqp and COBYLA (PASSED); f_L of terrain 5 is sa's own point: the caveat says so
    assert "fails): sqp 50 %, sa 50 %, COBYLA 50 %. On 1 of 2 terrain and N pairs the best path known was found by " \
        "one of the solvers ranked here (sa on 1), not by an independent method" in success


def test_leave_one_out_judges_a_solver_without_its_own_points(crossed, tmp_path):
    alone = for_options(crossed, Options(leave_one_out=True))
    runs = alone.runs.set_index("key")
    # sa found terrain 5's f_L itself: without its points the best is COBYLA's 574.52 s, target 574.52 + 1e-3
    # (640 - 574.52) = 574.58548 s, which sa seed 1 (574.55 s) reaches; the others keep sa's 574.46 s
    assert runs.loc["sa|5|1", "f_L"] == 574.52 and runs.loc["sqp|5|0", "f_L"] == 574.46
    assert by_key(alone, more_wild_target(alone.runs, 1e-3))["sa|5|1"] == pytest.approx(574.58548)
    # terrain 6's f_L is the reference's: nobody's own, the same for everyone
    assert set(runs.loc[runs["terrain_seed"] == 6, "f_L"]) == {540.0}
    assert by_key(alone, converged(alone.runs, 1e-3)) == {**PASSED, "sa|5|1": True}
    [success] = [line for line in findings(alone, Options(leave_one_out=True))[1] if line.startswith("Success")]
    assert "without its own runs" in success and "sa 75 %, sqp 50 %, COBYLA 50 %" in success
    assert "leave-one-out" in alone.notes[-1] and for_options(alone, Options()).runs["f_L"].equals(crossed.runs["f_L"])
    table2(alone, Options(leave_one_out=True), tmp_path)
    assert pd.read_csv(tmp_path / "table2.csv").set_index("solver").loc["sa", "success"] == 3


def test_a_solver_alone_is_judged_against_itself_unless_left_out(tmp_path):
    store = load_store(make_store(tmp_path / "s", solvers=["sqp"], ns=[6], reference=False, traces=False,
                                  iterates=False))
    [success] = [line for line in findings(store, Options())[1] if line.startswith("Success")]
    # without a reference f_L is sqp's own result: 100 %, and the finding says what that proves
    assert "fails): sqp 100 %. On 3 of 3 terrain and N pairs the best path known was found by one of the solvers " \
        "ranked here (sqp on 3)" in success and "proves no optimum" in success
    alone = for_options(store, Options(leave_one_out=True))
    [success] = [line for line in findings(alone, Options(leave_one_out=True))[1] if line.startswith("Success")]
    assert "sqp (no other result to judge it against)" in success
    table2(alone, Options(leave_one_out=True), tmp_path)
    assert "| no other result to judge it against |" in (tmp_path / "table2.md").read_text()


def test_an_infeasible_or_failed_run_is_a_miss_everywhere(tmp_path):
    path = make_store(tmp_path / "s", solvers=["sqp", "sa"], ns=[6], failed={("sa", 2, 6, 1): "infeasible"},
                      traces=False, iterates=False)
    raw = pd.read_parquet(path / "runs")
    raw.loc[raw["key"] == "sqp|0|6|0", "status"] = "error"       # it raised, yet its 518.5 s point is feasible
    raw.to_parquet(path / "runs" / "part-0.parquet", index=False)
    store = load_store(path)
    ok = by_key(store, usable(store.runs))
    assert not ok["sqp|0|6|0"] and not ok["sa|2|6|1"] and ok["sa|2|6|0"]
    assert not by_key(store, converged(store.runs, 1e-3))["sqp|0|6|0"]
    best_known_check(store, Options(), tmp_path)
    md = (tmp_path / "best_known_check.md").read_text()
    # terrain 2: sa seed 0 reached f_L, seed 1 ended off the map (infeasible): the median of 556.5 s and
    # "never" is a miss (its feasible seed alone would have read "reached")
    assert "| gaussian seed 2 | 556.50 | the polish of the reference path | reached | missed: 1 of 2 runs failed, " \
        "the others +0.00 % |" in md
    assert "| gaussian seed 0 | 518.50 | the polish of the reference path | no feasible result (error) |" in md
    lines = findings(store, Options())[1]
    assert any("sa ends more than 0.1 % slower" in line and "gaussian seed 2 (1 of 2 runs failed, the others +0 %)"
               in line for line in lines)
    class_table(store, "smooth", Options(), tmp_path)
    classes = pd.read_csv(tmp_path / "class_smooth.csv").set_index("solver")
    # sqp: terrain 2 at f_L passes, terrain 1 (the 2 % trap) and its error on terrain 0 fail
    assert classes.loc["sqp", "success"] == 1


def test_solvers_given_the_reference_are_ranked_apart_and_pay_for_it(tmp_path):
    path = make_store(tmp_path / "s", solvers=["quasi-newton", MULTISTART], ns=[6], traces=False, iterates=False)
    raw = pd.read_parquet(path / "runs")
    given = raw["solver"] == MULTISTART
    raw.loc[given, "uses_reference"], raw.loc[given, "reference_time"] = True, 1.0
    raw.to_parquet(path / "runs" / "part-0.parquet", index=False)
    store = load_store(path)
    lines = findings(store, Options())[1]
    [success] = [line for line in lines if line.startswith("Success")]
    assert success.endswith("fails): quasi-newton 67 %. Solvers given the continuous reference path, ranked apart "
                            f"because they start from another method's answer: {MULTISTART} 100 %.")
    [speed] = [line for line in lines if line.startswith("Speed")]
    # multistart's 0.8 s solve plus its 1 s reference
    assert speed == ("Speed at N = 6 waypoints (median computation time per solve, in processor time where a worker "
                     "shared its core): quasi-newton takes 0.10 s. "
                     "Solvers given the continuous reference path, ranked apart because they start from another "
                     f"method's answer (their time includes computing it): {MULTISTART} 1.8 s.")
    table2(store, Options(), tmp_path)
    raw2 = pd.read_csv(tmp_path / "table2.csv").set_index("solver")
    assert raw2.loc[MULTISTART, "total_time_median"] == pytest.approx(1.8)
    assert f"| {MULTISTART} (given the reference) |" in (tmp_path / "table2.md").read_text()
