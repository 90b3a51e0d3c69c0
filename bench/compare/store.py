"""Load a results store's runs table for `compare`, rejecting anything that is not a store."""
from pathlib import Path

from roverbench.bench.results.contract import STATUSES, StoreError, read_table

# The runs-table columns compare reads: identity of a cell, its outcome, its cost and its timing.
IDENTITY = ["key", "problem", "problem_params", "terrain_seed", "n", "m", "solver", "stochastic",
            "seed", "gradient", "budget"]
OUTCOME = ["status", "mission_time", "straight_time", "best_known_n", "nfev", "ngev", "wall_time", "cpu_time",
           "calibration"]
REQUIRED = IDENTITY + OUTCOME


def load_runs(directory):
    """The runs table of the store at `directory`, one row per cell, indexed by the content key."""
    root = Path(directory)
    if not root.is_dir():
        raise StoreError(f"{root}: no such store directory")
    table = read_table(root, "runs", conform=False) if (root / "runs").is_dir() else None
    if table is None:
        raise StoreError(f"{root}: not a roverbench store (no runs/*.parquet)")
    missing = [column for column in REQUIRED if column not in table.column_names]
    if missing:
        raise StoreError(f"{root}: runs table lacks column(s) {', '.join(missing)}")
    runs = table.to_pandas()
    unknown = sorted(set(runs["status"].fillna("<missing>")) - set(STATUSES))
    if unknown:
        legacy = {"ok", "failed"} & set(unknown)
        old = " (a store from before the harness-judged statuses: regenerate it)" if legacy else ""
        raise StoreError(f"{root}: unknown status value(s) {', '.join(map(str, unknown))}{old}")
    duplicated = runs["key"][runs["key"].duplicated()].unique()
    if len(duplicated):
        raise StoreError(f"{root}: key(s) stored more than once: {', '.join(map(str, duplicated[:5]))}")
    return runs.set_index("key", drop=False)
