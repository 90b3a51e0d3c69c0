"""`roverbench compare` on synthetic stores: clean when identical, each planted regression caught and named."""
import json

import numpy as np
import pandas as pd
import pytest

from roverbench.bench.cli.main import main
from roverbench.bench.compare.comparison import compare_dirs
from support.compare_runs import DETERMINISTIC, SEEDS, STOCHASTIC, TIMES, make_runs, write_runs


@pytest.fixture
def stores(tmp_path):
    """(baseline dir, a function writing a modified copy of its runs as the current store)."""
    base_runs = make_runs()
    baseline = write_runs(tmp_path / "baseline", base_runs)

    def current(modify=lambda runs: runs):
        return write_runs(tmp_path / "current", modify(base_runs.copy()))
    return baseline, current


def run_cli(capsys, *argv):
    code = main(["compare", *map(str, argv)])
    return code, capsys.readouterr()


def first_key(runs, solver=DETERMINISTIC[0]):
    return runs.loc[runs["solver"] == solver, "key"].iloc[0]


def scaled(factor, key=None, solver=None, columns="mission_time"):
    """A store modifier multiplying `columns` by `factor` in the cell `key`, else every cell of `solver`
    (every cell when both are None)."""
    def modify(runs):
        at = runs.index
        if key is not None:
            at = runs["key"] == key
        elif solver is not None:
            at = runs["solver"] == solver
        runs.loc[at, columns] *= factor
        return runs
    return modify


def test_identical_stores_compare_clean(stores, capsys):
    baseline, current = stores
    code, out = run_cli(capsys, baseline, current())
    assert code == 0
    assert "verdict: clean" in out.out and "REGRESSIONS" not in out.out


def test_json_form_of_a_clean_comparison(stores, capsys):
    baseline, current = stores
    code, out = run_cli(capsys, baseline, current(), "--json")
    document = json.loads(out.out)
    assert code == 0 and document["verdict"] == "clean" and document["regressions"] == []
    assert document["counts"] == {"baseline": 42, "current": 42, "matched": 42}
    assert document["overall"]["speed_ratio"] == pytest.approx(1.0)


def test_one_cell_one_percent_slower_mission_is_named(stores, capsys):
    baseline, current = stores
    key = first_key(make_runs())
    code, out = run_cli(capsys, baseline, current(scaled(1.01, key)), "--json")
    [finding] = json.loads(out.out)["regressions"]
    assert code == 1
    assert (finding["check"], finding["solver"], finding["keys"]) == ("quality", "scipy:SLSQP", [key])
    assert finding["change"] == pytest.approx(0.01)


def test_text_report_names_the_cell_key_and_change(stores, capsys):
    baseline, current = stores
    key = first_key(make_runs())
    code, out = run_cli(capsys, baseline, current(scaled(1.01, key)))
    line = next(line for line in out.out.splitlines() if key in line)
    assert code == 1 and "REGRESSIONS (1)" in out.out and "verdict: REGRESSED (1 regression)" in out.out
    assert "quality" in line and "+1.000%" in line and "gaussian t=0 n=4 exact seed=0" in line


def test_a_change_below_rtol_is_clean(stores, capsys):
    baseline, current = stores
    key = first_key(make_runs())
    assert run_cli(capsys, baseline, current(scaled(1 + 1e-9, key)))[0] == 0


def test_status_ok_to_error_is_named(stores, capsys):
    baseline, current = stores
    key = first_key(make_runs(), "nlopt:LN_COBYLA")

    def broken(runs):
        at = runs["key"] == key
        runs.loc[at, ["status", "message", "mission_time"]] = ["error", "ZeroDivisionError: boom", np.nan]
        return runs
    code, out = run_cli(capsys, baseline, current(broken), "--json")
    [finding] = json.loads(out.out)["regressions"]
    assert code == 1
    assert (finding["check"], finding["keys"], finding["baseline"], finding["current"]) == (
        "status", [key], "converged", "error")
    assert "boom" in finding["detail"]


def test_doubled_evaluations_in_one_cell_are_named(stores, capsys):
    baseline, current = stores
    key = first_key(make_runs())  # SLSQP: counts both nfev and ngev
    code, out = run_cli(capsys, baseline, current(scaled(2, key, columns=["nfev", "ngev"])), "--json")
    findings = json.loads(out.out)["regressions"]
    assert code == 1
    assert sorted(f["detail"].split()[0] for f in findings) == ["nfev", "ngev"]
    assert all(f["check"] == "cost" and f["keys"] == [key] and f["change"] == 1.0 for f in findings)


def test_json_stays_strict_when_a_count_rises_from_zero(stores, capsys):
    """A change from a baseline count of 0 is infinite: the JSON says null, never the non-standard Infinity."""
    baseline, _ = stores
    key = first_key(make_runs())
    base_runs = make_runs()
    base_runs.loc[base_runs["key"] == key, "ngev"] = 0
    zero = write_runs(baseline.parent / "zero", base_runs)
    code, out = run_cli(capsys, zero, baseline, "--json")

    def refuse(constant):
        raise ValueError(constant)
    findings = json.loads(out.out, parse_constant=refuse)["regressions"]
    assert code == 1 and any(f["keys"] == [key] and f["change"] is None for f in findings)


def test_doubled_evaluations_everywhere_fail_each_deterministic_cell_and_the_stochastic_solver(stores, capsys):
    baseline, current = stores
    code, out = run_cli(capsys, baseline, current(lambda runs: runs.assign(nfev=runs["nfev"] * 2)), "--json")
    document = json.loads(out.out)
    cells = [f for f in document["regressions"] if f["keys"]]
    [seeds] = [f for f in document["regressions"] if not f["keys"]]
    # 12 deterministic cells one by one; the stochastic solver's counts by its seed test.
    assert code == 1 and len(cells) == 12 and document["overall"]["cost_worse"] == 13
    assert (seeds["check"], seeds["solver"], seeds["change"]) == ("cost", STOCHASTIC, pytest.approx(1.0))


def test_every_wall_time_tripled_is_reported_never_failed(stores, capsys):
    # Times from another run are no same-machine A/B: a slowdown is named but never fails the gate.
    baseline, current = stores
    tripled = current(scaled(3, solver=None, columns=TIMES))
    code, out = run_cli(capsys, baseline, tripled, "--json")
    document = json.loads(out.out)
    assert code == 0 and document["regressions"] == []
    # Deterministic solvers have 6 timed cells each, below SOLVER_SPEED_CELLS: only the overall median and
    # the stochastic solver (30 cells) are named.
    assert {f["solver"] for f in document["speed"] if f["regression"]} == {STOCHASTIC, "overall"}
    assert document["overall"]["speed_ratio"] == pytest.approx(3.0)
    text = run_cli(capsys, baseline, tripled)[1].out
    assert "speed, reported (not gated) (2):" in text and "verdict: clean" in text


def test_a_slower_solver_with_few_cells_is_reported_not_gated(stores, capsys):
    baseline, current = stores
    code, out = run_cli(capsys, baseline, current(scaled(3, solver="scipy:SLSQP", columns=TIMES)))
    line = next(line for line in out.out.splitlines() if line.startswith("scipy:SLSQP"))
    assert code == 0 and "3.00x*" in line


def test_a_slower_solver_with_enough_cells_is_named(stores, capsys):
    baseline, current = stores
    slower = scaled(1.6, solver=STOCHASTIC, columns=TIMES)
    code, out = run_cli(capsys, baseline, current(slower), "--json")
    document = json.loads(out.out)
    assert code == 0
    assert [(f["check"], f["solver"]) for f in document["speed"]] == [("speed", STOCHASTIC), ("speed", "overall")]


def test_wall_and_calibration_tripled_is_a_slower_machine_and_passes(stores, capsys):
    baseline, current = stores

    slower_machine = scaled(3, solver=None, columns=TIMES + ["calibration"])
    code, out = run_cli(capsys, baseline, current(slower_machine), "--json")
    assert code == 0
    assert json.loads(out.out)["overall"]["speed_ratio"] == pytest.approx(1.0)


def test_waiting_for_a_busy_core_is_not_a_slowdown(stores, capsys):
    # Another process holds the core: wall time triples, the solve's CPU time does not.
    baseline, current = stores
    code, out = run_cli(capsys, baseline, current(scaled(3, solver=None, columns="wall_time")), "--json")
    assert code == 0
    assert json.loads(out.out)["overall"]["speed_ratio"] == pytest.approx(1.0)


def test_wall_time_noise_does_not_fail_the_median(stores, capsys):
    baseline, current = stores
    noise = np.random.default_rng(1).lognormal(0.0, 0.3, size=42)  # +-35 % per cell, one sigma

    def noisy(runs):
        return runs.assign(wall_time=runs["wall_time"] * noise, cpu_time=runs["cpu_time"] * noise,
                           calibration=runs["calibration"] * 1.2)
    assert run_cli(capsys, baseline, current(noisy))[0] == 0


def test_stochastic_solver_worse_over_seeds_is_caught(stores, capsys):
    baseline, current = stores
    code, out = run_cli(capsys, baseline, current(scaled(1.05, solver=STOCHASTIC)), "--json")
    findings = json.loads(out.out)["regressions"]
    [pooled] = [f for f in findings if f["cell"].startswith("mission time,")]
    assert code == 1 and {(f["check"], f["solver"]) for f in findings} == {("quality", STOCHASTIC)}
    assert pooled["change"] == pytest.approx(0.05)
    # every terrain moved alike: each is named on its own too
    assert sorted(f["cell"].split(",")[0] for f in findings if f is not pooled) == [
        f"mission time on gaussian t={seed}" for seed in range(3)]


def test_one_stochastic_seed_worse_is_noise_and_passes(stores, capsys):
    baseline, current = stores
    key = first_key(make_runs(), STOCHASTIC)
    assert run_cli(capsys, baseline, current(scaled(1.01, key)))[0] == 0


def test_improvements_are_reported_and_never_fail(stores, capsys):
    baseline, current = stores
    key = first_key(make_runs())

    def better(runs):
        runs.loc[runs["key"] == key, "mission_time"] *= 0.98
        runs[TIMES] /= 3
        return runs
    code, out = run_cli(capsys, baseline, current(better), "--json")
    document = json.loads(out.out)
    assert code == 0 and document["regressions"] == []
    assert ("quality", "scipy:SLSQP") in {(f["check"], f["solver"]) for f in document["improvements"]}
    assert ("speed", "overall", False) in {(f["check"], f["solver"], f["regression"]) for f in document["speed"]}


def test_missing_cells_on_either_side_are_listed_by_key(stores, capsys):
    baseline, current = stores
    runs = make_runs()
    dropped = sorted(runs["key"].iloc[[0, 7]])
    extra = runs.iloc[[3]].assign(key="feedfacefeedface", n=16)

    def reshaped(runs):
        return pd.concat([runs[~runs["key"].isin(dropped)], extra], ignore_index=True)
    code, out = run_cli(capsys, baseline, current(reshaped), "--json")
    document = json.loads(out.out)
    assert code == 0
    assert [cell["key"] for cell in document["missing_in_current"]] == dropped
    assert [cell["key"] for cell in document["new_in_current"]] == ["feedfacefeedface"]
    text = run_cli(capsys, baseline, baseline.parent / "current")[1].out
    assert all(key in text for key in dropped + ["feedfacefeedface"])


def test_missing_directory_is_bad_input(stores, capsys, tmp_path):
    baseline, _ = stores
    code, out = run_cli(capsys, baseline, tmp_path / "nowhere")
    assert code == 2 and "no such store directory" in out.err


def test_a_directory_without_runs_is_not_a_store(stores, capsys, tmp_path):
    baseline, _ = stores
    (tmp_path / "empty").mkdir()
    code, out = run_cli(capsys, tmp_path / "empty", baseline)
    assert code == 2 and "not a roverbench store" in out.err


def test_a_runs_table_without_required_columns_is_bad_input(stores, capsys, tmp_path):
    # Not written by the harness (its schema has every column): a table another tool wrote.
    baseline, _ = stores
    (tmp_path / "other" / "runs").mkdir(parents=True)
    make_runs().drop(columns=["calibration", "nfev"]).to_parquet(tmp_path / "other" / "runs" / "part-0.parquet")
    code, out = run_cli(capsys, baseline, tmp_path / "other")
    assert code == 2 and "lacks column(s) nfev, calibration" in out.err


def test_a_key_stored_twice_is_bad_input(stores, capsys):
    baseline, current = stores
    code, out = run_cli(capsys, baseline, current(lambda runs: pd.concat([runs, runs.iloc[[0]]])))
    assert code == 2 and "stored more than once" in out.err


def test_an_unknown_status_is_bad_input(stores, capsys):
    baseline, current = stores
    code, out = run_cli(capsys, baseline, current(lambda runs: runs.assign(status="crashed")))
    assert code == 2 and "unknown status value(s) crashed" in out.err


def test_stores_without_a_common_cell_are_bad_input(stores, capsys):
    baseline, current = stores
    code, out = run_cli(capsys, baseline, current(lambda runs: runs.assign(key=runs["key"] + "x")))
    assert code == 2 and "no cell in common" in out.err


def test_nonsense_thresholds_are_bad_input(stores, capsys):
    baseline, current = stores
    code, out = run_cli(capsys, baseline, current(), "--max-slowdown", "0.5")
    assert code == 2 and "max-slowdown" in out.err


def test_compare_dirs_counts_matched_cells(stores):
    baseline, current = stores
    comparison = compare_dirs(baseline, current())
    assert comparison.counts["matched"] == 42 and comparison.exit_code == 0
    assert [row["solver"] for row in comparison.solvers] == sorted(DETERMINISTIC + [STOCHASTIC])


def test_a_missing_baseline_cell_fails_only_with_fail_on_missing(stores, capsys):
    baseline, current = stores
    dropped = first_key(make_runs())
    store = current(lambda runs: runs[runs["key"] != dropped])
    assert run_cli(capsys, baseline, store)[0] == 0
    code, out = run_cli(capsys, baseline, store, "--fail-on-missing")
    assert code == 1 and "verdict: REGRESSED (1 baseline cell missing)" in out.out and dropped in out.out
    document = json.loads(run_cli(capsys, baseline, store, "--fail-on-missing", "--json")[1].out)
    assert document["exit_code"] == 1 and document["regressions"] == [] and document["fail_on_missing"]


def converged_sa(runs, worse_seeds=(), factor=1.0, jitter=0.0):
    """sa at 0.8 of the straight time on every seed (below every deterministic cell: it is f_L), each seed
    `jitter` relative apart, and `factor` times that on `worse_seeds`."""
    at = runs["solver"] == STOCHASTIC
    value = 0.8 * runs["straight_time"] * (1 + jitter * runs["seed"])
    value = value.where(~runs["seed"].isin(worse_seeds), value * factor)
    return runs.assign(mission_time=runs["mission_time"].where(~at, value))


def test_differences_below_the_tolerance_are_ties_not_evidence(tmp_path, capsys):
    # Every current sa run 1e-9 above its baseline seed: ranked raw, the 6 instances would be fully separated.
    baseline = write_runs(tmp_path / "baseline", converged_sa(make_runs(), jitter=1e-10))
    current = write_runs(tmp_path / "current", converged_sa(make_runs(), SEEDS, 1 + 1e-9, jitter=1e-10))
    code, out = run_cli(capsys, baseline, current, "--json")
    [seeds] = [row["seeds"] for row in json.loads(out.out)["solvers"] if row["solver"] == STOCHASTIC]
    assert code == 0 and seeds["mission time"]["p_worse"] is None


def test_a_lower_success_rate_is_caught_below_the_min_effect(tmp_path, capsys):
    # Seeds 0 and 1 of 5 miss f_L by 0.2 % (beyond tau 1e-3 of the 20 % gap): success 100 % -> 60 %, but the
    # mean shift, 0.08 %, is below min effect 1 %: only the success test sees it.
    baseline = write_runs(tmp_path / "baseline", converged_sa(make_runs()))
    current = write_runs(tmp_path / "current", converged_sa(make_runs(), (0, 1), 1.002))
    code, out = run_cli(capsys, baseline, current, "--json")
    [finding] = json.loads(out.out)["regressions"]
    assert code == 1 and (finding["check"], finding["solver"]) == ("quality", STOCHASTIC)
    assert (finding["baseline"], finding["current"]) == (1.0, pytest.approx(0.6))
    assert finding["cell"] == "success rate, 6 instances"
    assert finding["detail"].startswith("worse by 40.00% on average over the instances; 100% -> 60% of runs")


def test_opposite_shifts_on_two_instances_do_not_cancel_in_the_effect(stores):
    def shifted(runs):
        at = runs["solver"] == STOCHASTIC
        factor = np.select([runs["terrain_seed"] == 0, runs["terrain_seed"] == 1], [1.03, 0.97], 1.0)
        return runs.assign(mission_time=runs["mission_time"].where(~at, runs["mission_time"] * factor))
    baseline, current = stores
    [test] = [row["seeds"]["mission time"] for row in compare_dirs(baseline, current(shifted)).solvers
              if row["solver"] == STOCHASTIC]
    # +3 % on 2 of 6 instances, -3 % on 2 others: one-sided means 2 * 3 % / 6 each way, not 0.
    assert (test["worse"], test["better"]) == (pytest.approx(0.01), pytest.approx(0.01))


def test_a_regression_on_one_terrain_is_caught_by_that_terrains_test(tmp_path, capsys):
    # 3 % worse on half the runs of one of three terrains: 0.5 % on average over all instances (below the 1 %
    # minimum effect), 1.5 % on that terrain.
    base, current = make_runs(seeds=range(20)), make_runs(seeds=range(20))
    one_terrain = (current["solver"] == STOCHASTIC) & (current["terrain_seed"] == 1) & (current["seed"] % 2 == 0)
    current.loc[one_terrain, "mission_time"] *= 1.03
    code, out = run_cli(capsys, write_runs(tmp_path / "base", base), write_runs(tmp_path / "cur", current), "--json")
    cells = [f["cell"].split(",")[0] for f in json.loads(out.out)["regressions"]]
    assert code == 1 and cells == ["mission time on gaussian t=1"]


def test_a_new_version_compares_nothing_unless_paired_across_versions(stores, capsys):
    baseline, current = stores

    def bumped(runs):
        mine = runs["solver"] == DETERMINISTIC[0]
        runs.loc[mine, "key"] = runs.loc[mine, "key"] + "-v2"
        runs.loc[mine, "solver_version"] = "2"
        runs.loc[mine & (runs["terrain_seed"] == 0), "mission_time"] *= 1.01      # v2 is worse on one terrain
        return runs
    new = current(bumped)
    code, out = run_cli(capsys, baseline, new)
    assert code == 1 and f"nothing compared for {DETERMINISTIC[0]}" in out.out.splitlines()[-1]
    code, out = run_cli(capsys, baseline, new, "--across-versions", "--json")
    document = json.loads(out.out)
    assert code == 1 and document["missing_in_current"] == [] and document["new_in_current"] == []
    assert {(f["check"], f["solver"]) for f in document["regressions"]} == {("quality", DETERMINISTIC[0])}
    assert len(document["regressions"]) == 2                  # its two cells on terrain 0 (N = 4 and 8)
