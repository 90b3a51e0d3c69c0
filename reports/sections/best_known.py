"""Per terrain: did each solver reach the best-known N = 6 optimum f_L, by how much did it miss, do the paper's
schemes agree with each other (agreement of local solvers is no proof of a global optimum)."""
import numpy as np
import pandas as pd

from roverbench.bench.results.anchors import REFERENCE
from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import F_L_TEXT, instance_order, misses, nearest_n
from roverbench.reports.data.coverage import covered
from roverbench.reports.data.store import PAPER_SCHEMES
from roverbench.reports.data.targets import circular_caveat, independent
from roverbench.reports.table_io import to_html, write_table


def cell_text(row, statuses):
    """What one solver did on one terrain: reached, the miss in % and s, or why there is no value; runs that failed
    (infeasible, error, timeout) are misses, named."""
    if row is None:
        return "not run"
    failed = int(row["failed"])
    if failed == row["cells"]:
        return "no feasible result (" + ", ".join(statuses) + ")"
    runs = f"{failed} of {int(row['cells'])} runs failed"
    if row["reached"]:
        return "reached" + (f" ({runs})" if failed else "")
    if not np.isfinite(row["time"]):
        return f"missed: {runs}, the others +{row['usable_miss'] * 100:.2f} %"
    return f"+{row['miss'] * 100:.2f} % ({row['time'] - row['f_L']:.1f} s)" + (f", {runs}" if failed else "")


def verdict(rows, group, rtol):
    """The group's verdict on one terrain (all reached, all agree yet all missed, or how many reached), whether its
    solvers agree within rtol, and how many reached."""
    found = [rows[s] for s in group if s in rows]
    times = [r["time"] for r in found if np.isfinite(r["time"])]
    reached = sum(bool(r["reached"]) for r in found)
    agree = len(times) == len(group) and (max(times) - min(times)) / min(times) <= rtol
    if reached == len(group):
        return "all reached", agree, reached
    if agree and not reached:
        return f"all agree, all missed by ≥ {min(r['miss'] for r in found) * 100:.2f} %", agree, reached
    return f"{reached} of {len(group)} reached", agree, reached


def found_text(rec):
    """Who found f_L, as the table shows it."""
    if not isinstance(rec["f_L_by"], str):
        return "–"
    return "the polish of the reference path" if rec["f_L_by"] == REFERENCE else rec["f_L_by"]


def check_rows(runs, at, labels, group, rtol):
    """Raw and shown rows, one per terrain, with a column per solver."""
    table = misses(runs, int(at["n"].iloc[0]), rtol).set_index(["instance", "label"]).to_dict("index")
    terrains = dict(list(at.groupby("instance", sort=False)))
    statuses = at.groupby(["instance", "label"], observed=True)["status"].unique().to_dict()
    raw, shown = [], []
    for instance in instance_order(at):
        cells = terrains[instance]
        rows = {label: table[(instance, label)] for label in labels if (instance, label) in table}
        best = cells["f_L_shared"].min()
        rec = {"terrain": cells["instance_label"].iloc[0], "terrain_seed": cells["terrain_seed"].iloc[0],
               "straight_time": cells["straight_time"].median(), "f_L": best, "f_L_by": cells["f_L_by"].iloc[0],
               "t_ref": cells["t_ref"].median()}
        row = {"Terrain": rec["terrain"], "Best-known f_L [s]": f"{best:.2f}", "f_L found by": found_text(rec)}
        for label in labels:
            r = rows.get(label)
            rec.update({f"{label}_mission_time": np.nan if r is None else r["time"],
                        f"{label}_miss_pct": np.nan if r is None else r["miss"] * 100,
                        f"{label}_reached": r is not None and bool(r["reached"])})
            row[label] = cell_text(r, sorted(statuses.get((instance, label), ())))
        text, agree, group_reached = verdict(rows, group, rtol)
        group_misses = [rows[s]["miss"] for s in group if s in rows and np.isfinite(rows[s]["miss"])]
        rec.update({"all_reached": group_reached == len(group), "schemes_agree": agree,
                    "fooled": agree and not group_reached,
                    "worst_miss_pct": max(group_misses, default=np.nan) * 100,
                    "solvers_reached": sum(bool(r["reached"]) for r in rows.values()), "solvers": len(rows)})
        row["Paper's schemes" if set(group) <= set(PAPER_SCHEMES) else "Verdict"] = text
        row["Every solver"] = f"{rec['solvers_reached']} of {len(rows)} reached"
        raw.append(rec)
        shown.append(row)
    return pd.DataFrame(raw), pd.DataFrame(shown)


def best_known_check(store, options, out):
    """Did every solver reach the best-known N = 6 optimum on each terrain, and by how much did it miss."""
    runs = store.runs
    n = nearest_n(runs["n"], options.paths_n)
    group = [label for label in store.labels if label in PAPER_SCHEMES]
    notes = [] if n == options.paths_n else [f"N = {options.paths_n} is not in the store; checked N = {n}"]
    if not group:
        group = store.labels
        notes.append("none of the paper's five schemes is in the store: the verdict is over every solver")
    if runs["best_known_n"].isna().all():
        notes.append("the store has no best-known values from the harness: "
                     "f_L is the best final time any solver here found")
    at = runs[runs["n"] == n]
    if not (at["solver_family"] == "global").any() and not independent(at).any():
        notes.append("no global solver (multistart, reference-polish) ran at this N: the best-known value can only "
                     "come from the solvers shown, so an optimum they all miss goes unseen")
    raw, shown = check_rows(runs, at, store.labels, group, options.reach_rtol)
    reached = int(raw["all_reached"].sum())
    fooled = raw[raw["fooled"]]
    who = "paper scheme" if set(group) <= set(PAPER_SCHEMES) else "solver"
    summary = (f"On {reached} of {len(raw)} terrains every {who} reached the best-known N = {n} optimum "
               f"(within {options.reach_rtol * 100:g} %).")
    if len(fooled):
        summary += (f" On {len(fooled)} they agreed with each other yet all missed it, by up to "
                    f"{fooled['worst_miss_pct'].max():.2f} %: agreement is no proof of a global optimum.")
    return Artifact("best_known_check", "table", f"Did the solvers reach the best-known N = {n} optimum?",
                    f"{summary} {F_L_TEXT}; 'f_L found by' names the run (solver and seed) or the reference "
                    "polish that found it. Miss = (mission − f_L) / f_L of a solver's median over its seeds, a run "
                    "that failed (infeasible, error or timeout) counted as never arriving: at least half failed is "
                    "a miss, and any failed run is named. 'not run': the solver has no cell on that terrain at this "
                    "N; 'no feasible result': none of its cells ended at a feasible point (their statuses named)."
                    + (f" {caveat}" if (caveat := circular_caveat(at, store.leave_one_out)) else ""),
                    write_table(raw, out, "best_known_check", shown), "; ".join(notes), to_html(shown),
                    scope=covered(at))
