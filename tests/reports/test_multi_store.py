"""A report of several stores: joined by problem key, f_L over all of them, clashing names labelled by store,
other problem keys set apart, other machines marked, bad input refused in one line."""
import json

import pandas as pd
import pytest

from roverbench.reports import ReportError, build_report
from roverbench.reports.data.sources import store_source
from roverbench.reports.data.store import load_stores
from support.cli import run_cli
from support.multi_store import cells, meta_of, without_figures, write
from support.report_store import install_fake_problems


def two(tmp_path, mine_change=None, suite_change=None, suite_meta=None):
    """Store 'mine' (quasi-newton, sa) and store 'suite' (quasi-newton, sqp) with their own cell keys."""
    mine = write(tmp_path / "mine", cells(["quasi-newton", "sa"], "m:", mine_change), meta_of("mine"))
    suite = write(tmp_path / "suite", cells(["quasi-newton", "sqp"], "s:", suite_change),
                  suite_meta or meta_of("suite"))
    return mine, suite


def loaded(*paths):
    return load_stores([store_source(p) for p in paths])


def faster_sqp(runs):
    """sqp 5 % below every other time on terrain 0, N = 3."""
    at = (runs["solver"] == "sqp") & (runs["terrain_seed"] == 0) & (runs["n"] == 3)
    runs.loc[at, "mission_time"] *= 0.95
    return runs


def test_clashing_names_carry_their_store_and_f_l_is_over_every_store(tmp_path):
    mine, suite = two(tmp_path, suite_change=faster_sqp)
    store = loaded(mine, suite)
    assert set(store.runs["label"]) == {"quasi-newton [mine]", "quasi-newton [suite]", "sa", "sqp"}
    raw = pd.concat([pd.read_parquet(mine / "runs"), pd.read_parquet(suite / "runs")])
    at = (raw["terrain_seed"] == 0) & (raw["n"] == 3) & raw["feasible"]
    expected = raw.loc[at, "mission_time"].min()
    assert expected == pytest.approx(raw.loc[at & (raw["solver"] == "sqp"), "mission_time"].min())
    mine_rows = store.runs[(store.runs["store"] == "mine") & (store.runs["terrain_seed"] == 0)
                           & (store.runs["n"] == 3)]
    assert mine_rows["f_L"].to_numpy() == pytest.approx([expected] * len(mine_rows))
    assert len(store.runs) == len(raw) and store.apart.empty


def test_a_cell_both_stores_hold_with_equal_values_counts_once(tmp_path):
    mine = write(tmp_path / "mine", cells(["quasi-newton"]), meta_of("mine"))
    again = write(tmp_path / "again", cells(["quasi-newton"], change=lambda r: r.assign(
        mission_time=r["mission_time"] * (1 + 1e-12))), meta_of("again"))
    store = loaded(mine, again)
    assert len(store.runs) == len(cells(["quasi-newton"])) and set(store.runs["store"]) == {"mine"}
    assert set(store.runs["label"]) == {"quasi-newton"}
    assert any("held by an earlier store" in note for note in store.notes)


def test_a_cell_whose_values_differ_is_an_error_naming_both_stores(tmp_path, capsys):
    mine = write(tmp_path / "mine", cells(["quasi-newton"]), meta_of("mine"))
    other = write(tmp_path / "other", cells(["quasi-newton"], change=lambda r: r.assign(
        mission_time=r["mission_time"] * (1 + 1e-7))), meta_of("other"))
    code, out, err = run_cli(capsys, "report", mine, other, "--out", tmp_path / "r")
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "differs between the stores mine and other: mission_time" in err
    assert not (tmp_path / "r").exists()


def test_problems_under_another_key_are_left_out_not_pooled(tmp_path, monkeypatch):
    def rebuilt(runs):           # terrain 1 built otherwise in 'suite' (another library version), and far better
        at = runs["terrain_seed"] == 1
        runs.loc[at, "problem_key"] += "|other"
        runs.loc[at, "mission_time"] *= 0.5
        return runs
    mine, suite = two(tmp_path, suite_change=rebuilt)
    store = loaded(mine, suite)
    apart = store.apart
    assert set(apart["store"]) == {"suite"} and set(apart["terrain_seed"]) == {1}
    assert len(apart) == len(cells(["quasi-newton", "sqp"]).query("terrain_seed == 1"))
    mine_raw = pd.read_parquet(mine / "runs").query("terrain_seed == 1 and n == 6 and feasible")
    on_one = store.runs[(store.runs["terrain_seed"] == 1) & (store.runs["n"] == 6)]
    assert set(on_one["store"]) == {"mine"}
    assert on_one["f_L"].iloc[0] == pytest.approx(mine_raw["mission_time"].min())
    install_fake_problems(monkeypatch)
    without_figures(monkeypatch)
    build_report(store, tmp_path / "r")
    table = pd.read_csv(tmp_path / "r" / "not_comparable.csv")
    assert set(table["terrain"]) == {"gaussian seed 1"} and set(table["n"]) == {3, 6}
    assert set(table["compared_key"]) == {"gaussian|1|3", "gaussian|1|6"}
    findings = json.loads((tmp_path / "r" / "report.json").read_text())["findings"]
    assert any("not comparable" in line for line in findings)


def test_a_store_from_another_machine_is_marked_cross_machine(tmp_path, monkeypatch):
    mine, suite = two(tmp_path, suite_meta=meta_of("suite", cpu="another cpu"))
    store = loaded(mine, suite)
    assert [s["cross_machine"] for s in store.stores] == [False, True]
    assert set(store.runs.loc[store.runs["cross_machine"], "store"]) == {"suite"}
    install_fake_problems(monkeypatch)
    without_figures(monkeypatch)
    build_report(store, tmp_path / "r")
    shown = (tmp_path / "r" / "stores.md").read_text()
    assert "another cpu, 2 cores, x86_64 (another machine)" in shown
    assert "test cpu, 2 cores, x86_64 |" in shown
    findings = json.loads((tmp_path / "r" / "report.json").read_text())["findings"]
    assert any("another machine" in line and "suite" in line for line in findings)
    speed = next(line for line in findings if line.startswith("Speed at N = 6"))
    ranked, away = speed.split(" Timed on another machine (cross-machine, not ranked): ")
    assert "sqp" not in ranked and "quasi-newton [suite]" not in ranked and "sa " in ranked
    assert away.startswith(("sqp", "quasi-newton [suite]")) and "sqp" in away and "quasi-newton [suite]" in away


def test_the_same_machine_is_not_cross_machine(tmp_path):
    store = loaded(*two(tmp_path))
    assert [s["cross_machine"] for s in store.stores] == [False, False] and not store.runs["cross_machine"].any()


def test_another_schema_version_is_one_line_and_exit_2(tmp_path, capsys):
    mine, suite = two(tmp_path, suite_meta=meta_of("suite", schema=2))
    code, out, err = run_cli(capsys, "report", mine, suite, "--out", tmp_path / "r")
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert f"{suite}" in err and "schema version 2" in err


def test_a_half_written_store_is_refused(tmp_path, capsys):
    mine, suite = two(tmp_path)
    (suite / "runs" / ".part-9.parquet.tmp").write_bytes(b"PAR1")
    code, out, err = run_cli(capsys, "report", mine, suite, "--out", tmp_path / "r")
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "half-written" in err and "suite" in err
    with pytest.raises(ReportError, match="half-written"):
        store_source(suite)


def test_the_command_writes_one_report_of_both_stores(tmp_path, capsys, monkeypatch):
    install_fake_problems(monkeypatch)
    without_figures(monkeypatch)
    mine, suite = two(tmp_path)
    code, out, err = run_cli(capsys, "report", mine, suite, "--out", tmp_path / "r")
    assert code == 0, err
    page = (tmp_path / "r" / "index.html").read_text()
    assert "The 2 stores of this report" in page and "quasi-newton [suite]" in page
    table = pd.read_csv(tmp_path / "r" / "stores.csv")
    assert table["store"].tolist() == ["mine", "suite"] and table["cells"].tolist() == [
        len(cells(["quasi-newton", "sa"])), len(cells(["quasi-newton", "sqp"]))]


def test_a_store_compared_against_counts_only_on_the_problems_reported(tmp_path):
    mine = write(tmp_path / "mine", cells(["sa"], "m:", lambda r: r[r["terrain_seed"] == 0]), meta_of("mine"))
    suite = write(tmp_path / "suite", cells(["quasi-newton", "sqp"], "s:"), meta_of("suite"))
    store = load_stores([store_source(mine), store_source(suite, against=True)])
    assert set(store.runs["terrain_seed"]) == {0}
    assert len(store.runs[store.runs["store"] == "suite"]) == len(cells(["quasi-newton", "sqp"]).query(
        "terrain_seed == 0"))
    assert any("4 cell(s) of suite are on problems the reported stores did not run" in n for n in store.notes)
