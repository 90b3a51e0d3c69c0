"""After a grid: the reference columns of every runs row (t_ref, gap, best_known_n, gap_best).

best_known_n is the least mission time over the store's "ok" rows of the same problem key (the key
includes N), feasible to FEASIBLE metres, and the reference-seeded optimum of that problem when known;
solvers such as reference-polish in the grid count like any other.
"""
import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

FEASIBLE = 1e-9     # m of bound violation still counted as feasible
COLUMNS = ("t_ref", "gap", "best_known_n", "gap_best")


def best_known(store):
    """problem key -> least feasible "ok" mission time in the store."""
    runs = store.read("runs", columns=["problem_key", "status", "mission_time", "bound_violation"]).to_pandas()
    ok = runs[(runs.status == "ok") & (runs.bound_violation <= FEASIBLE) & np.isfinite(runs.mission_time)]
    return ok.groupby("problem_key").mission_time.min().to_dict()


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
