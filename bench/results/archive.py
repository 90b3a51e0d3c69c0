"""The results archive: a directory of stores (their runs and traces) with an index of where each came from, every
cell kept once by its key; and the checks that keep a wrong result out of it, which multi-store reports share.

Layout: ARCHIVE/index.json ({"schema", "stores": [entry, ...]}), and per entry ARCHIVE/stores/NAME/ in the store
layout (runs/ and traces/ parts, meta.json) holding the cells new to the archive when it was added, plus
shared.json ({key: entry}) naming the earlier entry that holds each of its other cells.
"""
import fcntl
import json
import os
import re
import shutil
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from roverbench.bench.results.contract import SCHEMA_VERSION as SCHEMA
from roverbench.bench.results.contract import (
    SCHEMAS,
    TABLES,
    StoreError,
    committed_parts,
    read_meta,
    read_table,
)

DEFAULT_DIR = Path("results/archive")
RTOL = 1e-9                     # two rows of one cell key whose values differ beyond this are two results
VALUES = ("status", "feasible", "mission_time", "charged", "nfev", "ngev", "ncev", "ncgev", "y")
ARCHIVED = ("runs", "traces")   # iterates stay in their store: the archive keeps what profiles and verdicts need
INDEX = "index.json"
PACKAGES = ("numpy", "scipy", "numba", "nlopt", "cvxpy")    # the libraries `archive list` shows


class ArchiveError(StoreError):
    """An archive that cannot be read or a store it refuses (half-written, another schema, a conflicting cell)."""


def check_schema(where, meta):
    """StoreError naming `where` when meta.json declares a store schema other than this code's (absent: SCHEMA)."""
    version = meta.get("schema", SCHEMA)
    if version != SCHEMA:
        raise StoreError(f"{where}: a store of schema version {version!r}; this roverbench reads version {SCHEMA}")


def in_use(root):
    """True while a `roverbench run` holds the store at `root` (its exclusive lock)."""
    handle = os.open(root, os.O_RDONLY)
    try:
        fcntl.flock(handle, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(handle)
    return False


def half_written(root):
    """Why the store at `root`, which no run holds, was left mid-write (a temporary file, or traces or iterates
    without their runs part), or None."""
    root = Path(root)
    for table in TABLES:
        temporary = sorted(p.name for p in (root / table).glob(".*"))
        if temporary:
            return f"half-written: {table}/{temporary[0]} is a temporary file of an interrupted write"
    runs = {p.name for p in committed_parts(root, "runs")}
    for table in ("traces", "iterates"):
        orphans = [p.name for p in committed_parts(root, table) if p.name not in runs]
        if orphans:
            return f"half-written: {table}/{orphans[0]} has no runs part (a write was interrupted)"
    return None


def unfinished(root, meta):
    """Why the store at `root` is not a finished store (a run holds it, or its last run did not finish), or None."""
    if in_use(root):
        return "in use by a run"
    if meta and "finished_at" in meta and not meta["finished_at"]:
        return "its last run did not finish (meta.json has no finished_at: interrupted, or still running)"
    return None


def latest(runs):
    """One row per cell key, the one started last (a rerun's row replaces the old one)."""
    if "started_at" in runs:
        runs = runs.sort_values("started_at", kind="stable", na_position="first")
    return runs.drop_duplicates("key", keep="last").sort_index()


def _same(a, b):
    """Element-wise: the values agree (both missing, equal, or numbers within RTOL relative)."""
    if isinstance(a, (list, tuple, np.ndarray)) or isinstance(b, (list, tuple, np.ndarray)):
        if a is None or b is None:
            return a is None and b is None
        a, b = np.asarray(a, float), np.asarray(b, float)
        return a.shape == b.shape and bool(np.all(np.isclose(a, b, rtol=RTOL, atol=0.0, equal_nan=True)))
    if pd.isna(a) or pd.isna(b):
        return bool(pd.isna(a) and pd.isna(b))
    if isinstance(a, (bool, np.bool_, str)) or isinstance(b, (bool, np.bool_, str)):
        return a == b
    return bool(np.isclose(float(a), float(b), rtol=RTOL, atol=0.0))


def differing(a, b):
    """The first cell key both runs frames hold whose values (VALUES) differ beyond RTOL, as (key, column, value in
    a, value in b); None when every shared cell agrees."""
    columns = [c for c in VALUES if c in a and c in b]
    both = a[["key", *columns]].merge(b[["key", *columns]], on="key", suffixes=("_a", "_b"))
    for row in both.itertuples(index=False):
        values = row._asdict()
        for column in columns:
            if not _same(values[f"{column}_a"], values[f"{column}_b"]):
                return row.key, column, values[f"{column}_a"], values[f"{column}_b"]
    return None


def shown(value):
    """A value for a one-line message: numbers to 12 significant digits, paths shortened."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return f"[{', '.join(f'{v:.12g}' for v in np.asarray(value, float)[:3])}{', …' if len(value) > 3 else ''}]"
    return f"{value:.12g}" if isinstance(value, (float, np.floating)) else str(value)


def machine(meta):
    """The machine of a store's meta.json as compared between stores: CPU model, logical cores, architecture."""
    cpu = meta.get("cpu")
    if isinstance(cpu, dict):
        return {k: cpu.get(k) for k in ("model", "count", "machine")}
    return {"model": cpu} if cpu else {}


def machine_text(meta):
    """'AMD EPYC, 2 cores, x86_64' ('unknown machine' without cpu in meta.json)."""
    cpu = machine(meta)
    parts = [str(cpu["model"])] if cpu.get("model") else []
    parts += [f"{cpu['count']} cores"] if cpu.get("count") else []
    parts += [str(cpu["machine"])] if cpu.get("machine") else []
    return ", ".join(parts) or "unknown machine"


def _lock(archive):
    """An exclusive lock on the archive directory (one `archive add` at a time); returns the handle to close."""
    handle = os.open(archive, os.O_RDONLY)
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(handle)
        raise ArchiveError(f"archive {archive} is in use by another `roverbench archive add`") from None
    return handle


def read_index(archive):
    """The archive's index as a dict; ArchiveError when `archive` is not an archive or of another schema."""
    path = Path(archive) / INDEX
    if not path.is_file():
        raise ArchiveError(f"{archive} is not a results archive (no {INDEX}; `roverbench archive add STORE` makes one)")
    try:
        index = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ArchiveError(f"{path} is not valid JSON: {exc}") from None
    if not isinstance(index, dict) or not isinstance(index.get("stores"), list):
        raise ArchiveError(f"{path} is not an archive index (no list of stores)")
    check_schema(path, index)
    return index


def entry(archive, name):
    """The index entry of the archived store `name`; ArchiveError naming the archive's stores when it has none."""
    stores = read_index(archive)["stores"]
    for found in stores:
        if found["name"] == name:
            return found
    known = ", ".join(s["name"] for s in stores) or "none"
    raise ArchiveError(f"archive {archive} has no store named {name!r} (its stores: {known})")


def _write_json(path, data):
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(data, indent=1, default=str))
    os.replace(tmp, path)


def _frame(root, table, columns=None):
    """A table of a store (or an archive entry) as a DataFrame in the contract's columns."""
    return read_table(root, table, columns).to_pandas()


def _owners(archive, stores):
    """Every archived cell's own rows (key and VALUES) with the entry that holds them."""
    frames = [_frame(Path(archive) / "stores" / s["name"], "runs", ["key", *VALUES]).assign(owner=s["name"])
              for s in stores]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=["key", *VALUES, "owner"])


def _entry_name(name, meta, store):
    """The name an added store gets: `name`, else its config's, else its directory's; checked for use as a path."""
    name = name or meta.get("config_name") or Path(store).resolve().name
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.+-]*", name):
        raise ArchiveError(f"archive store name {name!r}: use letters, digits and _.+- (not starting with one of them)")
    return name


def add(archive, store, name=None, keep=None):
    """Add the store at `store` to the archive at `archive` (created on first use) as `name`: its finished cells
    (only those whose key is in `keep`, when given) and their traces. A cell the archive holds already is not stored
    again, unless its values differ beyond RTOL: then nothing is written and ArchiveError names both stores.
    Returns the new index entry."""
    archive, store = Path(archive), Path(store)
    if not (store / "runs").is_dir():
        raise ArchiveError(f"{store} is not a results store (no runs/ directory)")
    meta = read_meta(store)
    check_schema(store, meta)
    why = unfinished(store, meta) or half_written(store)
    if why:
        raise ArchiveError(f"{store}: not added: {why}")
    runs = _frame(store, "runs")
    if runs.empty:
        raise ArchiveError(f"{store}: not added: the store has no cells")
    runs = latest(runs)
    left_out = 0
    if keep is not None:
        kept = runs["key"].isin(keep)
        runs, left_out = runs[kept], int((~kept).sum())
    archive.mkdir(parents=True, exist_ok=True)
    handle = _lock(archive)
    try:
        index = read_index(archive) if (archive / INDEX).exists() else {"schema": SCHEMA, "stores": []}
        name = _entry_name(name, meta, store)
        if any(s["name"] == name for s in index["stores"]):
            raise ArchiveError(f"archive {archive} already holds a store named {name!r}: give another --name")
        held = _owners(archive, index["stores"])
        clash = differing(runs, held)
        if clash:
            key, column, mine, theirs = clash
            owner = held.loc[held["key"] == key, "owner"].iloc[0]
            source = next(s["source"] for s in index["stores"] if s["name"] == owner)
            raise ArchiveError(f"cell {key} differs between {store} and archived store {owner!r} (from {source}): "
                               f"{column} {shown(mine)} vs {shown(theirs)}; nothing added")
        shared = dict(zip(held["key"], held["owner"]))
        shared = {key: shared[key] for key in runs["key"] if key in shared}
        own = runs[~runs["key"].isin(shared)]
        new = _write_entry(archive, name, store, meta, own, shared)
        found = {**new, "left_out": left_out}
        index["stores"].append(found)
        _write_json(archive / INDEX, index)
        return found
    finally:
        os.close(handle)


def _write_entry(archive, name, store, meta, own, shared):
    """Write the entry directory (runs, traces, meta.json, shared.json) under a temporary name, then rename it into
    place; returns its index entry."""
    final = archive / "stores" / name
    tmp = archive / "stores" / f".{name}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    if final.exists():             # left by an add killed before it wrote the index: not part of the archive
        shutil.rmtree(final)
    keys = set(own["key"])
    traces = _frame(store, "traces")
    traces = traces[traces["key"].isin(keys)]
    for table, rows in (("runs", own), ("traces", traces)):
        (tmp / table).mkdir(parents=True)
        pq.write_table(pa.Table.from_pandas(rows, schema=SCHEMAS[table], preserve_index=False),
                       tmp / table / "part-0.parquet")
    added = datetime.now(timezone.utc).isoformat(timespec="seconds")
    _write_json(tmp / "meta.json", {**meta, "schema": SCHEMA, "archived": {"source": str(store.resolve()),
                                                                          "added_at": added}})
    _write_json(tmp / "shared.json", shared)
    os.replace(tmp, final)
    git = meta.get("git") if isinstance(meta.get("git"), dict) else {}
    packages = meta.get("packages") if isinstance(meta.get("packages"), dict) else {}
    return {"name": name, "source": str(store.resolve()), "added_at": added, "config_name": meta.get("config_name"),
            "config_hash": meta.get("config_hash"), "started_at": meta.get("started_at"),
            "finished_at": meta.get("finished_at"), "commit": git.get("commit") or meta.get("git_commit"),
            "dirty": git.get("dirty"), "machine": machine(meta), "packages": packages,
            "cells": len(own) + len(shared), "own": len(own), "shared": _counts(shared), "trace_rows": len(traces)}


def _counts(shared):
    """{entry: how many of its cells this one shares}."""
    counts = {}
    for owner in shared.values():
        counts[owner] = counts.get(owner, 0) + 1
    return counts


def entry_tables(archive, name):
    """The runs and traces (DataFrames in the contract's columns) and meta.json of the archived store `name`: its own
    cells and those it shares with earlier entries."""
    archive = Path(archive)
    entry(archive, name)
    root = archive / "stores" / name
    if not (root / "runs").is_dir():
        raise ArchiveError(f"archive {archive}: the store {name!r} is in the index but {root} is missing")
    meta = read_meta(root)
    check_schema(root, meta)
    shared = json.loads((root / "shared.json").read_text()) if (root / "shared.json").is_file() else {}
    runs, traces = [_frame(root, "runs")], [_frame(root, "traces")]
    for owner in sorted(set(shared.values())):
        keys = {key for key, by in shared.items() if by == owner}
        other = archive / "stores" / owner
        runs.append(_frame(other, "runs").loc[lambda frame, keys=keys: frame["key"].isin(keys)])
        traces.append(_frame(other, "traces").loc[lambda frame, keys=keys: frame["key"].isin(keys)])
    return pd.concat(runs, ignore_index=True), pd.concat(traces, ignore_index=True), meta


def libraries(entry_or_meta):
    """'numpy 2.4.6, scipy 1.17.1, …' of the libraries a store's results depend on most."""
    packages = entry_or_meta.get("packages") or {}
    return ", ".join(f"{name} {packages[name]}" for name in PACKAGES if packages.get(name)) or "–"
