"""Success per terrain and solver, over every N and seed: where a solver's overall rate comes from (a stochastic
solver may succeed on one terrain every time and never on another)."""
import pandas as pd

from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import F0_TEXT, F_L_TEXT, converged, instance_order
from roverbench.reports.data.coverage import covered
from roverbench.reports.data.numbers import share
from roverbench.reports.data.targets import judged
from roverbench.reports.table_io import to_html, write_table

NAME = "success_by_terrain"


def success_frames(store, tau):
    """Raw (terrain, solver, success, judged, success_rate) and shown (a row per terrain, 'k/n (p %)' per solver)."""
    runs = store.runs
    passed = converged(runs, tau)
    counted = judged(runs, store.leave_one_out)
    labels = runs.drop_duplicates("instance").set_index("instance")["instance_label"]
    counts = pd.DataFrame({"instance": runs["instance"], "label": runs["label"], "hits": passed & counted,
                           "total": counted}).groupby(["instance", "label"], observed=True).sum()
    counts = counts.astype(int).to_dict("index")
    raw, shown = [], []
    for instance in instance_order(runs):
        row = {"Terrain": labels[instance]}
        for label in store.labels:
            cell = counts.get((instance, label))
            if not cell:
                row[label] = "not run"
                continue
            hits, total = cell["hits"], cell["total"]
            raw.append({"terrain": labels[instance], "solver": label, "success": hits, "judged": total,
                        "success_rate": hits / total if total else float("nan")})
            row[label] = share(hits, total)
        shown.append(row)
    return pd.DataFrame(raw), pd.DataFrame(shown)


def table(store, options, out):
    """The success table by terrain (every N and seed pooled per cell)."""
    raw, shown = success_frames(store, options.tau)
    return Artifact(NAME, "table", "Success by terrain",
                    "Each cell: the runs of one solver on one terrain (every N and solver seed) that end at a "
                    "feasible path closing all but τ of the gap between their start and f_L, "
                    f"τ = {options.tau:g}; an infeasible, failed or timed-out run fails. {F0_TEXT}. {F_L_TEXT}.",
                    write_table(raw, out, NAME, shown), html=to_html(shown), scope=covered(store.runs, "cells"))
