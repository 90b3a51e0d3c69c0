"""Statistics the figures and tables share: medians over seeds and instances, the best-known value f_L."""
import numpy as np
import pandas as pd

from roverbench.bench.results import anchors
from roverbench.bench.results.contract import STATUSES

F_L_TEXT = ("f_L: the best-known N-waypoint mission time of the terrain, the least feasible time the store evaluated "
            "there (any solver, any evaluation, and with a reference the polish of its path)")
F0_TEXT = ("f(x0): the start value, the straight line's time where that line is feasible, else the worst first "
           "feasible point the solvers found there")


def per_instance(runs, value):
    """Median of `value` over solver seeds, per (label, n, instance); cells without a finite value are left out."""
    finite = runs[np.isfinite(runs[value])]
    return finite.groupby(["label", "n", "instance"], observed=True)[value].median().reset_index()


def feasible(runs):
    """Rows whose point has a finite mission time and is feasible (on the map, out of every keep-out zone)."""
    return runs[np.isfinite(runs["mission_time"]) & runs["feasible"]]


def usable(runs):
    """Boolean Series: runs whose final point can pass a verdict (feasible, finite, and a status that is neither
    infeasible, error nor timeout); every other run is a miss."""
    return anchors.final_counts(runs)


def lower_bound_of(rows, runs):
    """f_L of each row (runs, trace rows or records: matched to their run by key), as an array aligned with rows:
    the shared f_L of its terrain and N, or under leave-one-out the best of the other solvers (targets.py)."""
    return rows["key"].map(runs.set_index("key")["f_L"]).to_numpy(float)


def gap_to_bound(runs):
    """Per row, (mission time − f_L) / f_L of its (instance, n); NaN where the point is not feasible."""
    f_l = lower_bound_of(runs, runs)
    gap = (runs["mission_time"].to_numpy(float) - f_l) / f_l
    return pd.Series(np.where(runs.index.isin(feasible(runs).index), gap, np.nan), index=runs.index)


def more_wild_target(runs, tau):
    """Per row, the time the Moré–Wild test asks for: f ≤ f_L + τ(f(x0) − f_L), i.e.
    f(x0) − f ≥ (1 − τ)(f(x0) − f_L), f(x0) the run's start value (anchors.start_values)."""
    return anchors.targets(runs["f0"], runs["f_L"], tau)


def converged(runs, tau):
    """Boolean per row: the run's final point is usable (feasible, not failed) and passes the Moré–Wild test."""
    with np.errstate(invalid="ignore"):
        passed = runs["mission_time"].to_numpy(float) <= more_wild_target(runs, tau)
    return pd.Series(passed & usable(runs).to_numpy(bool), index=runs.index)


def nearest_n(available, wanted):
    """The N in `available` closest to `wanted` (ties go to the smaller N)."""
    values = sorted(set(int(n) for n in pd.unique(np.asarray(available))))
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


def per_terrain(cells, value, instances, how="median", costs=False):
    """`value` per instance in `instances` order: the median over seeds (or `how`) of the finite values (with
    costs, also of infinite ones: a target never reached), NaN where the instance has none."""
    values = cells[value].to_numpy(float)
    known = cells[~np.isnan(values) if costs else np.isfinite(values)]
    return known.groupby("instance")[value].agg(how).reindex(instances).to_numpy(float)


def misses(runs, n, rtol):
    """Per (instance, label) that ran at N = n: cells, failed (runs that are a miss by their status or an infeasible
    point), the median over seeds of the mission times with a failed run counted as never arriving ('time': inf
    when at least half failed, NaN when none is usable), f_L, the relative miss (time − f_L) / f_L and whether it is
    at most rtol; usable_time and usable_miss: the same over the usable runs alone (for the text of a miss)."""
    at = runs[runs["n"] == n]
    ok = usable(at)
    times = at.assign(time=at["mission_time"].where(ok, np.inf), failed=~ok, f_L=lower_bound_of(at, runs))
    keys = ["instance", "label"]
    grouped = times.groupby(keys, observed=True)
    table = pd.DataFrame({"cells": grouped.size(), "failed": grouped["failed"].sum(),
                          "time": grouped["time"].median(), "f_L": grouped["f_L"].min()})
    table["time"] = table["time"].where(table["failed"] < table["cells"], np.nan)
    table = table.join(times[ok].groupby(keys, observed=True)["time"].median().rename("usable_time"))
    with np.errstate(invalid="ignore"):
        table["miss"] = (table["time"] - table["f_L"]) / table["f_L"]
        table["usable_miss"] = (table["usable_time"] - table["f_L"]) / table["f_L"]
    table["reached"] = table["miss"] <= rtol
    return table.reset_index()
