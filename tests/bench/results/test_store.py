"""The parquet store: batches commit atomically, interrupted writes are repaired, rows are removed by key."""
import math
import shutil
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest

from roverbench.bench.results import store as store_lib
from roverbench.bench.results.annotate import annotate
from roverbench.bench.results.contract import SCHEMAS, TABLES, StoreError
from roverbench.bench.results.store import Store


def _row(key, problem_key="p", mission_time=500.0, status="converged"):
    return {"key": key, "problem_key": problem_key, "status": status, "solver": "sqp",
            "mission_time": mission_time, "bound_violation": 0.0, "y": [1.0, 2.0]}


def _trace(key, nfev=1):
    return {"key": key, "solver": "sqp", "nfev": nfev, "wall_time": 0.1, "best_mission_time": 500.0}


def test_batches_are_readable_with_plain_pandas_and_keep_the_schema(tmp_path):
    store = Store(tmp_path).open()
    store.write([_row("a"), _row("b")], traces=[_trace("a"), _trace("b")])
    store.write([_row("c", status="error", mission_time=math.nan)])
    runs = pd.read_parquet(tmp_path / "runs")
    assert sorted(runs.key) == ["a", "b", "c"]
    assert list(runs.columns) == SCHEMAS["runs"].names
    assert runs.set_index("key").y["a"].tolist() == [1.0, 2.0]
    assert len(pd.read_parquet(tmp_path / "traces")) == 2


def test_open_drops_uncommitted_traces_and_temporary_files(tmp_path):
    store = Store(tmp_path).open()
    store.write([_row("a")], traces=[_trace("a")])
    store.close()
    # a kill after the traces part of a batch and before its runs part, and one mid-write
    pq.write_table(pq.read_table(next((tmp_path / "traces").glob("part-*"))), tmp_path / "traces" / "part-9.parquet")
    (tmp_path / "runs" / ".part-9.parquet.tmp").write_bytes(b"half a file")
    Store(tmp_path).open().close()
    assert [p.name for p in (tmp_path / "traces").iterdir()] == [p.name for p in (tmp_path / "runs").iterdir()]
    assert len(pd.read_parquet(tmp_path / "traces")) == 1


def test_remove_drops_every_table_row_of_the_keys(tmp_path):
    store = Store(tmp_path).open()
    store.write([_row("a"), _row("b")], traces=[_trace("a"), _trace("b"), _trace("b", 2)],
                iterates=[{"key": "b", "solver": "sqp", "iteration": 0, "y": [1.0], "mission_time": 1.0}])
    store.remove({"b"})
    assert store.keys("runs") == {"a"} and store.keys("traces") == {"a"} and store.keys("iterates") == set()


def test_a_rerun_cell_keeps_its_old_row_until_its_new_row_commits(tmp_path):
    store = Store(tmp_path).open()
    store.write([_row("a", mission_time=500.0), _row("b", mission_time=501.0)], traces=[_trace("a")])
    store.supersede({"a", "b"})
    store.write([_row("a", mission_time=490.0)], traces=[_trace("a", nfev=7)])
    runs = store.read("runs").to_pandas().set_index("key")
    assert runs.index.is_unique and runs.mission_time.to_dict() == {"a": 490.0, "b": 501.0}   # b not rerun yet
    assert store.read("traces").column("nfev").to_pylist() == [7]
    store.close()
    assert sorted(pd.read_parquet(tmp_path / "runs").key) == ["a", "b"]


def test_a_cell_committed_twice_in_a_rerun_keeps_its_newest_row(tmp_path):
    store = Store(tmp_path).open()
    store.write([_row("a", mission_time=500.0)], traces=[_trace("a", nfev=1)])
    store.supersede({"a"})
    store.write([_row("a", mission_time=490.0)], traces=[_trace("a", nfev=2)])
    store.write([_row("a", mission_time=480.0)], traces=[_trace("a", nfev=3)])
    store.close()
    assert pd.read_parquet(tmp_path / "runs").mission_time.tolist() == [480.0]
    assert pd.read_parquet(tmp_path / "traces").nfev.tolist() == [3]


def test_a_forced_rerun_rewrites_the_old_parts_once_not_per_batch(tmp_path):
    store = Store(tmp_path).open()
    for key in "abcd":
        store.write([_row(key, mission_time=500.0)], traces=[_trace(key)])
    old = {p: p.stat().st_mtime_ns for table in TABLES for p in store.parts(table)}
    store.supersede(set("abcd"))
    for key in "abc":
        store.write([_row(key, mission_time=490.0)], traces=[_trace(key, nfev=2)])
        assert {p: p.stat().st_mtime_ns for p in old} == old       # the batches leave the old parts alone
    store.close()
    assert [p.exists() for p in old].count(True) == 2                # d's runs and traces parts, untouched
    runs = pd.read_parquet(tmp_path / "runs").set_index("key")
    assert runs.mission_time.to_dict() == {"a": 490.0, "b": 490.0, "c": 490.0, "d": 500.0}
    assert sorted(pd.read_parquet(tmp_path / "traces").nfev) == [1, 2, 2, 2]


def _reopened(path, copy):
    """The store at `path` as open() repairs a copy of it (a kill of its writer at this moment)."""
    shutil.copytree(path, copy)
    store = Store(copy).open()
    runs, traces = store.read("runs").to_pandas(), store.read("traces").to_pandas()
    store.close()
    return runs.set_index("key"), traces


def test_a_forced_rerun_killed_at_any_moment_keeps_one_row_per_cell(tmp_path, monkeypatch):
    """Kills after each batch and after each part the final pass rewrites: open() sees every cell once, its newest
    committed row, and the traces of that row only."""
    root = tmp_path / "store"
    store = Store(root).open()
    store.write([_row("a", mission_time=500.0), _row("b", mission_time=501.0)], traces=[_trace("a"), _trace("b")])
    store.write([_row("c", mission_time=502.0)], traces=[_trace("c")])
    store.supersede({"a", "b", "c"})
    snapshots = []

    def snapshot():
        snapshots.append(_reopened(root, tmp_path / f"kill{len(snapshots)}"))

    for key in "ac":
        store.write([_row(key, mission_time=400.0)], traces=[_trace(key, nfev=9)])
        snapshot()
    filter_part = store._filter_part
    monkeypatch.setattr(store, "_filter_part", lambda part, keys, keep: (filter_part(part, keys, keep), snapshot()))
    store.close()
    assert len(snapshots) > 4
    for i, (runs, traces) in enumerate(snapshots):
        assert runs.index.is_unique and runs.mission_time.to_dict() == {"a": 400.0, "b": 501.0, "c": 502.0 if i == 0
                                                                         else 400.0}
        assert sorted(zip(traces.key, traces.nfev)) == [(k, 9 if runs.mission_time[k] == 400.0 else 1) for k in "abc"]


def test_open_keeps_the_newest_row_of_a_cell_written_twice(tmp_path):
    """A rerun killed after committing its new row but before dropping the old one."""
    store = Store(tmp_path).open()
    store.write([_row("a", mission_time=500.0), _row("b")], traces=[_trace("a", nfev=1)])
    store.write([_row("a", mission_time=490.0)], traces=[_trace("a", nfev=2)])
    store.close()
    Store(tmp_path).open().close()
    runs = pd.read_parquet(tmp_path / "runs").set_index("key")
    assert runs.index.is_unique and runs.mission_time["a"] == 490.0 and "b" in runs.index
    assert pd.read_parquet(tmp_path / "traces").nfev.tolist() == [2]


def test_a_second_run_on_the_same_store_is_refused(tmp_path):
    first = Store(tmp_path).open()
    with pytest.raises(StoreError, match="in use"):
        Store(tmp_path).open()
    first.close()
    Store(tmp_path).open().close()


def test_best_known_is_the_least_feasible_time_of_any_status_per_problem_key(tmp_path):
    store = Store(tmp_path).open()
    store.write([_row("a", "p", 510.0), _row("b", "p", 500.0), _row("c", "p", 490.0, status="budget")])
    store.write([_row("d", "q", 600.0), {**_row("e", "q", 590.0), "bound_violation": 1.0}])
    annotate(store, {"p": 400.0})
    runs = pd.read_parquet(tmp_path / "runs").set_index("key")
    assert runs.best_known_n.to_dict() == {"a": 490.0, "b": 490.0, "c": 490.0, "d": 600.0, "e": 600.0}
    assert runs.gap_best["a"] == pytest.approx(20.0 / 490.0)
    assert runs.gap["a"] == pytest.approx(110.0 / 400.0) and math.isnan(runs.gap["d"])
    annotate(store, {}, seeded={"q": 595.0, "p": 495.0})     # a reference-seeded optimum beats q's cells only
    runs = pd.read_parquet(tmp_path / "runs").set_index("key")
    assert runs.best_known_n.to_dict() == {"a": 490.0, "b": 490.0, "c": 490.0, "d": 595.0, "e": 595.0}
    assert runs.gap["a"] == pytest.approx(110.0 / 400.0)     # t_ref kept when not given again
    assert runs.best_known_by.to_dict() == {"a": "sqp", "b": "sqp", "c": "sqp", "d": "reference", "e": "reference"}
    # the seeded optimum is kept whether or not it is the least (p's 495 s lost to a cell), and on a later annotate
    assert runs.reference_seeded.to_dict() == {"a": 495.0, "b": 495.0, "c": 495.0, "d": 595.0, "e": 595.0}
    annotate(store, {"p": 400.0})
    assert pd.read_parquet(tmp_path / "runs").reference_seeded.tolist() == runs.reference_seeded.tolist()


def test_best_known_keeps_the_free_formulation_apart_and_shares_t_ref(tmp_path):
    """A free path of problem p (470 s) does not become the waypoint rows' f_L (500 s); t_ref is both's."""
    store = Store(tmp_path).open()
    store.write([_row("a", "p", 500.0), {**_row("b", "p", 470.0), "formulation": "free"},
                 {**_row("c", "p", 480.0), "formulation": "free"}])
    annotate(store, {"p": 450.0})
    runs = pd.read_parquet(tmp_path / "runs").set_index("key")
    assert runs.best_known_n.to_dict() == {"a": 500.0, "b": 470.0, "c": 470.0}
    assert runs.t_ref.to_dict() == {"a": 450.0, "b": 450.0, "c": 450.0}


def test_best_known_counts_every_point_the_traces_saw(tmp_path):
    """A run that errored after finding 480 s still found it: f_L is the least over traces too."""
    store = Store(tmp_path).open()
    store.write([_row("a", "p", 500.0), _row("b", "p", math.nan, status="error")],
                traces=[{**_trace("b", nfev=7), "best_mission_time": 480.0}, _trace("a")])
    annotate(store, {})
    runs = pd.read_parquet(tmp_path / "runs").set_index("key")
    assert runs.best_known_n.to_dict() == {"a": 480.0, "b": 480.0}
    assert runs.gap_best["a"] == pytest.approx(20.0 / 480.0)


def test_parts_written_before_a_column_existed_read_as_nulls_and_rewrite(tmp_path):
    """A store from an older roverbench (no max_violation, no plugin_success) still resumes and annotates."""
    store = Store(tmp_path).open()
    store.write([_row("a", "p", 500.0)])
    part = next((tmp_path / "runs").glob("part-*"))
    pq.write_table(pq.read_table(part).drop(["max_violation", "plugin_success"]), part)
    table = store.read("runs", columns=["key", "max_violation"])
    assert table.column("max_violation").to_pylist() == [None]
    annotate(store, {"p": 400.0})
    runs = pd.read_parquet(tmp_path / "runs")
    assert list(runs.columns) == SCHEMAS["runs"].names and runs.best_known_n.tolist() == [500.0]


def test_compaction_merges_the_parts_and_a_kill_at_any_moment_loses_nothing(tmp_path, monkeypatch):
    """A kill after each file the compaction writes or deletes: open() sees every cell once, with its traces."""
    root = tmp_path / "store"
    store = Store(root).open()
    for key in "abc":
        store.write([_row(key, mission_time=500.0 + ord(key))], traces=[_trace(key, nfev=ord(key))])
    expected = {key: 500.0 + ord(key) for key in "abc"}
    snapshots = []
    real_write, real_unlink = store_lib._write_atomic, Path.unlink

    def snapshot(path):
        if root in Path(path).parents:                 # the compaction's own files, not a snapshot's repair
            snapshots.append(_reopened(root, tmp_path / f"kill{len(snapshots)}"))
    monkeypatch.setattr(store_lib, "_write_atomic", lambda path, table: (real_write(path, table), snapshot(path)))
    monkeypatch.setattr(Path, "unlink", lambda path, *a, **k: (real_unlink(path, *a, **k), snapshot(path)))
    assert store.compact()
    monkeypatch.undo()
    assert len(snapshots) == 2 + 6          # merged traces and runs, then three old parts of each table
    for runs, traces in snapshots:
        assert runs.index.is_unique and runs.mission_time.to_dict() == expected
        assert sorted(zip(traces.key, traces.nfev)) == [(key, ord(key)) for key in "abc"]
    assert [len(store.parts(table)) for table in ("runs", "traces")] == [1, 1] and not store.compact()
    store.close()
