"""The findings at the top of index.html, generated from the store: misses of the best-known optimum per terrain,
success rates, speed ratios, feasibility with keep-out zones, vehicle model differences; and reference warnings."""
import numpy as np

from roverbench.reports.data.aggregate import converged, feasible, misses, nearest_n
from roverbench.reports.data.classes import model_order
from roverbench.reports.data.numbers import sig
from roverbench.reports.sections.model_error import model_differences

MAX_LISTED = 4           # terrains named per solver group before "and k more"
REFERENCE_RTOL = 1e-6    # a feasible time this far below t_ref (relative) proves t_ref wrong


def joined(names):
    """'a', 'a and b', 'a, b and c'."""
    names = list(names)
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def reference_warnings(runs):
    """One warning naming the terrains whose continuous reference t_ref is above a feasible mission time (flagged by
    the harness as reference_violated, or found here), or none."""
    ok = feasible(runs)
    below = ok[ok["mission_time"] < ok["t_ref"] * (1 - REFERENCE_RTOL)]
    terrains = sorted(set(runs.loc[runs["reference_violated"], "instance_label"]) | set(below["instance_label"]))
    if not terrains:
        return []
    return [f"The continuous reference t_ref is wrong on {len(terrains)} terrain(s): {joined(terrains)}. A "
            "feasible path found there is faster than t_ref, which should be a lower bound: the gaps to t_ref on "
            "those terrains are not trustworthy (the gaps to the best-known value f_L are)."]


def miss_findings(runs, n, rtol):
    """Which solvers miss f_L at N = n on which terrains and by how much; solvers with the same misses are grouped."""
    table = misses(runs, n, rtol)
    terrains = table["instance"].nunique()
    label_of = runs.drop_duplicates("instance").set_index("instance")["instance_label"]
    groups, clean = {}, []
    for label, rows in table.groupby("label", observed=True, sort=False):
        missed = rows[~rows["reached"]].sort_values("miss", ascending=False, na_position="first")
        if missed.empty:
            clean.append(str(label))
            continue
        parts = [f"{label_of[r.instance]} ({'no feasible result' if np.isnan(r.miss) else f'+{sig(r.miss * 100)} %'})"
                 for r in missed.itertuples()]
        more = f" and {len(parts) - MAX_LISTED} more" if len(parts) > MAX_LISTED else ""
        key = (len(missed), ", ".join(parts[:MAX_LISTED]) + more)
        groups.setdefault(key, []).append(str(label))
    found = [f"At N = {n}, {joined(labels)} miss{'es' if len(labels) == 1 else ''} the best-known optimum f_L "
             f"(by more than {rtol * 100:g} %) on {k} of {terrains} terrain(s): {text}."
             for (k, text), labels in groups.items()]
    if clean:
        found.append(f"At N = {n}, {joined(clean)} reach{'es' if len(clean) == 1 else ''} f_L on every terrain.")
    return found


def success_finding(runs, labels, tau):
    """Success rate per solver over every N, best first."""
    passed = converged(runs, tau)
    rates = sorted(((passed[runs["label"] == label].mean(), label) for label in labels
                    if (runs["label"] == label).any()), key=lambda r: -r[0])
    return [f"Success over every terrain and N (final point feasible and within τ = {tau:g} of f_L): "
            + ", ".join(f"{label} {rate * 100:.0f} %" for rate, label in rates) + "."]


def speed_finding(runs, n):
    """Median wall time per solve at N = n: the fastest solver and how many times slower the others are."""
    at = runs[(runs["n"] == n) & np.isfinite(runs["wall_time"])]
    wall = at.groupby("label", observed=True)["wall_time"].median().sort_values()
    if len(wall) < 2 or not wall.iloc[0] > 0:
        return []
    ratios = ", ".join(f"{label} {sig(t / wall.iloc[0])}×" for label, t in wall.iloc[1:].items())
    return [f"Speed at N = {n} (median wall time per solve): {wall.index[0]} is the fastest at "
            f"{sig(wall.iloc[0])} s; the others take {ratios} as long."]


def feasibility_finding(runs, labels):
    """Share of feasible final points per solver on the problems with keep-out zones (none without zones)."""
    zoned = runs[runs["has_zones"]]
    if zoned.empty:
        return []
    rates = [(zoned.loc[zoned["label"] == label, "feasible"].mean(), label) for label in labels
             if (zoned["label"] == label).any()]
    return [f"With keep-out zones ({len(zoned)} runs), the share of feasible final points: "
            + ", ".join(f"{label} {rate * 100:.0f} %" for rate, label in sorted(rates, key=lambda r: -r[0])) + "."]


def model_finding(runs):
    """How far the best mission times of the vehicle models are apart (none with one model)."""
    if runs["vehicle_model"].nunique() < 2:
        return []
    diffs, base = model_differences(runs), model_order(runs["vehicle_model"].unique())[0]
    return [f"Vehicle models: the best {model} mission time differs from the best {base} one by a median of "
            f"{sig(values.median() * 100)} % (from {sig(values.min() * 100)} to "
            f"{sig(values.max() * 100)} %) over {len(values)} terrain and N pairs."
            for model, values in diffs.items() if len(values)]


def findings(store, options):
    """(warnings, findings): the red warnings and the plain findings of the store, as text lines."""
    runs, n = store.runs, nearest_n(store.runs["n"], options.paths_n)
    lines = (miss_findings(runs, n, options.reach_rtol) + success_finding(runs, store.labels, options.tau)
             + speed_finding(runs, n) + feasibility_finding(runs, store.labels) + model_finding(runs))
    return reference_warnings(runs), lines
