"""Small stores for reports that read several: the synthetic cells of report_store with a problem key per row,
written through the store's schema, with their own meta.json."""
import numpy as np

import roverbench.reports.build as report_build
from support.report_store import REFERENCE_COLUMNS, cell_rows, gaussian, trace_rows
from support.stores import write_store

NS, TERRAINS = (3, 6), (0, 1)


def meta_of(name, cpu="test cpu", **extra):
    """A finished run's meta.json on the machine `cpu`."""
    return {"schema": 1, "config_name": name, "config_hash": name, "started_at": "2026-12-13T10:00:00",
            "finished_at": "2026-12-13T10:01:00", "git": {"commit": f"{name}0123456789", "dirty": False},
            "packages": {"numpy": np.__version__, "scipy": "1.0"}, "cpu": {"model": cpu, "count": 2,
                                                                          "machine": "x86_64"}, **extra}


def cells(solvers, prefix="", change=None):
    """The cells of `solvers` on terrains 0-1 at N = 3, 6 without reference columns, keys prefixed by `prefix`,
    each with the problem key 'gaussian|TERRAIN|N'; change(rows) edits them before traces are made."""
    runs = cell_rows(list(solvers), list(NS), list(TERRAINS), {}, gaussian)
    runs[REFERENCE_COLUMNS] = np.nan
    runs["best_known_by"] = None
    runs["key"] = prefix + runs["key"]
    runs["problem_key"] = [f"gaussian|{ts}|{n}" for ts, n in zip(runs["terrain_seed"], runs["n"])]
    return change(runs) if change else runs


def write(path, runs, meta):
    """The store at `path` holding `runs`, their traces and `meta`; returns path."""
    return write_store(path, runs, trace_rows(runs), (), 1, meta)


def without_figures(monkeypatch):
    """Reports built without their figures (the tests of several stores read tables, findings and pages only)."""
    monkeypatch.setattr(report_build, "FIGURES", ())
