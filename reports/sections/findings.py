"""The findings at the top of index.html, in plain words, generated from the store: misses of the best path known
per terrain, success rates (with their caveat), speed ratios, feasibility with keep-out zones, start values off the
straight line, budgets, runs that waited, vehicle model differences; and reference warnings."""
import numpy as np
import pandas as pd

from roverbench.bench.results.anchors import FIRST, STRAIGHT
from roverbench.bench.results.annotate import lower_end
from roverbench.reports.data.aggregate import converged, feasible, misses, nearest_n
from roverbench.reports.data.classes import model_order
from roverbench.reports.data.labels import budget_at
from roverbench.reports.data.numbers import sig
from roverbench.reports.data.targets import circular_caveat, independent, judged, provenance
from roverbench.reports.sections import left_out
from roverbench.reports.sections.model_error import model_differences
from roverbench.reports.sections.success_by_terrain import success_frames
from roverbench.reports.sections.timing import WAIT_RATIO, not_the_solvers

MAX_LISTED = 4           # terrains named per solver group before "and k more"
REFERENCE_RTOL = 1e-6    # a feasible time this far below t_ref_lower (relative) proves the reference wrong


def joined(names):
    """'a', 'a and b', 'a, b and c'."""
    names = list(names)
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def reference_warnings(runs):
    """One warning naming the terrains where a feasible mission time lies below the lower end t_ref_lower of the
    continuous reference's interval (flagged by the harness as reference_violated, or found here), or none."""
    ok = feasible(runs)
    below = ok[ok["mission_time"].to_numpy(float) < lower_end(ok) * (1 - REFERENCE_RTOL)]
    terrains = sorted(set(runs.loc[runs["reference_violated"], "instance_label"]) | set(below["instance_label"]))
    if not terrains:
        return []
    return [f"The continuous reference is wrong on {len(terrains)} terrain(s): {joined(terrains)}. A feasible "
            "path found there is faster than t_ref_lower, the lower end of the interval the optimum should lie in "
            "(t_ref is a feasible path's time, an upper bound): the gaps to t_ref on those terrains are not "
            "trustworthy (the gaps to the best-known value f_L are)."]


def first_few(names):
    """The first MAX_LISTED names joined, and 'and k more' for the rest."""
    names = list(names)
    if len(names) > MAX_LISTED:
        return ", ".join(names[:MAX_LISTED]) + f" and {len(names) - MAX_LISTED} more"
    return joined(names)


def best_path_text(runs):
    """What 'the best path known' is, for the first sentence that uses it."""
    polished = independent(runs).any()
    return ("the fastest path with that many waypoints any run" + (", or the polish of the reference path," if polished
                                                                   else "") + " found there")


def miss_text(row):
    """How one solver missed on one terrain: by how much, or how many of its runs failed."""
    if np.isnan(row.time):
        return "no feasible result"
    if np.isinf(row.time):
        return f"{int(row.failed)} of {int(row.cells)} runs failed, the others +{sig(row.usable_miss * 100)} %"
    return f"+{sig(row.miss * 100)} %"


def miss_findings(runs, n, rtol):
    """Which solvers miss f_L at N = n on which terrains and by how much; solvers with the same misses are grouped.
    A run that failed (infeasible, error, timeout) is a miss."""
    table = misses(runs, n, rtol)
    terrains = table["instance"].nunique()
    label_of = runs.drop_duplicates("instance").set_index("instance")["instance_label"]
    groups, clean = {}, []
    for label, rows in table.groupby("label", observed=True, sort=False):
        missed = rows[~rows["reached"]].sort_values("miss", ascending=False, na_position="first")
        if missed.empty:
            clean.append(str(label))
            continue
        parts = [f"{label_of[r.instance]} ({miss_text(r)})" for r in missed.itertuples()]
        more = f" and {len(parts) - MAX_LISTED} more" if len(parts) > MAX_LISTED else ""
        key = (len(missed), ", ".join(parts[:MAX_LISTED]) + more)
        groups.setdefault(key, []).append(str(label))
    found = []
    for (k, text), labels in groups.items():
        defined = "" if found else f" ({best_path_text(runs)})"
        found.append(f"At N = {n} waypoints, {joined(labels)} end{'s' if len(labels) == 1 else ''} more than "
                     f"{rtol * 100:g} % slower than the best path known{defined} on {k} of {terrains} terrain(s): "
                     f"{text}.")
    if clean:
        found.append(f"At N = {n} waypoints, {joined(clean)} reach{'es' if len(clean) == 1 else ''} the best path "
                     f"known on every terrain{'' if found else f' ({best_path_text(runs)})'}.")
    return found


def split(labels, given):
    """The labels in two groups: solvers that worked alone, and those given the continuous reference path."""
    return [label for label in labels if label not in given], [label for label in labels if label in given]


GIVEN = ("Solvers given the continuous reference path, ranked apart because they start from another method's "
         "answer")


def success_finding(runs, labels, tau, given=(), leave_one_out=False):
    """Success rate per solver over every N, best first; solvers given the reference ranked in their own group, and
    a caveat where the best path known came only from the solvers ranked."""
    passed = converged(runs, tau)

    judged_runs = judged(runs, leave_one_out)

    def ranking(group):
        ran = [label for label in group if (runs["label"] == label).any()]
        judged = [label for label in ran if (judged_runs & (runs["label"] == label)).any()]
        rates = sorted(((passed[judged_runs & (runs["label"] == label)].mean(), label) for label in judged),
                       key=lambda r: -r[0])
        return ", ".join([f"{label} {rate * 100:.0f} %" for rate, label in rates]
                         + [f"{label} (no other result to judge it against)" for label in ran if label not in judged])
    alone, helped = split(labels, given)
    against = "the best path known without its own runs" if leave_one_out else "the best path known"
    line = (f"Success rate over every terrain and N (a run succeeds when it ends at a feasible path that closes all "
            f"but {tau * 100:g} % of the gap between its start and {against}; an infeasible, failed or timed-out "
            f"run fails): {ranking(alone) or 'none'}.")
    if helped:
        line += f" {GIVEN}: {ranking(helped)}."
    caveat = circular_caveat(runs, leave_one_out)
    return [line + (f" {caveat}" if caveat else "")]


def speed_finding(runs, n, given=()):
    """Median time per solve at N = n (the reference's time included for the solvers given it): the fastest solver
    and how many times slower the others are; solvers given the reference ranked apart, and those timed on another
    machine than the first store's only named with their times."""
    at = runs[(runs["n"] == n) & np.isfinite(runs["total_time"])]
    elsewhere = at["cross_machine"].astype(bool) if "cross_machine" in at else pd.Series(False, index=at.index)
    away = at[elsewhere].groupby("label", observed=True)["total_time"].median().dropna().sort_values()
    at = at[~elsewhere]
    times = at.groupby("label", observed=True)["total_time"].median().sort_values()
    alone, helped = split(list(times.index), given)
    if not alone or not times[alone[0]] > 0:
        return []
    ratios = ", ".join(f"{label} {sig(times[label] / times[alone[0]])}×" for label in alone[1:])
    line = (f"Speed at N = {n} waypoints (median computation time per solve, in processor time where a worker "
            f"shared its core): ") + (
        f"{alone[0]} is the fastest at {sig(times[alone[0]])} s; the others take {ratios} as long." if ratios
        else f"{alone[0]} takes {sig(times[alone[0]])} s.")
    if helped:
        line += (f" {GIVEN} (their time includes computing it): "
                 + ", ".join(f"{label} {sig(times[label])} s" for label in helped) + ".")
    if len(away):
        line += (" Timed on another machine (cross-machine, not ranked): "
                 + ", ".join(f"{label} {sig(t)} s" for label, t in away.items()) + ".")
    return [line]


def feasibility_finding(runs, labels, given=()):
    """Share of feasible final points per solver on the problems with keep-out zones (none without zones)."""
    zoned = runs[runs["has_zones"]]
    if zoned.empty:
        return []

    def ranking(group):
        rates = [(zoned.loc[zoned["label"] == label, "feasible"].mean(), label) for label in group
                 if (zoned["label"] == label).any()]
        return ", ".join(f"{label} {rate * 100:.0f} %" for rate, label in sorted(rates, key=lambda r: -r[0]))
    alone, helped = split(labels, given)
    line = (f"With keep-out zones ({len(zoned)} runs), the share of runs ending at a path outside every zone: "
            f"{ranking(alone) or 'none'}.")
    return [line + (f" {GIVEN}: {ranking(helped)}." if helped and ranking(helped) else "")]


def anchor_finding(runs):
    """Where the straight line is not feasible, from what a run's progress is measured instead (none otherwise)."""
    problems = provenance(runs)
    moved = problems[problems["anchor"] != STRAIGHT]
    if moved.empty:
        return []
    where = [f"{terrain} (N = {', '.join(str(n) for n in rows['n'])})" for terrain, rows in
             moved.groupby("terrain", sort=False)]
    firsts = (moved["anchor"] == FIRST).all()
    start = ("the slowest first feasible path the solvers found there" if firsts
             else "the slowest feasible path known there")
    return [f"On {len(moved)} of {len(problems)} terrain and N pairs the straight line is not a feasible path (it "
            f"crosses a keep-out zone or a slope too steep): {joined(where)}. There a run's progress is measured from "
            f"{start} instead of from the straight line."]


def budget_finding(runs, labels, n):
    """The budgets at N = n when they differ between solvers (a solver run at several budgets is several labels)."""
    at = runs[runs["n"] == n]
    budgets = {}
    for label in labels:
        values = at.loc[at["label"] == label, "budget"].dropna().unique()
        if len(values) == 1:
            budgets[label] = budget_at(values[0], n)
    if len(set(budgets.values())) < 2:
        return []
    by_budget = {}
    for label, text in budgets.items():
        by_budget.setdefault(text, []).append(label)
    several = sorted({str(s) for s, k in at.groupby("solver")["label"].nunique().items() if k > 1})
    line = (f"Budgets differ at N = {n} waypoints: "
            + "; ".join(f"{text} charged evaluations for {joined(group)}" for text, group in by_budget.items())
            + " (a value costs one evaluation; a gradient or a constraint evaluation its declared share). Success "
            "and speed compare runs that were allowed different amounts of work.")
    if several:
        line += f" {joined(several)} ran at several budgets, each shown as its own solver."
    return [line]


def timing_finding(runs):
    """How many runs took far more wall time than processor time (none when no run did)."""
    flagged = not_the_solvers(runs)
    if flagged.empty:
        return []
    return [f"{len(flagged)} of {len(runs)} runs took more than {WAIT_RATIO:g}× their processor time in wall time "
            f"({joined(sorted(set(flagged['label'].astype(str))))}; listed in the table of runs whose time is not the "
            "solver's): the extra time went to waiting for a processor or to compiling code, so their times "
            "overstate what the solver needed."]


def model_finding(runs):
    """How far the best mission times of the vehicle models are apart (none with one model)."""
    if runs["vehicle_model"].nunique() < 2:
        return []
    diffs, base = model_differences(runs), model_order(runs["vehicle_model"].unique())[0]
    return [f"Vehicle models: the best {model} mission time differs from the best {base} one by a median of "
            f"{sig(values.median() * 100)} % (from {sig(values.min() * 100)} to "
            f"{sig(values.max() * 100)} %) over {len(values)} terrain and N pairs."
            for model, values in diffs.items() if len(values)]


def terrain_spread_finding(store, tau):
    """For each stochastic solver whose success rate differs between terrains: its lowest and highest rate and
    where (the success-by-terrain table has every solver)."""
    raw, _ = success_frames(store, tau)
    stochastic = set(store.runs.loc[store.runs["stochastic"].astype(bool), "label"])
    lines = []
    for label, rows in raw[raw["solver"].isin(stochastic) & (raw["judged"] > 0)].groupby("solver", sort=False):
        low, high = rows["success_rate"].min(), rows["success_rate"].max()
        if low == high:
            continue
        where = {rate: first_few(rows.loc[rows["success_rate"] == rate, "terrain"]) for rate in (low, high)}
        lines.append(f"{label}'s success rate depends on the terrain (each over its N and seeds): {low * 100:.0f} % "
                     f"on {where[low]}, {high * 100:.0f} % on {where[high]} (the success-by-terrain table has "
                     f"every solver and terrain).")
    return lines


def findings(store, options):
    """(warnings, findings): the red warnings and the plain findings of the store, as text lines."""
    runs, n, given = store.runs, nearest_n(store.runs["n"], options.paths_n), store.reference_labels
    lines = (left_out.findings(store) + miss_findings(runs, n, options.reach_rtol)
             + success_finding(runs, store.labels, options.tau, given, store.leave_one_out)
             + terrain_spread_finding(store, options.tau)
             + speed_finding(runs, n, given) + feasibility_finding(runs, store.labels, given) + anchor_finding(runs)
             + budget_finding(runs, store.labels, n) + timing_finding(runs) + model_finding(runs))
    return reference_warnings(runs), lines
