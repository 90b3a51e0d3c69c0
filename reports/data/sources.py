"""The stores a report reads, each as a Source: a results directory, or a store of the results archive
(`archive:NAME`), with its raw tables, its meta.json, and what the loader must say about it."""
import json
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from roverbench.bench.results import archive as archive_lib
from roverbench.bench.results.contract import StoreError, read_table

ARCHIVE_PREFIX = "archive:"


class ReportError(StoreError):
    """A store the report cannot read (missing table, missing required column)."""


@dataclass
class Source:
    """One store of a report: its name on the page, where it is, its tables as stored, and its meta.json."""
    name: str
    path: Path
    runs: pd.DataFrame
    traces: pd.DataFrame | None
    iterates: pd.DataFrame | None
    meta: dict
    scoped: bool = True            # leave out the cells its last run's config does not have (archived: done on add)
    against: bool = False          # a store compared against: only the problems the reported stores ran count
    warnings: list = field(default_factory=list)     # one line each: a half-written or unfinished store


# What the report reads of the traces: the rest (problem, N, solver, seed) is the runs table's to say, by key.
TRACE_COLUMNS = ["key", "nfev", "ngev", "charged", "wall_time", "best_mission_time"]


def read_frame(root, table, columns=None):
    """A table of the store as the parts hold it, or `columns` of it that they hold (None when it has no parts):
    older stores lack columns. The keys of traces and iterates are read as categories (millions of rows, a row per
    record, of far fewer cells)."""
    parts = read_table(root, table, columns, conform=False)
    if parts is None:
        return None
    if table != "runs" and "key" in parts.column_names:
        parts = parts.set_column(parts.column_names.index("key"), "key", parts.column("key").dictionary_encode())
    return parts.to_pandas()


def read_meta_json(path):
    """meta.json of the store at `path` ({} without one); ReportError when it is not JSON."""
    meta_file = path / "meta.json"
    try:
        return json.loads(meta_file.read_text()) if meta_file.is_file() else {}
    except json.JSONDecodeError as exc:
        raise ReportError(f"{meta_file} is not valid JSON: {exc}") from exc


def store_source(path, name=None, against=False):
    """The results directory at `path` as a Source; FileNotFoundError / ReportError / StoreError when it has no
    readable runs or is of another schema version."""
    path = Path(path)
    if not (path / "runs").is_dir():
        raise FileNotFoundError(f"no runs table in {path} (expected {path / 'runs'}/*.parquet)")
    meta = read_meta_json(path)
    archive_lib.check_schema(path, meta)
    raw = read_frame(path, "runs")
    if raw is None or raw.empty:
        raise ReportError(f"the runs table in {path} has no rows")
    why = archive_lib.unfinished(path, meta)
    broken = None if why == "in use by a run" else archive_lib.half_written(path)
    if broken:
        raise ReportError(f"{path}: {broken}; `roverbench run` on it again repairs it")
    traces = read_frame(path, "traces", TRACE_COLUMNS)
    return Source(name or path.resolve().name, path, raw, traces, read_frame(path, "iterates"), meta,
                  against=against, warnings=[f"{path}: {why}"] if why else [])


def archived_source(archive, name, against=True):
    """The archived store `name` of the archive at `archive` as a Source (its cells were chosen when it was
    added, so it is not scoped again)."""
    runs, traces, meta = archive_lib.entry_tables(archive, name)
    return Source(name, Path(archive) / "stores" / name, runs, traces, None, meta, scoped=False, against=against)


def resolve(spec, archive, against=False):
    """A Source from a command-line store: a directory, or `archive:NAME` in the archive at `archive`."""
    text = str(spec)
    if text.startswith(ARCHIVE_PREFIX):
        name = text[len(ARCHIVE_PREFIX):]
        if not name:
            raise ValueError(f"{text!r}: name the archived store (archive:NAME; `roverbench archive list` lists them)")
        return archived_source(archive, name, against)
    return store_source(Path(text), against=against)


def unique_names(sources):
    """Give sources sharing a name a ' #k' suffix, so that each store is named once on the page."""
    seen = {}
    for source in sources:
        seen[source.name] = seen.get(source.name, 0) + 1
    count = {}
    for source in sources:
        if seen[source.name] > 1:
            count[source.name] = count.get(source.name, 0) + 1
            source.name = f"{source.name} #{count[source.name]}"
    return sources
