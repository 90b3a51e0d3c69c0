"""The results archive: stores added with an index of where each came from, every cell kept once, a cell whose
values differ refused naming both stores; listed and reported from the command line."""
import json

import pandas as pd
import pytest

from roverbench.bench.results import archive
from support.cli import run_cli
from support.multi_store import cells, meta_of, without_figures, write
from support.report_store import install_fake_problems


def frame(root, table="runs"):
    return pd.read_parquet(root / table).sort_values("key", ignore_index=True)


def test_an_added_store_round_trips_with_its_index_entry(tmp_path):
    store = write(tmp_path / "mine", cells(["quasi-newton", "sa"]), meta_of("mine"))
    found = archive.add(tmp_path / "a", store)
    index = json.loads((tmp_path / "a" / "index.json").read_text())
    assert index["schema"] == 1 and [s["name"] for s in index["stores"]] == ["mine"]
    entry = index["stores"][0]
    assert entry == found and entry["commit"] == "mine0123456789" and entry["cells"] == entry["own"] == 12
    assert entry["machine"] == {"model": "test cpu", "count": 2, "machine": "x86_64"}
    assert entry["packages"]["scipy"] == "1.0" and entry["started_at"] == "2026-12-13T10:00:00"
    runs, traces, meta = archive.entry_tables(tmp_path / "a", "mine")
    expected = frame(store)
    got = runs.sort_values("key", ignore_index=True)[expected.columns]
    pd.testing.assert_frame_equal(got, expected, check_dtype=False)
    assert len(traces) == len(frame(store, "traces")) and meta["config_name"] == "mine"


def test_cells_already_archived_are_kept_once(tmp_path):
    first = write(tmp_path / "first", cells(["quasi-newton"]), meta_of("first"))
    both = write(tmp_path / "both", cells(["quasi-newton", "sqp"]), meta_of("both"))
    archive.add(tmp_path / "a", first)
    found = archive.add(tmp_path / "a", both)
    assert found["cells"] == 8 and found["own"] == 4 and found["shared"] == {"first": 4}
    assert len(frame(tmp_path / "a" / "stores" / "both")) == 4
    runs, _, _ = archive.entry_tables(tmp_path / "a", "both")
    assert sorted(runs["key"]) == sorted(frame(both)["key"])


def test_a_cell_with_other_values_is_refused_naming_both_stores(tmp_path):
    archive.add(tmp_path / "a", write(tmp_path / "first", cells(["quasi-newton"]), meta_of("first")))
    before = (tmp_path / "a" / "index.json").read_text()
    other = write(tmp_path / "other", cells(["quasi-newton"], change=lambda r: r.assign(
        nfev=r["nfev"] + 1)), meta_of("other"))
    with pytest.raises(archive.ArchiveError, match=r"differs between .*other and archived store 'first'.*nfev"):
        archive.add(tmp_path / "a", other)
    assert (tmp_path / "a" / "index.json").read_text() == before
    assert not (tmp_path / "a" / "stores" / "other").exists()


def test_unfinished_half_written_and_other_schema_stores_are_refused(tmp_path):
    running = write(tmp_path / "running", cells(["sa"]), {**meta_of("running"), "finished_at": None})
    broken = write(tmp_path / "broken", cells(["sa"]), meta_of("broken"))
    (broken / "traces" / "part-7.parquet").write_bytes((broken / "traces" / "part-0.parquet").read_bytes())
    newer = write(tmp_path / "newer", cells(["sa"]), meta_of("newer", schema=2))
    with pytest.raises(archive.ArchiveError, match="did not finish"):
        archive.add(tmp_path / "a", running)
    with pytest.raises(archive.ArchiveError, match="half-written: traces/part-7.parquet has no runs part"):
        archive.add(tmp_path / "a", broken)
    with pytest.raises(archive.StoreError, match="schema version 2"):
        archive.add(tmp_path / "a", newer)


def test_the_archive_commands_add_list_and_report(tmp_path, capsys, monkeypatch):
    install_fake_problems(monkeypatch)
    without_figures(monkeypatch)
    where = tmp_path / "a"
    suite = write(tmp_path / "suite", cells(["quasi-newton", "sqp"], "s:"), meta_of("suite"))
    mine = write(tmp_path / "mine", cells(["quasi-newton", "sa"], "m:"), meta_of("mine"))
    code, out, err = run_cli(capsys, "archive", "add", suite, "--archive", where)
    assert code == 0 and "archived" in out and "'suite': 8 cell(s), 8 new" in out
    code, out, err = run_cli(capsys, "archive", "add", suite, "--archive", where)
    assert code == 2 and "already holds a store named 'suite'" in err and len(err.strip().splitlines()) == 1
    code, out, err = run_cli(capsys, "archive", "list", "--archive", where)
    assert code == 0 and "suite0123456" in out and "test cpu, 2 cores, x86_64" in out and "scipy 1.0" in out
    code, out, err = run_cli(capsys, "archive", "report", "--archive", where)
    assert code == 0 and (where / "report" / "index.html").is_file()
    code, out, err = run_cli(capsys, "report", mine, "--against", "archive:suite", "--archive", where,
                             "--out", tmp_path / "r")
    assert code == 0, err
    stores = pd.read_csv(tmp_path / "r" / "stores.csv")
    assert stores["store"].tolist() == ["mine", "suite"] and stores["role"].tolist() == ["reported",
                                                                                          "compared against"]
    code, out, err = run_cli(capsys, "report", mine, "--against", "archive:nope", "--archive", where)
    assert code == 2 and "no store named 'nope' (its stores: suite)" in err
