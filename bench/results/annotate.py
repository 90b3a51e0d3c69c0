"""After a grid: the reference columns of every runs row (t_ref, t_ref_lower, gap, best_known_n, best_known_by,
gap_best, reference_seeded, reference_violated).

best_known_n (f_L) is the least mission time of every feasible point the store evaluated for the same
problem key (the key includes N): final points of rows of any status, and every best-so-far value of the
traces (a run cut by its budget or ended by an error still found what it found), and the
reference-seeded optimum of that problem when known; solvers such as reference-polish count like any other. The
free formulation's cells of a problem key are a group of their own (their paths are not N-waypoint paths); t_ref,
a statement about all paths, is the same for both.
best_known_by says who found it: "SOLVER seed S", or "reference" for the reference-seeded optimum;
reference_seeded is that optimum's time whether or not it is the least (a leave-one-out verdict judges the solver
that found f_L against it and the other solvers).

t_ref is the time of a feasible path (an upper bound on the optimum over all paths) and t_ref_lower the lower end
of the interval the reference claims the optimum lies in. A feasible point below t_ref_lower proves the claim
wrong: then every row of that reference (all its problems share it, any N) gets reference_violated = True.
(An N-waypoint point is feasible at its M samples; `reference --check` also reads it continuously, as the
reference reads its own paths, before calling the reference wrong.)
"""
import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc

from roverbench.bench.results import annotation_note
from roverbench.bench.results.contract import BOUND_TOL, read_part
from roverbench.bench.results.store import key_codes

COLUMNS = ("t_ref", "t_ref_lower", "gap", "best_known_n", "gap_best", "reference_seeded")
FLAG = "reference_violated"
BY = "best_known_by"
SEEDED = "reference"        # best_known_by of the reference-seeded optimum


def feasible(runs):
    """Boolean array: the rows (a runs DataFrame) whose point is feasible (by bound_violation for rows predating
    the feasible column)."""
    return runs.feasible.astype("boolean").fillna(runs.bound_violation <= BOUND_TOL).to_numpy(bool)


def group_keys(problem_keys, formulations):
    """The best-known group of each row: its problem key, with "|free" for the free formulation's cells (a missing
    formulation, in a store older than the column, is the waypoints')."""
    return [key if not isinstance(f, str) or f == "waypoints" else f"{key}|{f}"       # null: None or NaN
            for key, f in zip(problem_keys, formulations)]


def best_known(store):
    """group key (group_keys) -> (least feasible mission time the store evaluated (rows of every status and
    traces), who evaluated it: "SOLVER seed S"); ties go to the final point, then to the run stored first."""
    runs = store.read("runs", columns=["key", "problem_key", "formulation", "solver", "seed", "mission_time",
                                       "bound_violation", "feasible"]).to_pandas()
    runs["problem_key"] = group_keys(runs.problem_key, runs.formulation)
    finals = runs[feasible(runs) & np.isfinite(runs.mission_time)][["key", "problem_key", "mission_time"]]
    parts = [_least_per_key(part) for part in store.parts("traces")]
    traced = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame({"key": [], "mission_time": []})
    cells = runs.set_index("key")
    traced = traced.assign(problem_key=traced.key.map(cells.problem_key)).dropna(subset=["problem_key"])
    points = pd.concat([finals, traced], ignore_index=True)
    points = points[np.isfinite(points.mission_time)]
    best = points.loc[points.groupby("problem_key").mission_time.idxmin()]
    solvers, seeds = best.key.map(cells.solver), best.key.map(cells.seed)     # one lookup for all, not per row
    return {key: (float(time), _finder(solver, seed))
            for key, time, solver, seed in zip(best.problem_key, best.mission_time, solvers, seeds)}


def _least_per_key(part):
    """(key, mission_time) of each run's least best-so-far value in a traces part (millions of rows, a few per
    key: read by key codes, the strings once per key)."""
    keys, rows = key_codes(part)
    best = read_part(part, ["best_mission_time"]).column("best_mission_time").to_numpy()
    least = pd.Series(best).groupby(rows.to_numpy()).min()
    return pd.DataFrame({"key": keys.take(pa.array(least.index)).to_pylist(), "mission_time": least.to_numpy()})


def _finder(solver, seed):
    """Who evaluated a point: "SOLVER seed S" (the seed left out where the row has none)."""
    return str(solver) if pd.isna(seed) else f"{solver} seed {int(seed)}"


def lower_end(runs):
    """t_ref_lower of each row of a runs DataFrame (t_ref where a row predates the column): a float array."""
    lower = runs.t_ref_lower.to_numpy(float) if "t_ref_lower" in runs else np.full(len(runs), np.nan)
    return np.where(np.isnan(lower), runs.t_ref.to_numpy(float), lower)


def violations(runs):
    """The problems of a runs DataFrame whose least feasible mission time is below their t_ref_lower, most below
    first: problem_key, problem, n, t_ref, t_ref_lower, mission_time, solver, seed, below (relative to
    t_ref_lower)."""
    runs = runs.assign(t_ref_lower=lower_end(runs))
    ok = feasible(runs) & np.isfinite(runs.mission_time.to_numpy(float)) & np.isfinite(runs.t_ref_lower.to_numpy(float))
    rows = runs[ok & (runs.mission_time < runs.t_ref_lower).to_numpy(bool)]
    worst = rows.loc[rows.groupby("problem_key").mission_time.idxmin()]
    worst = worst.assign(below=(worst.t_ref_lower - worst.mission_time) / worst.t_ref_lower)
    columns = ["problem_key", "problem", "n", "t_ref", "t_ref_lower", "mission_time", "solver", "seed", "below"]
    return worst[columns].sort_values("below", ascending=False).reset_index(drop=True)


def annotate(store, t_refs, seeded=None, lowers=None):
    """Rewrite the runs parts whose reference columns change; t_refs maps problem key -> t_ref [s], seeded
    problem key -> the reference-seeded optimum [s], lowers problem key -> t_ref_lower [s] (t_ref where missing);
    other problems keep the values their rows have; the store notes what they were computed from
    (annotation_note.current tells a caller whether to call this again)."""
    best = best_known(store)
    for key, value in (seeded or {}).items():
        if value < best.get(key, (np.inf, ""))[0]:
            best[key] = (value, SEEDED)
    stored = store.read("runs", columns=["problem_key", "t_ref", "t_ref_lower", "reference_seeded"]).to_pandas()
    seeds = {**stored.dropna(subset=["reference_seeded"]).groupby("problem_key").reference_seeded.first().to_dict(),
             **(seeded or {})}
    stored = stored.dropna(subset=["t_ref"]).assign(t_ref_lower=lambda frame: lower_end(frame))
    refs = {**stored.groupby("problem_key").t_ref.first().to_dict(), **t_refs}
    lows = {k: v for k, v in stored.groupby("problem_key").t_ref_lower.first().items() if k not in t_refs}
    lows.update(lowers or {})
    lows = {key: lows.get(key, t) for key, t in refs.items()}
    violated = [refs[key] for key, low in lows.items() if best.get(key, (np.inf, ""))[0] < low]

    def update(table):
        keys = table.column("problem_key").to_pylist()
        groups = group_keys(keys, table.column("formulation").to_pylist())     # conformed: null before the column
        mission = _floats(table, "mission_time")
        t_ref = np.array([refs.get(k, np.nan) for k in keys], dtype=float)
        t_low = np.array([lows.get(k, np.nan) for k in keys], dtype=float)
        best_n = np.array([best.get(k, (np.nan, ""))[0] for k in groups], dtype=float)
        by = [best.get(k, (np.nan, None))[1] for k in groups]
        new = {"t_ref": t_ref, "t_ref_lower": t_low, "gap": (mission - t_ref) / t_ref,
               "best_known_n": best_n, "gap_best": (mission - best_n) / best_n,
               "reference_seeded": np.array([seeds.get(k, np.nan) for k in keys], dtype=float)}
        flag = np.isin(t_ref, violated)
        old_flag = pc.fill_null(table.column(FLAG), False).to_numpy(zero_copy_only=False)
        if (all(np.array_equal(new[c], _floats(table, c), equal_nan=True) for c in COLUMNS)
                and np.array_equal(flag, old_flag) and table.column(BY).to_pylist() == by):
            return None
        for column in COLUMNS:
            table = table.set_column(table.schema.get_field_index(column), column, pa.array(new[column]))
        table = table.set_column(table.schema.get_field_index(BY), BY, pa.array(by, pa.string()))
        return table.set_column(table.schema.get_field_index(FLAG), FLAG, pa.array(flag))

    with np.errstate(invalid="ignore", divide="ignore"):
        store.rewrite_runs(update)
    store.notes[annotation_note.NOTE] = annotation_note.digest(t_refs, seeded, lowers)


def _floats(table, column):
    return pc.fill_null(table.column(column), np.nan).to_numpy().astype(float)
