"""A section per problem class (smooth, rugged, constrained, real): each solver's feasible-success rate and gap to
the best feasible value f_L over the class, and its paths over one terrain of the class with the keep-out zones."""
import numpy as np
import pandas as pd

from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import F_L_TEXT, converged, gap_to_bound, instance_order, nearest_n
from roverbench.reports.data.classes import CLASSES
from roverbench.reports.data.coverage import covered
from roverbench.reports.data.numbers import percent, share
from roverbench.reports.data.targets import circular_caveat, judged
from roverbench.reports.sections.fig_paths import paths_figure, pick_instance
from roverbench.reports.table_io import to_html, write_table

NAMES = [f"{kind}_{cls}" for cls in CLASSES for kind in ("class", "paths")]   # every name this module can write


def solver_row(cells, success, gap, constrained, leave_one_out=False):
    """Raw and shown row of one solver over one class's cells (success over the runs with a verdict: targets.judged)."""
    ok = cells[cells["feasible"] & np.isfinite(cells["mission_time"])]
    verdicts = judged(cells, leave_one_out)
    hits, counted = int(success[cells.index[verdicts]].sum()), int(verdicts.sum())
    per_cell = gap[ok.index].groupby([ok["instance"], ok["n"]]).median()
    worst = gap[ok.index].max()
    rec = {"cells": len(cells), "feasible": len(ok), "success": hits,
           "success_rate": hits / counted if counted else np.nan,
           "gap_median_pct": per_cell.median() * 100, "gap_worst_pct": worst * 100}
    row = {"Runs": len(cells), "Feasible": share(len(ok), len(cells)), "Feasible success": share(hits, counted),
           "Gap to f_L, median [%]": percent(per_cell.median()), "Gap to f_L, worst [%]": percent(worst)}
    if constrained:
        rec["max_violation_worst"] = cells["max_violation"].max()
        rec["constraint_mode"] = ", ".join(sorted(set(cells["constraint_mode"]) - {""}))
        row["Deepest zone intrusion [m]"] = f"{rec['max_violation_worst']:.3f}"   # feasible up to 0.001 m
        row["Zones handled"] = rec["constraint_mode"] or "–"
    return rec, row


def class_table(store, cls, options, out):
    """Per solver over the class's every terrain and N: runs, feasible share, feasible-success rate, gap to f_L."""
    runs = store.runs
    at = runs[runs["problem_class"] == cls]
    success, gap = converged(runs, options.tau), gap_to_bound(runs)
    raw, shown, absent = [], [], []
    for label in store.labels:
        cells = at[at["label"] == label]
        if cells.empty:
            absent.append(label)
            raw.append({"solver": label, "cells": 0})
            shown.append({"Solver": label, "Runs": "not run on this class"})
            continue
        rec, row = solver_row(cells, success, gap, cls == "constrained", store.leave_one_out)
        raw.append({"solver": label, **rec})
        shown.append({"Solver": label, **row})
    terrains, ns = at["instance"].nunique(), ", ".join(str(n) for n in sorted(at["n"].unique()))
    shown = pd.DataFrame(shown)
    return Artifact(f"class_{cls}", "table", f"{CLASSES[cls]}: every solver",
                    f"{terrains} terrain(s), N = {ns}, every run. Feasible: the final point stays on the map and "
                    "out of every keep-out zone. Feasible success: feasible and within τ = "
                    f"{options.tau:g} of f_L by the Moré–Wild test from the start value of the targets table "
                    "(infeasible, failed and timed-out runs count as failures). Gap to f_L over the feasible runs: "
                    "median over (terrain, N) of the median over seeds, and the worst "
                    f"run. {F_L_TEXT}." + (" Zones handled: native (the solver takes the constraints) or penalty "
                                           "(the harness's penalty rounds)." if cls == "constrained" else "")
                    + (f" {caveat}" if (caveat := circular_caveat(at, store.leave_one_out)) else ""),
                    write_table(pd.DataFrame(raw), out, f"class_{cls}", shown),
                    "; ".join(f"{label} did not run on this class" for label in absent), to_html(shown),
                    scope=covered(at))


def drawn_at(runs, instance, options):
    """(instance, N) of a paths figure of that instance: the N nearest options.paths_n."""
    return instance, nearest_n(runs.loc[runs["instance"] == instance, "n"], options.paths_n)


def artifacts(store, options, colors, out):
    """The table and the paths figure (its first terrain) of every class the store holds, in the classes' order; a
    class whose first terrain and N are fig2's gets no second copy of that figure."""
    runs = store.runs
    fig2 = drawn_at(runs, pick_instance(runs, options.terrain_seed)[0], options)
    made = []
    for cls in [c for c in CLASSES if (runs["problem_class"] == c).any()]:
        table = class_table(store, cls, options, out)
        first = instance_order(runs[runs["problem_class"] == cls])[0]
        if drawn_at(runs, first, options) == fig2:
            table.caption += " The paths on this class's first terrain are in fig2_paths."
            made.append(table)
        else:
            made += [table, paths_figure(store, first, options.paths_n, colors, out, f"paths_{cls}",
                                         f"{CLASSES[cls]}: paths")]
    return made
