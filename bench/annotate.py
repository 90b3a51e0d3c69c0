"""After a grid: the reference columns of every runs row (t_ref, gap, best_known_n, gap_best).

best_known_n (f_L) is the least mission time of every feasible point the store evaluated for the same
problem key (the key includes N): final points of rows of any status, and every best-so-far value of the
traces (a run cut by its budget or ended by an error still found what it found), and the
reference-seeded optimum of that problem when known; solvers such as reference-polish count like any other.
"""
import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from roverbench.bench.status import FEASIBLE_TOL

COLUMNS = ("t_ref", "gap", "best_known_n", "gap_best")


def best_known(store):
    """problem key -> least feasible mission time the store evaluated (rows of every status and traces)."""
    runs = store.read("runs", columns=["key", "problem_key", "mission_time", "bound_violation",
                                       "feasible"]).to_pandas()
    feasible = runs.feasible.astype("boolean").fillna(runs.bound_violation <= FEASIBLE_TOL)   # rows predating it
    finals = runs[feasible.to_numpy(bool) & np.isfinite(runs.mission_time)]
    best = finals.groupby("problem_key").mission_time.min()
    traces = store.read("traces", columns=["key", "best_mission_time"]).to_pandas()
    problem_of = runs.set_index("key").problem_key
    traced = traces.assign(problem_key=traces.key.map(problem_of)).dropna(subset=["problem_key"])
    best = best.combine(traced.groupby("problem_key").best_mission_time.min(), min, fill_value=np.inf)
    return best[np.isfinite(best)].to_dict()


def annotate(store, t_refs, seeded=None):
    """Rewrite the runs parts whose reference columns change; t_refs maps problem key -> t_ref [s],
    seeded problem key -> the reference-seeded optimum [s] (rows of other problems keep their t_ref)."""
    best = best_known(store)
    for key, value in (seeded or {}).items():
        best[key] = min(best.get(key, np.inf), value)

    def update(table):
        keys = table.column("problem_key").to_pylist()
        mission = _floats(table, "mission_time")
        t_ref = np.array([t_refs.get(k, np.nan) for k in keys], dtype=float)
        t_ref = np.where(np.isnan(t_ref), _floats(table, "t_ref"), t_ref)
        best_n = np.array([best.get(k, np.nan) for k in keys], dtype=float)
        new = {"t_ref": t_ref, "gap": (mission - t_ref) / t_ref,
               "best_known_n": best_n, "gap_best": (mission - best_n) / best_n}
        if all(np.array_equal(new[c], _floats(table, c), equal_nan=True) for c in COLUMNS):
            return None
        for column in COLUMNS:
            table = table.set_column(table.schema.get_field_index(column), column, pa.array(new[column]))
        return table

    with np.errstate(invalid="ignore", divide="ignore"):
        store.rewrite_runs(update)


def _floats(table, column):
    return pc.fill_null(table.column(column), np.nan).to_numpy().astype(float)
