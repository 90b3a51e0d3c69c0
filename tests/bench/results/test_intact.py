"""A clean close lists the store's parts: open() trusts the list only while the parts are those listed, and the
annotation's note lasts only while the rows and the references it was computed from do."""
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from roverbench.bench.results import annotation_note
from roverbench.bench.results import store as store_lib
from roverbench.bench.results.annotate import annotate
from roverbench.bench.results.contract import SCHEMAS
from roverbench.bench.results.store import INTACT, Store


def _row(key, mission_time=500.0):
    return {"key": key, "problem_key": "p", "status": "converged", "solver": "sqp", "mission_time": mission_time,
            "bound_violation": 0.0}


def _trace(key):
    return {"key": key, "solver": "sqp", "nfev": 1, "wall_time": 0.1, "best_mission_time": 500.0}


def _closed_store(root):
    store = Store(root).open()
    store.write([_row("a"), _row("b")], traces=[_trace("a"), _trace("b")])
    store.close()
    return store


def test_a_clean_close_lists_the_parts_and_an_open_deletes_the_list(tmp_path):
    _closed_store(tmp_path)
    assert (tmp_path / INTACT).exists()
    store = Store(tmp_path).open()
    assert not (tmp_path / INTACT).exists()         # a kill from here on leaves no list
    store.close()
    assert (tmp_path / INTACT).exists()


def test_a_part_changed_since_the_list_is_repaired(tmp_path):
    """A traces row no runs row commits, added by hand to a listed part: the list no longer matches, so open()
    reads the traces and drops it."""
    _closed_store(tmp_path)
    part = next((tmp_path / "traces").glob("part-*"))
    rows = pq.read_table(part).to_pylist() + [{**_trace("orphan")}]
    pq.write_table(pa.Table.from_pylist(rows, schema=SCHEMAS["traces"]), part)
    Store(tmp_path).open().close()
    assert sorted(pd.read_parquet(tmp_path / "traces").key) == ["a", "b"]


def test_a_write_that_fails_leaves_no_list_and_the_next_open_repairs(tmp_path, monkeypatch):
    """The batch's traces part is written, its runs part is not (the disk filled): close lists nothing."""
    store = Store(tmp_path).open()
    store.write([_row("a")], traces=[_trace("a")])
    real = store_lib._write_atomic

    def failing(path, table):
        if path.parent.name == "runs":
            raise OSError("No space left on device")
        real(path, table)

    monkeypatch.setattr(store_lib, "_write_atomic", failing)
    with pytest.raises(OSError):
        store.write([_row("b")], traces=[_trace("b")])
    monkeypatch.setattr(store_lib, "_write_atomic", real)
    store.close()
    assert not (tmp_path / INTACT).exists()
    Store(tmp_path).open().close()
    assert pd.read_parquet(tmp_path / "traces").key.tolist() == ["a"]
    assert (tmp_path / INTACT).exists()


def test_the_annotation_note_lasts_while_the_rows_and_references_do(tmp_path):
    _closed_store(tmp_path)
    store = Store(tmp_path).open()
    assert not annotation_note.current(store, {"p": 400.0})
    annotate(store, {"p": 400.0})
    assert annotation_note.current(store, {"p": 400.0})
    store.close()
    store = Store(tmp_path).open()
    assert annotation_note.current(store, {"p": 400.0})            # kept by the clean close
    assert not annotation_note.current(store, {"p": 401.0})
    assert not annotation_note.current(store, {"p": 400.0}, seeded={"p": 399.0})
    store.compact()                                                  # the same rows in other parts
    assert annotation_note.current(store, {"p": 400.0})
    store.write([_row("c", 450.0)])
    assert not annotation_note.current(store, {"p": 400.0})
    store.close()
    assert not annotation_note.current(Store(tmp_path).open(), {"p": 400.0})


def test_a_note_is_not_trusted_from_a_list_that_no_longer_matches(tmp_path):
    store = Store(tmp_path).open()
    store.write([_row("a")])
    annotate(store, {"p": 400.0})
    store.close()
    part = next((tmp_path / "runs").glob("part-*"))
    table = pq.read_table(part)
    table = table.set_column(table.schema.get_field_index("mission_time"), "mission_time", pa.array([300.0]))
    pq.write_table(table, part)         # edited by hand: the stored f_L is no longer the rows'
    assert pd.read_parquet(tmp_path / "runs").mission_time.tolist() == [300.0]
    assert not annotation_note.current(Store(tmp_path).open(), {"p": 400.0})
