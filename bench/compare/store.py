"""Load a results store's runs table for `compare`, rejecting anything that is not a store."""
from pathlib import Path

import pandas as pd

from roverbench.bench.cell.status import STATUSES

# The runs-table columns compare reads: identity of a cell, its outcome, its cost and its timing.
IDENTITY = ["key", "problem", "problem_params", "terrain_seed", "n", "m", "solver", "stochastic",
            "seed", "gradient", "budget"]
OUTCOME = ["status", "mission_time", "straight_time", "best_known_n", "nfev", "ngev", "wall_time", "cpu_time",
           "calibration"]
REQUIRED = IDENTITY + OUTCOME


class StoreError(ValueError):
    """A directory given to compare is missing, is not a store, or its runs table is malformed."""


def load_runs(directory):
    """The runs table of the store at `directory`, one row per cell, indexed by the content key."""
    root = Path(directory)
    if not root.is_dir():
        raise StoreError(f"{root}: no such store directory")
    runs_dir = root / "runs"
    if not runs_dir.is_dir() or not any(runs_dir.glob("*.parquet")):
        raise StoreError(f"{root}: not a roverbench store (no runs/*.parquet)")
    try:
        runs = pd.read_parquet(runs_dir)
    except Exception as exc:  # pyarrow raises several unrelated types for corrupt files
        raise StoreError(f"{root}: runs table unreadable: {exc}") from exc
    missing = [column for column in REQUIRED if column not in runs.columns]
    if missing:
        raise StoreError(f"{root}: runs table lacks column(s) {', '.join(missing)}")
    unknown = sorted(set(runs["status"].fillna("<missing>")) - set(STATUSES))
    if unknown:
        legacy = {"ok", "failed"} & set(unknown)
        old = " (a store from before the harness-judged statuses: regenerate it)" if legacy else ""
        raise StoreError(f"{root}: unknown status value(s) {', '.join(map(str, unknown))}{old}")
    duplicated = runs["key"][runs["key"].duplicated()].unique()
    if len(duplicated):
        raise StoreError(f"{root}: key(s) stored more than once: {', '.join(map(str, duplicated[:5]))}")
    return runs.set_index("key", drop=False)
