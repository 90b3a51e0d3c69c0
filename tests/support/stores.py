"""Stores written the way the harness writes them: every row through the store's schema (results.store)."""
import math
from datetime import datetime, timezone

import pandas as pd

from roverbench.bench.results.contract import TABLES
from roverbench.bench.results.store import Store

STARTED = datetime(2026, 12, 13, 10, 0, tzinfo=timezone.utc)     # a row's started_at when a builder sets none


def write_store(path, runs, traces=(), iterates=(), parts=1, meta=None):
    """A new store at `path` holding `runs` (a DataFrame or dicts) committed in `parts` batches, each with the
    traces and iterates of its own cells, and meta.json when `meta` is given; returns path. Batch i is named
    part-{i}.parquet in every table, so a test can rewrite one by name."""
    if path.exists():
        raise FileExistsError(f"{path} exists: a builder writes a new store")
    rows, traces, iterates = (_records(table) for table in (runs, traces, iterates))
    store = Store(path).open()
    try:
        size = math.ceil(len(rows) / parts)
        for start in range(0, len(rows), size):
            batch = rows[start:start + size]
            keys = {row["key"] for row in batch}
            store.write(batch, [r for r in traces if r["key"] in keys], [r for r in iterates if r["key"] in keys])
        if meta is not None:
            store.write_meta(meta)
    finally:
        store.close()
    for i, part in enumerate(store.parts("runs")):
        for table in TABLES:
            if (path / table / part.name).exists():
                (path / table / part.name).rename(path / table / f"part-{i}.parquet")
    return path


def _records(table):
    """Rows as dicts; NaN stands for a missing value, as the harness writes it (null)."""
    records = table.to_dict("records") if isinstance(table, pd.DataFrame) else list(table)
    return [{key: (None if isinstance(value, float) and math.isnan(value) else value) for key, value in row.items()}
            for row in records]
