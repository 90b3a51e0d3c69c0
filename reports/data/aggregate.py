"""Statistics the figures and tables share: medians over seeds and instances, the best-known value f_L."""
import numpy as np
import pandas as pd

from roverbench.bench.results.contract import STATUSES

F_L_TEXT = ("f_L: the best-known N-waypoint mission time of the terrain, the least feasible time the store evaluated "
            "there (any solver, any evaluation)")


def per_instance(runs, value):
    """Median of `value` over solver seeds, per (label, n, instance); cells without a finite value are left out."""
    finite = runs[np.isfinite(runs[value])]
    return finite.groupby(["label", "n", "instance"], observed=True)[value].median().reset_index()


def feasible(runs):
    """Rows whose point has a finite mission time and is feasible (on the map, out of every keep-out zone)."""
    return runs[np.isfinite(runs["mission_time"]) & runs["feasible"]]


def lower_bounds(runs):
    """f_L per (instance, n): best_known_n when the store has it, else the best feasible time any solver found."""
    best_found = feasible(runs).groupby(["instance", "n"])["mission_time"].min()
    best_known = runs.dropna(subset=["best_known_n"]).groupby(["instance", "n"])["best_known_n"].min()
    return best_known.combine_first(best_found).rename("f_L")


def lower_bound_of(rows, runs):
    """f_L (from `lower_bounds(runs)`) of each row's (instance, n), as an array aligned with rows."""
    return lower_bounds(runs).reindex(pd.MultiIndex.from_arrays([rows["instance"], rows["n"]])).to_numpy(float)


def gap_to_bound(runs):
    """Per row, (mission time − f_L) / f_L of its (instance, n); NaN where the point is not feasible."""
    f_l = lower_bound_of(runs, runs)
    gap = (runs["mission_time"].to_numpy(float) - f_l) / f_l
    return pd.Series(np.where(runs.index.isin(feasible(runs).index), gap, np.nan), index=runs.index)


def more_wild_target(runs, tau):
    """Per row, the time the Moré–Wild test asks for: f ≤ f_L + τ(f(x0) − f_L), i.e.
    f(x0) − f ≥ (1 − τ)(f(x0) − f_L);
    f(x0) the straight-line time, f_L capped at f(x0) (the straight line is a feasible point too)."""
    f0 = runs["straight_time"].to_numpy(float)
    f_l = np.fmin(lower_bound_of(runs, runs), f0)
    return f_l + tau * (f0 - f_l)


def converged(runs, tau):
    """Boolean per row: the run's final point is feasible and passes the Moré–Wild test with tolerance tau."""
    with np.errstate(invalid="ignore"):
        passed = runs["mission_time"].to_numpy(float) <= more_wild_target(runs, tau)
    return pd.Series(passed & runs.index.isin(feasible(runs).index), index=runs.index)


def nearest_n(available, wanted):
    """The N in `available` closest to `wanted` (ties go to the smaller N)."""
    values = sorted(set(int(n) for n in available))
    if not values:
        raise ValueError("no N values to choose from")
    return min(values, key=lambda n: (abs(n - wanted), n))


def status_counts(runs):
    """Cells per solver and status (every status the harness writes, plus any other one found), with totals."""
    statuses = list(dict.fromkeys([*STATUSES, *sorted(runs["status"].unique())]))
    table = pd.crosstab(runs["label"], pd.Categorical(runs["status"], categories=statuses), dropna=False)
    table = table.reindex(columns=statuses, fill_value=0)
    table["no value"] = runs.groupby("label", observed=False)["mission_time"].apply(lambda v: int(v.isna().sum()))
    table["total"] = table[statuses].sum(axis=1)
    table.index.name = "solver"
    table.columns.name = None
    return table.reset_index()


def instance_order(runs):
    """The instances of `runs` in report order: by terrain seed (none last), then label."""
    first = runs.drop_duplicates("instance").sort_values(["terrain_seed", "instance_label"], na_position="last")
    return list(first["instance"])


def per_terrain(cells, value, instances, how="median"):
    """`value` per instance in `instances` order: the median over seeds (or `how`) of the finite values, NaN where
    the instance has none."""
    finite = cells[np.isfinite(cells[value])]
    return finite.groupby("instance")[value].agg(how).reindex(instances).to_numpy(float)


def misses(runs, n, rtol):
    """Per (instance, label) that ran at N = n: cells, the median over seeds of the feasible mission times ('time',
    NaN when none is feasible), f_L, the relative miss (time − f_L) / f_L and whether it is at most rtol."""
    at = runs[runs["n"] == n]
    keys = ["instance", "label"]
    table = at.groupby(keys, observed=True).size().rename("cells").to_frame()
    table = table.join(feasible(at).groupby(keys, observed=True)["mission_time"].median().rename("time"))
    table["f_L"] = lower_bounds(runs).reindex(
        pd.MultiIndex.from_arrays([table.index.get_level_values("instance"), np.full(len(table), n)])).to_numpy()
    table["miss"] = (table["time"] - table["f_L"]) / table["f_L"]
    table["reached"] = table["miss"] <= rtol
    return table.reset_index()
