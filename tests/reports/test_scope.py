"""What a report covers: the cells of the config of the store's last run (the others listed apart, or included on
request), and a Markdown table that says, read alone, what it is and what its numbers cover."""
import pandas as pd

from roverbench.reports import build_report
from roverbench.reports.artifact import Options
from roverbench.reports.data import scope
from roverbench.reports.data.sources import store_source
from roverbench.reports.data.store import load_stores
from support.multi_store import cells, meta_of, without_figures, write
from support.report_store import install_fake_problems


def store_of(tmp_path):
    return write(tmp_path / "s", cells(["quasi-newton", "sqp", "sa"]), meta_of("s"))


def last_config(monkeypatch, solvers):
    """The last run's config, as expanded, holds the cells of `solvers` only."""
    keys = set(cells(solvers)["key"])
    monkeypatch.setattr(scope, "config_keys", lambda meta: (keys, None))


def test_cells_outside_the_last_config_are_left_out_and_listed(tmp_path, monkeypatch):
    install_fake_problems(monkeypatch)
    without_figures(monkeypatch)
    last_config(monkeypatch, ["quasi-newton", "sqp"])
    store = load_stores([store_source(store_of(tmp_path))])
    assert set(store.runs["solver"]) == {"quasi-newton", "sqp"} and set(store.others["solver"]) == {"sa"}
    build_report(store, tmp_path / "r")
    listed = pd.read_csv(tmp_path / "r" / "not_in_config.csv")
    assert listed[["solver", "cells", "terrains", "n"]].values.tolist() == [["sa", 8, 2, "3, 6"]]


def test_every_cell_is_covered_on_request(tmp_path, monkeypatch):
    last_config(monkeypatch, ["quasi-newton", "sqp"])
    store = load_stores([store_source(store_of(tmp_path))], every_cell=True)
    assert set(store.runs["solver"]) == {"quasi-newton", "sqp", "sa"} and store.others.empty
    assert any("--all-cells" in note and "8 of them" in note for note in store.notes)


def test_keys_none_of_which_are_stored_cover_every_cell_with_a_note(tmp_path, monkeypatch):
    monkeypatch.setattr(scope, "config_keys", lambda meta: ({"another"}, None))
    store = load_stores([store_source(store_of(tmp_path))])
    assert len(store.runs) == 16 and any("none of the 16 stored cells" in note for note in store.notes)


def test_a_markdown_table_carries_its_title_scope_and_caption(tmp_path, monkeypatch):
    install_fake_problems(monkeypatch)
    without_figures(monkeypatch)
    root = store_of(tmp_path)
    artifacts = {a.name: a for a in build_report(root, tmp_path / "r", Options(paths_n=6))}
    text = (tmp_path / "r" / "table2.md").read_text()
    runs = pd.read_parquet(root / "runs").query("n == 6")
    head = text.splitlines()[0]
    assert head.startswith(f"**{artifacts['table2'].title}") and "2 terrains (gaussian seed 0, gaussian seed 1)" in head
    assert f"N = 6, {len(runs)} runs of {runs['solver'].nunique()} solvers." in head
    assert text.rstrip().endswith(artifacts["table2"].caption.rstrip())
    assert "| " in text.splitlines()[2]
