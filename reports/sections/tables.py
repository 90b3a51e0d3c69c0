"""Table 2 at N = 6 (per-terrain values, worst run, success rate) and the cell status counts per solver."""
import numpy as np
import pandas as pd

from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import (
    F0_TEXT,
    F_L_TEXT,
    converged,
    gap_to_bound,
    instance_order,
    nearest_n,
    per_terrain,
    status_counts,
)
from roverbench.reports.data.coverage import covered
from roverbench.reports.data.first_hit import charged, grad_cost, more_wild_targets, run_hits
from roverbench.reports.data.labels import budget_at
from roverbench.reports.data.numbers import FEW_TERRAINS, count, never, percent, seconds, share, sig, spread
from roverbench.reports.data.targets import circular_caveat, judged
from roverbench.reports.table_io import to_html, write_table

PAPER_NAMES = {"interior-point": "Constrained, Interior Pt", "sqp": "Constrained, SQP",
               "active-set": "Constrained, Active-Set", "quasi-newton": "Unconstrained, Quasi-Newton",
               "sa": "Simulated Annealing (simulannealbnd)"}
OURS = {"sa": "sa (ours)"}   # our own implementation, not the paper's MATLAB code
# value, title, format, worst run, whether only feasible points count (a cost counts for every run); a title of
# None: the CSV only
TABLE2_VALUES = (("mission_time", "Mission time [s]", seconds, "max", True),
                 ("improvement", "Improvement over straight line [s]", seconds, "min", True),
                 ("total_time", "Computation time [s]", sig, "max", False),
                 ("time_to_target", "Time to target [s]", never(sig), "max", False),
                 ("evals", "Charged evaluations", count, "max", False),
                 ("gap", "Gap to t_ref [%]", percent, "max", True),
                 ("gap_best", "Gap to f_L [%]", percent, "max", True),
                 ("evals_to_target", None, count, "max", False),
                 *((counter, None, count, "max", False) for counter in ("nfev", "ngev", "ncev", "ncgev")))


def ns_of(runs, label):
    """'3, 10': the N values a solver ran at."""
    return ", ".join(str(n) for n in sorted(runs.loc[runs["label"] == label, "n"].unique()))


def with_costs(store, options, at):
    """The rows at one N with their charged evaluations and the first-hit wall time and evaluations of their
    Moré–Wild target (inf: never reached; the reference's time included for its users)."""
    runs = store.runs
    hits = run_hits(store, options, more_wild_targets(at, options.tau)).set_index("key")
    evals = charged(at["nfev"], at["ngev"], at["gradient"], grad_cost(store, options), at["charged"])
    return at.assign(gap_best=gap_to_bound(runs).loc[at.index], evals=evals,
                     time_to_target=at["key"].map(hits["wall"]), evals_to_target=at["key"].map(hits["evals"]))


def quartiles(known):
    """Median, q25 and q75 of known per-terrain values (NaN when none); with an infinite cost among them the
    nearest order statistics, since interpolating towards infinity is undefined."""
    if not len(known):
        return np.nan, np.nan, np.nan
    method = "linear" if np.isfinite(known).all() else "nearest"
    return tuple(np.quantile(known, [0.5, 0.25, 0.75], method=method))


def worst_of(values, how):
    """The worst run's value: the largest (or least) of the known values, inf counted."""
    known = values[~np.isnan(values.to_numpy(float))]
    return known.agg(how) if len(known) else np.nan


def table2_frames(store, options, n):
    """Raw and shown Table 2 at N = n: per solver its budget, the success rate (runs passing the Moré–Wild test at
    options.tau against f_L, feasible), each value per terrain (median over seeds) as values or quartiles, and the
    worst run; plus the notes on empty rows."""
    runs, labels = store.runs, store.labels
    success = converged(runs, options.tau)
    at = with_costs(store, options, runs[runs["n"] == n])
    instances = instance_order(at)
    raw, shown, notes = [], [], []
    for label in labels:
        cells = at[at["label"] == label]
        name = label.split(" [")[0]
        row = {"Method": OURS.get(label, label) + (" (given the reference)" if label in store.reference_labels
                                                   else ""),
               "Paper (MATLAB)": PAPER_NAMES.get(name, "") if label == name or label.startswith(f"{name} [budget")
               else "", "Budget": "–"}
        if cells.empty:
            notes.append(f"{label} has no cell at N = {n} (it ran at N = {ns_of(runs, label)})")
            raw.append({"solver": label, "n": n, "cells": 0})
            shown.append({**row, "Success": f"not run at N = {n}"})
            continue
        verdicts = judged(cells, store.leave_one_out)
        hits, counted = int(success[cells.index[verdicts]].sum()), int(verdicts.sum())
        budgets = sorted(cells["budget"].dropna().unique())
        rec = {"solver": label, "n": n, "cells": len(cells), "terrains": cells["instance"].nunique(),
               "budget": budgets[0] if len(budgets) == 1 else np.nan, "success": hits, "judged": counted,
               "success_rate": hits / counted if counted else np.nan,
               "uses_reference": label in store.reference_labels}
        row["Budget"] = " / ".join(budget_at(b, n) for b in budgets) or "unknown"
        row["Success"] = share(hits, counted) if counted else "no other result to judge it against"
        for value, title, fmt, worst, feasible_only in TABLE2_VALUES:
            counted = cells[cells["feasible"]] if feasible_only else cells
            per = per_terrain(counted, value, instances, costs=not feasible_only)
            known = per[~np.isnan(per)]
            worst_run = worst_of(counted[value], worst)
            median, q25, q75 = quartiles(known)
            rec.update({f"{value}_median": median, f"{value}_q25": q25, f"{value}_q75": q75,
                        f"{value}_worst": worst_run})
            if title is None:
                continue
            several = len(known) > FEW_TERRAINS or len(counted) > counted["instance"].nunique()
            row[title] = spread(per, fmt) + (f" (worst {fmt(worst_run)})" if several and len(known) else "")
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
    raw, shown, notes = table2_frames(store, options, n)
    if n != options.paths_n:
        notes.insert(0, f"N = {options.paths_n} is not in the store; the table is at N = {n}")
    if runs["t_ref"].isna().all():
        notes.append("the store has no continuous reference t_ref: the gap to t_ref column is empty")
    caveat = circular_caveat(runs[runs["n"] == n], store.leave_one_out)
    return Artifact("table2", "table", f"Table 2: solvers at N = {n}",
                    f"{terrain_note(runs[runs['n'] == n])} (each terrain: the median over solver seeds), then "
                    "(worst run) when several seeds or terrains hide it; times and gaps count feasible points only. "
                    "Budget: the charged evaluations each run may spend (a value costs 1; gradients, constraint "
                    "values and their Jacobians their declared share of it). "
                    "Success: runs whose final point is feasible and within τ of f_L by the Moré–Wild test "
                    f"f(x0) − f ≥ (1 − τ)(f(x0) − f_L), τ = {options.tau:g}; an infeasible, failed or timed-out "
                    f"run is a failure. {F0_TEXT} (the targets table names it per terrain). {F_L_TEXT}. "
                    "Computation time: the wall time of the solve until it stopped, plus the time of the "
                    "continuous reference for a solver given it; time to target: the same clock when the run "
                    "first reached the Moré–Wild target ('never' where it did not). Charged evaluations: the "
                    "budget spent (the CSV has the values, gradients, constraint values and Jacobians counted). "
                    "t_ref: the time of a feasible path over all paths, an upper bound on the continuous optimum "
                    "(which lies above t_ref_lower, by the reference's estimate). A status says how a run ended, "
                    "not whether it succeeded. sa (ours) is this project's simulated annealing, not the paper's "
                    "MATLAB simulannealbnd." + (f" {caveat}" if caveat else ""),
                    write_table(raw, out, "table2", shown), "; ".join(notes), to_html(shown),
                    scope=covered(runs[runs["n"] == n]))


def status_table(store, options, out):
    """Cells per solver and status."""
    counts = status_counts(store.runs)
    return Artifact("status_counts", "table", "Cell status per solver",
                    "converged: the solver stopped by its own test before the budget; budget: the evaluation "
                    "budget ran out; infeasible: the final point leaves the map or enters a keep-out zone; error: "
                    "it raised or returned no usable point; timeout: stopped by the harness. None of these says "
                    "the optimum was reached (see Success in Table 2). 'no value': cells without a mission time.",
                    write_table(counts, out, "status_counts"), html=to_html(counts),
                    scope=covered(store.runs, "cells"))
