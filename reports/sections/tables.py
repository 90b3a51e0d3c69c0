"""Table 2 at N = 6 (per-terrain values, worst run, success rate) and the cell status counts per solver."""
import numpy as np
import pandas as pd

from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import (
    F_L_TEXT,
    converged,
    gap_to_bound,
    instance_order,
    nearest_n,
    per_terrain,
    status_counts,
)
from roverbench.reports.data.numbers import FEW_TERRAINS, count, percent, seconds, share, sig, spread
from roverbench.reports.table_io import to_html, write_table

PAPER_NAMES = {"interior-point": "Constrained, Interior Pt", "sqp": "Constrained, SQP",
               "active-set": "Constrained, Active-Set", "quasi-newton": "Unconstrained, Quasi-Newton",
               "sa": "Simulated Annealing (simulannealbnd)"}
OURS = {"sa": "sa (ours)"}   # our own implementation, not the paper's MATLAB code
# value, title, format, worst run, whether only feasible points count (a cost counts for every run)
TABLE2_VALUES = (("mission_time", "Mission time [s]", seconds, "max", True),
                 ("improvement", "Improvement over straight line [s]", seconds, "min", True),
                 ("wall_time", "Computation time [s]", sig, "max", False),
                 ("nfev", "Objective evaluations", count, "max", False),
                 ("gap", "Gap to t_ref [%]", percent, "max", True),
                 ("gap_best", "Gap to f_L [%]", percent, "max", True))


def ns_of(runs, label):
    """'3, 10': the N values a solver ran at."""
    return ", ".join(str(n) for n in sorted(runs.loc[runs["label"] == label, "n"].unique()))


def table2_frames(runs, labels, n, tau):
    """Raw and shown Table 2 at N = n: per solver the success rate (runs passing the Moré–Wild test at tau against
    f_L, feasible), each value per terrain (median over seeds) as values or quartiles, and the worst run; plus
    the notes on empty rows."""
    success = converged(runs, tau)
    at = runs[runs["n"] == n].assign(gap_best=gap_to_bound(runs))
    instances = instance_order(at)
    raw, shown, notes = [], [], []
    for label in labels:
        cells = at[at["label"] == label]
        row = {"Method": OURS.get(label, label), "Paper (MATLAB)": PAPER_NAMES.get(label, "")}
        if cells.empty:
            notes.append(f"{label} has no cell at N = {n} (it ran at N = {ns_of(runs, label)})")
            raw.append({"solver": label, "n": n, "cells": 0})
            shown.append({**row, "Success": f"not run at N = {n}"})
            continue
        hits = int(success[cells.index].sum())
        rec = {"solver": label, "n": n, "cells": len(cells), "terrains": cells["instance"].nunique(),
               "success": hits, "success_rate": hits / len(cells)}
        row["Success"] = share(hits, len(cells))
        for value, title, fmt, worst, feasible_only in TABLE2_VALUES:
            counted = cells[cells["feasible"]] if feasible_only else cells
            per = per_terrain(counted, value, instances)
            finite = per[np.isfinite(per)]
            worst_run = counted[value].agg(worst)
            rec.update({f"{value}_median": np.median(finite) if len(finite) else np.nan,
                        f"{value}_q25": np.quantile(finite, 0.25) if len(finite) else np.nan,
                        f"{value}_q75": np.quantile(finite, 0.75) if len(finite) else np.nan,
                        f"{value}_worst": worst_run})
            several = len(finite) > FEW_TERRAINS or len(counted) > counted["instance"].nunique()
            row[title] = spread(per, fmt) + (f" (worst {fmt(worst_run)})" if several and len(finite) else "")
        raw.append(rec)
        shown.append(row)
    return pd.DataFrame(raw), pd.DataFrame(shown), notes


def terrain_note(at):
    """How the table shows terrains: each value in terrain order (naming it) or quartiles."""
    labels = at.drop_duplicates("instance").set_index("instance").loc[instance_order(at), "instance_label"]
    if len(labels) <= FEW_TERRAINS:
        return f"Each value cell lists its {len(labels)} terrain(s) in the order {' / '.join(labels)}"
    return f"Each value cell shows the median [quartiles] over the {len(labels)} terrains"


def table2(store, options, out):
    """The paper's Table 2 layout at N = options.paths_n: per-terrain values, the worst run, the success rate."""
    runs = store.runs
    n = nearest_n(runs["n"], options.paths_n)
    raw, shown, notes = table2_frames(runs, store.labels, n, options.tau)
    if n != options.paths_n:
        notes.insert(0, f"N = {options.paths_n} is not in the store; the table is at N = {n}")
    if runs["t_ref"].isna().all():
        notes.append("the store has no continuous reference t_ref: the gap to t_ref column is empty")
    return Artifact("table2", "table", f"Table 2: solvers at N = {n}",
                    f"{terrain_note(runs[runs['n'] == n])} (each terrain: the median over solver seeds), then "
                    "(worst run) when several seeds or terrains hide it; times and gaps count feasible points only. "
                    "Success: runs whose final point is feasible and within τ of f_L by the Moré–Wild test "
                    f"f(x0) − f ≥ (1 − τ)(f(x0) − f_L), τ = {options.tau:g}, f(x0) the straight line. "
                    f"{F_L_TEXT}. t_ref: the continuous optimum over all paths. A status says how a run ended, "
                    "not whether it succeeded. sa (ours) is this project's simulated annealing, not the paper's "
                    "MATLAB simulannealbnd.",
                    write_table(raw, out, "table2", shown), "; ".join(notes), to_html(shown))


def status_table(store, options, out):
    """Cells per solver and status."""
    counts = status_counts(store.runs)
    return Artifact("status_counts", "table", "Cell status per solver",
                    "converged: the solver stopped by its own test before the budget; budget: the evaluation "
                    "budget ran out; infeasible: the final point leaves the map or enters a keep-out zone; error: "
                    "it raised or returned no usable point; timeout: stopped by the harness. None of these says "
                    "the optimum was reached (see Success in Table 2). 'no value': cells without a mission time.",
                    write_table(counts, out, "status_counts"), html=to_html(counts))
