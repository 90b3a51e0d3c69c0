"""What every verdict of the report is judged against, per run: the start value f0 and its anchor, the best-known
value f_L (shared, or without the run's own solver: leave-one-out) and who found f_L. The rule itself is
bench/results/anchors.py, shared with compare's gate."""
from dataclasses import replace

import numpy as np
import pandas as pd

from roverbench.bench.results import anchors

PROBLEM = ["instance", "n"]     # one problem of the report: a terrain at one N
LEAVE_ONE_OUT = ("leave-one-out: every verdict judges a solver against the best value of the other solvers and of "
                 "the reference on that terrain and N, never against its own points")


def trace_points(traces):
    """Each traced run's least best-so-far value as a (key, mission_time) point, in the runs' order (None without
    traces): a best-known value needs no record but a run's best."""
    if traces is None or traces.empty or "best_mission_time" not in traces:
        return None
    least = traces.groupby("key", observed=True, sort=True)["best_mission_time"].min()
    return pd.DataFrame({"key": least.index, "mission_time": least.to_numpy(float)})


def found_by(runs, holder, least):
    """Per row, who found its problem's shared f_L: the store's best_known_by, else (an older store) the solver and
    seed of the least feasible point the store holds (`holder`, `least`: anchors.least_points), or "reference" when
    best_known_n is below every one of them."""
    stored = runs["best_known_by"].where(runs["best_known_by"].astype(str) != "") if "best_known_by" in runs \
        else pd.Series(np.nan, index=runs.index, dtype=object)
    stored = stored.groupby([runs[c] for c in PROBLEM]).transform("first")
    held = np.unique(holder[holder >= 0])
    names = dict(zip(held, (f"{solver} seed {int(seed)}" for solver, seed in
                            zip(runs["solver"].to_numpy()[held], runs["seed"].to_numpy()[held]))))
    who = np.array([names.get(row) for row in holder], dtype=object)
    stored_value = runs["best_known_n"].to_numpy(float)
    below = np.isfinite(stored_value) & ~(least <= stored_value * (1 + 1e-12))
    derived = np.where(below, anchors.REFERENCE, who)
    derived = pd.Series(derived, index=runs.index).where(np.isfinite(runs["f_L_shared"]), None)
    return stored.where(stored.notna(), derived)


def attach(runs, traces, notes):
    """Add f0, anchor, f_L_shared, f_L_others (without the row's own solver label), f_L (the shared one) and
    f_L_by to normalized runs (in place), noting what an older store lacked."""
    points = trace_points(traces)
    start = anchors.start_values(runs, PROBLEM)
    runs["f0"], runs["anchor"] = start["f0"], start["anchor"]
    holder, least = anchors.least_points(runs, PROBLEM, points)
    runs["f_L_shared"] = anchors.best_values(runs, PROBLEM, least=least)
    runs["f_L_others"] = anchors.best_values_without_own(runs, PROBLEM, "label", points)
    runs["f_L"] = runs["f_L_shared"]
    runs["f_L_by"] = found_by(runs, holder, least)
    if runs["straight_feasible"].isna().all():
        notes.append("the store does not say whether the straight line is feasible (an older store): it is taken "
                     "as feasible, so the start value of every success test is the straight line's time")
    if (runs["anchor"] == anchors.FINAL).any():
        notes.append("the store has no first feasible values (an older store): where the straight line is not "
                     "feasible, the start value is the worst feasible final point instead")
    if ("best_known_by" not in runs or runs["best_known_by"].isna().all()) and runs["f_L_shared"].notna().any():
        notes.append("the store does not say who found the best-known values (an older store): the report names "
                     "the run holding the least feasible time, or the reference when the stored value is lower")
    return runs


def for_options(store, options):
    """The store judged as the options ask: with leave_one_out every run's f_L is the best of the other solvers and
    the reference (f_L_others), else the shared f_L."""
    if bool(options.leave_one_out) == store.leave_one_out:
        return store
    column = "f_L_others" if options.leave_one_out else "f_L_shared"
    notes = [n for n in store.notes if n != LEAVE_ONE_OUT] + ([LEAVE_ONE_OUT] if options.leave_one_out else [])
    return replace(store, runs=store.runs.assign(f_L=store.runs[column]), notes=notes,
                   leave_one_out=bool(options.leave_one_out))


def provenance(runs):
    """Per problem (instance, n): its label, N, straight line feasible, f0, anchor, f_L and who found it, in the
    report's order."""
    first = runs.sort_values(["terrain_seed", "instance_label", "n"], na_position="last")
    first = first.drop_duplicates(PROBLEM)
    said = first["straight_feasible"].astype("boolean")
    return pd.DataFrame({"instance": first["instance"], "terrain": first["instance_label"], "n": first["n"],
                         "straight_feasible": said, "straight_time": first["straight_time"], "f0": first["f0"],
                         "anchor": first["anchor"], "f_L": first["f_L_shared"], "f_L_by": first["f_L_by"]})


def independent(runs):
    """Per row: its problem's shared f_L came from the reference-seeded optimum, not from a solver being ranked."""
    return runs["f_L_by"].astype(str).eq(anchors.REFERENCE)


def finders(runs):
    """Per problem whose f_L a solver found (not the reference): that solver's name, without its seed."""
    problems = runs.drop_duplicates(PROBLEM)
    own = problems[problems["f_L_shared"].notna() & ~independent(problems)]
    return anchors.finder_solver(own["f_L_by"].fillna("an unnamed run").astype(str))


def circular_caveat(runs, leave_one_out):
    """A sentence on the problems whose f_L only the solvers being ranked found (empty when the reference found
    every one): there a solver's success can be agreement with itself."""
    found = finders(runs)
    if found.empty:
        return ""
    problems = runs.drop_duplicates(PROBLEM)
    who = ", ".join(f"{name} on {k}" for name, k in found.value_counts().items())
    text = (f"On {len(found)} of {len(problems)} terrain and N pairs the best path known was found by one of the "
            f"solvers ranked here ({who}), not by an independent method (the polish of the reference path): ")
    if leave_one_out:
        return text + ("here each solver is judged against the best of the other solvers and the reference "
                       "(leave-one-out), never against its own runs.")
    return text + ("there a solver can succeed by matching its own result, which proves no optimum. The report "
                   "option --leave-one-out judges each solver against the best of the others instead.")


def judged(runs, leave_one_out):
    """Boolean Series: the runs a success verdict counts. Under leave-one-out a run with no other solver's or the
    reference's result on its terrain and N has nothing to be judged against and gets no verdict; otherwise every
    run counts (an unknown f_L means no run there was feasible: all of them failed)."""
    return runs["f_L"].notna() | (not leave_one_out)
