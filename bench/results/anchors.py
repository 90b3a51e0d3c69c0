"""The success rule, written once for the report and for compare's gate: per row of a runs DataFrame, the start
value f0 and the anchor that gave it, the best-known value f_L (shared, or without the row's own solver), and the
Moré–Wild target f_L + τ (f0 − f_L). Pure pandas and numpy; `by` names the columns of one problem (terrain and N).
"""
import numpy as np
import pandas as pd

from roverbench.bench.results.contract import FAILED

STRAIGHT = "straight line"              # f0: the straight line's time, the line being feasible
FIRST = "first feasible points"         # f0: the largest of the runs' first feasible values (the line is not)
FINAL = "feasible final points"         # f0: the largest feasible final value (a store without first values)
NONE = "no feasible point"              # nothing feasible is known: no target
REFERENCE = "reference"                 # best_known_by of the reference-seeded optimum (results/annotate.py)


def _column(runs, name, default):
    """A column of runs as a Series, `default` where the frame lacks it (an older store)."""
    return runs[name] if name in runs else pd.Series(default, index=runs.index)


def _numbers(runs, name):
    return pd.to_numeric(_column(runs, name, np.nan), errors="coerce").astype(float)


def final_counts(runs):
    """Boolean Series: rows whose final point counts, for f_L and for a verdict: a finite mission time, a status
    outside FAILED (an infeasible, failed or timed-out run is a miss) and feasible where the row says."""
    feasible = _column(runs, "feasible", True).astype("boolean").fillna(True).astype(bool)
    return np.isfinite(_numbers(runs, "mission_time")) & ~runs["status"].isin(FAILED) & feasible


def _groups(runs, by):
    """The group number of every row (one group per problem)."""
    return runs.groupby(list(by), dropna=False, sort=False, observed=True).ngroup()


def start_values(runs, by):
    """DataFrame (f0, anchor) aligned with runs: the straight line's time where that line is feasible (a row that
    does not say takes its group's word; a store that predates the column has it taken as feasible), else the
    largest first feasible value of the group's runs, else (no first values stored) the largest feasible final
    value. Never an infeasible point."""
    group = _groups(runs, by)
    said = _column(runs, "straight_feasible", pd.NA).astype("boolean")
    crossed = (~said).fillna(False).groupby(group).transform("any").to_numpy(bool)
    straight = _numbers(runs, "straight_time").groupby(group).transform("max").to_numpy(float)
    first = _numbers(runs, "first_feasible").groupby(group).transform("max").to_numpy(float)
    final = _numbers(runs, "mission_time").where(final_counts(runs)).groupby(group).transform("max").to_numpy(float)
    f0 = np.where(~crossed, straight, np.where(np.isfinite(first), first, final))
    anchor = np.select([~np.isfinite(f0), ~crossed, np.isfinite(first)], [NONE, STRAIGHT, FIRST], FINAL)
    return pd.DataFrame({"f0": f0, "anchor": anchor}, index=runs.index)


def _candidates(runs, points):
    """(row position, value) of every feasible value known per row: its counting final point and `points`
    (key, mission_time: e.g. trace values) of its key."""
    position = pd.Series(np.arange(len(runs)), index=runs["key"].to_numpy())
    ok = final_counts(runs).to_numpy(bool)
    rows = [pd.DataFrame({"row": np.flatnonzero(ok), "value": _numbers(runs, "mission_time").to_numpy()[ok]})]
    if points is not None and len(points):
        at = points["key"].map(position)
        known = at.notna() & np.isfinite(pd.to_numeric(points["mission_time"], errors="coerce"))
        rows.append(pd.DataFrame({"row": at[known].astype(int).to_numpy(),
                                  "value": points.loc[known, "mission_time"].to_numpy(float)}))
    return pd.concat(rows, ignore_index=True)


def least_points(runs, by, points=None):
    """(holder, value) arrays aligned with runs: per row, the position of the row holding its group's least
    counting final time or `points` value (the first such among equals; -1 where the group has none) and that
    value (NaN there)."""
    group = _groups(runs, by).to_numpy()
    found = _candidates(runs, points)
    order = np.argsort(found["value"].to_numpy(float), kind="stable")
    row, value = found["row"].to_numpy()[order], found["value"].to_numpy(float)[order]
    first = np.unique(group[row], return_index=True)[1]        # each group's least, the first among equals
    groups = group.max() + 1 if len(group) else 0
    holder, least = np.full(groups, -1), np.full(groups, np.nan)
    holder[group[row[first]]], least[group[row[first]]] = row[first], value[first]
    return holder[group], least[group]


def best_values(runs, by, points=None, least=None):
    """f_L per row (a Series): the least of its group's best_known_n, counting final times and `points` (`least`:
    least_points(runs, by, points)[1], when the caller has it already)."""
    group = _groups(runs, by).to_numpy()
    stored = _numbers(runs, "best_known_n").groupby(group).transform("min").to_numpy(float)
    least = least_points(runs, by, points)[1] if least is None else least
    return pd.Series(np.fmin(least, stored), index=runs.index)


def finder_solver(by):
    """The solver a best_known_by names ("SOLVER seed S" -> "SOLVER"; "reference" stays)."""
    return by.str.replace(r" seed -?\d+$", "", regex=True)


def best_values_without_own(runs, by, own, points=None):
    """f_L per row without the points of its own solver (`own`: the column naming each row's solver as it is
    ranked): the least counting final times and `points` of the group's other solvers, and best_known_n unless
    best_known_by names the row's `solver` (without best_known_by: only where best_known_n is below every point
    the frame holds, so that it came from the reference), and the reference-seeded optimum (reference_seeded)
    always. NaN where nothing but its own points is known."""
    group = _groups(runs, by).to_numpy()
    owner = runs[own].astype(str).to_numpy()
    found = _candidates(runs, points)
    table = pd.DataFrame({"group": group[found["row"]], "own": owner[found["row"]], "value": found["value"]})
    least = table.groupby(["group", "own"])["value"].min().unstack("own")
    result = np.full(len(runs), np.nan)
    for name in np.unique(owner):
        rows = owner == name
        others = least.drop(columns=name, errors="ignore").min(axis=1)
        result[rows] = others.reindex(group[rows]).to_numpy(float)
    stored = _numbers(runs, "best_known_n").groupby(group).transform("min").to_numpy(float)
    named = pd.Series(_column(runs, "best_known_by", None).to_numpy(object), index=runs.index)
    named = named.where(named.notna()).groupby(group).transform("first")
    everything = table.groupby("group")["value"].min().reindex(group).to_numpy(float)
    below_all = ~(everything <= stored * (1 + 1e-12))
    independent = np.where(named.isna(), below_all,
                           finder_solver(named.fillna("").astype(str)).to_numpy() != runs["solver"].astype(str))
    seeded = _numbers(runs, "reference_seeded").groupby(group).transform("min").to_numpy(float)
    return pd.Series(np.fmin(np.fmin(result, np.where(independent, stored, np.nan)), seeded), index=runs.index)


def targets(f0, f_l, tau):
    """The Moré–Wild target f_L + τ (f0 − f_L) as an array: a point f passes when f0 − f ≥ (1 − τ)(f0 − f_L).
    f_L is capped at f0 (a feasible value: the cap never admits an infeasible one); NaN (nothing passes) where f0
    or f_L is unknown."""
    f0, f_l = np.asarray(f0, float), np.asarray(f_l, float)
    f_l = np.where(f_l > f0, f0, f_l)
    return f_l + tau * (f0 - f_l)
