"""Tables of the report: Table 2 at N = 6, status counts, and the per-terrain best-known check (issue 7)."""
import html

import numpy as np
import pandas as pd

from .aggregate import converged, lower_bounds, nearest_n, per_instance, status_counts
from .artifact import Artifact
from .store import PAPER_SCHEMES

PAPER_NAMES = {"interior-point": "Constrained, Interior Pt", "sqp": "Constrained, SQP",
               "active-set": "Constrained, Active-Set", "quasi-newton": "Unconstrained, Quasi-Newton",
               "sa": "Simulated Annealing (simulannealbnd)"}
OURS = {"sa": "sa (ours)"}   # our own implementation, not the paper's MATLAB code
TABLE2_VALUES = (("mission_time", "Mission time [s]", 1.0, "{:.2f}", "max"),
                 ("improvement", "Improvement over straight path [s]", 1.0, "{:.2f}", "min"),
                 ("wall_time", "Computation time [s]", 1.0, "{:.3g}", "max"),
                 ("nfev", "Objective evaluations", 1.0, "{:.0f}", "max"),
                 ("gap", "Gap to t_ref [%]", 100.0, "{:.3f}", "max"),
                 ("gap_best", "Gap to best-known N optimum [%]", 100.0, "{:.3f}", "max"))


def to_markdown(frame):
    """A GitHub-flavoured Markdown table of the frame's string values."""
    def cell(v):
        return "" if v is None or (isinstance(v, float) and np.isnan(v)) else str(v).replace("|", "\\|")
    lines = ["| " + " | ".join(cell(c) for c in frame.columns) + " |", "|" + "---|" * len(frame.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join(lines) + "\n"


def to_html(frame):
    """An HTML table of the frame's values, escaped."""
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in frame.columns)
    body = "".join("<tr>" + "".join(f"<td>{html.escape('' if pd.isna(v) else str(v))}</td>" for v in row) + "</tr>"
                   for row in frame.itertuples(index=False))
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def write_table(data, out, name, shown=None, markdown=True):
    """Write `name`.csv (raw numbers) and, unless markdown=False, `name`.md (the shown frame); returns the files."""
    data.to_csv(out / f"{name}.csv", index=False)
    files = [f"{name}.csv"]
    if markdown:
        (out / f"{name}.md").write_text(to_markdown(data if shown is None else shown))
        files.append(f"{name}.md")
    return files


def spread(values, fmt, scale):
    """'median [q25, q75]' of the values (just the median for one value, '–' for none)."""
    v = values.dropna() * scale
    if v.empty:
        return "–"
    if len(v) == 1:
        return fmt.format(v.iloc[0])
    return f"{fmt.format(v.median())} [{fmt.format(v.quantile(0.25))}, {fmt.format(v.quantile(0.75))}]"


def table2_frames(runs, labels, n, tau):
    """Raw and shown Table 2 at N = n: medians and quartiles over terrains of the per-terrain seed medians, the
    worst run, and the success rate (runs passing the Moré–Wild test at tau against f_L)."""
    success = converged(runs, tau)
    at = runs[runs["n"] == n]
    raw, shown = [], []
    for label in labels:
        cells = at[at["label"] == label]
        if cells.empty:
            continue
        hits = int(success[cells.index].sum())
        rec = {"solver": label, "n": n, "cells": len(cells), "success": hits, "success_rate": hits / len(cells)}
        row = {"Method": OURS.get(label, label), "Paper (MATLAB)": PAPER_NAMES.get(label, ""),
               "Success": f"{hits}/{len(cells)}"}
        for value, title, scale, fmt, worst in TABLE2_VALUES:
            per = per_instance(cells, value)[value]
            rec.update({f"{value}_median": per.median(), f"{value}_q25": per.quantile(0.25),
                        f"{value}_q75": per.quantile(0.75), f"{value}_worst": cells[value].agg(worst)})
            row[title] = spread(per, fmt, scale) + ("" if per.empty else
                                                    f" (worst {fmt.format(rec[f'{value}_worst'] * scale)})")
        raw.append(rec)
        shown.append(row)
    return pd.DataFrame(raw), pd.DataFrame(shown)


def table2(store, options, out):
    """The paper's Table 2 layout at N = options.paths_n, with the spread, the worst run and the success rate."""
    n = nearest_n(store.runs["n"], options.paths_n)
    raw, shown = table2_frames(store.runs, store.labels, n, options.tau)
    note = "" if n == options.paths_n else f"N = {options.paths_n} is not in the store; the table is at N = {n}"
    if store.runs["t_ref"].isna().all():
        note = "; ".join(filter(None, [note, "no t_ref in the store: the gap column is empty"]))
    return Artifact("table2", "table", f"Table 2: solvers at N = {n}",
                    "Medians over terrains (each terrain: median over solver seeds), [interquartile range] when "
                    "there are several terrains, (worst) over every run. Success: the runs whose final point is "
                    "feasible and passes the Moré–Wild test f(x0) − f ≥ (1 − τ)(f(x0) − f_L), "
                    f"τ = {options.tau:g}, f_L the best-known N-waypoint value; a status says how a run ended, not whether it succeeded. "
                    "sa (ours) is this project's simulated annealing, not the paper's MATLAB simulannealbnd.",
                    write_table(raw, out, "table2", shown), note, to_html(shown))


def status_table(store, options, out):
    """Cells per solver and status."""
    counts = status_counts(store.runs)
    return Artifact("status_counts", "table", "Cell status per solver",
                    "converged: the plugin stopped by its own test before the budget; budget: the evaluation "
                    "budget ran out; infeasible: the final point violates the bounds or constraints; error: it "
                    "raised or returned no usable point; timeout: killed by the harness. None of these says the "
                    "optimum was reached (see Success in Table 2). 'no value': cells without a mission time.",
                    write_table(counts, out, "status_counts"), html=to_html(counts))


def check_rows(at, schemes, f_l, rtol):
    """Per instance: each scheme's relative miss of f_L (median over its seeds) and the verdict."""
    raw, shown = [], []
    for instance, cells in at.groupby("instance", sort=False):
        best = f_l.get((instance, int(cells["n"].iloc[0])), np.nan)
        times = {s: cells.loc[cells["label"] == s, "mission_time"].median() for s in schemes}
        miss = {s: (t - best) / best for s, t in times.items()}
        reached = {s: bool(np.isfinite(m) and m <= rtol) for s, m in miss.items()}
        finite = [t for t in times.values() if np.isfinite(t)]
        agree = len(finite) == len(schemes) and (max(finite) - min(finite)) / min(finite) <= rtol
        worst = max((m for m in miss.values() if np.isfinite(m)), default=np.nan)
        if all(reached.values()):
            verdict = "all reached"
        elif agree:
            verdict = f"all agree, all missed by ≥ {min(miss.values()) * 100:.2f} %"
        else:
            verdict = f"{sum(reached.values())} of {len(schemes)} reached"
        rec = {"terrain": cells["instance_label"].iloc[0], "terrain_seed": cells["terrain_seed"].iloc[0],
               "straight_time": cells["straight_time"].median(), "f_L": best, "t_ref": cells["t_ref"].median()}
        row = {"Terrain": rec["terrain"], "Best-known [s]": f"{best:.2f}"}
        for s in schemes:
            rec.update({f"{s}_mission_time": times[s], f"{s}_miss_pct": miss[s] * 100, f"{s}_reached": reached[s]})
            row[s] = ("no value" if not np.isfinite(miss[s]) else "reached" if reached[s]
                      else f"+{miss[s] * 100:.2f} % ({times[s] - best:.1f} s)")
        rec.update({"all_reached": all(reached.values()), "schemes_agree": agree, "worst_miss_pct": worst * 100})
        row["Verdict"] = verdict
        raw.append(rec)
        shown.append(row)
    return pd.DataFrame(raw), pd.DataFrame(shown)


def best_known_check(store, options, out):
    """Did the paper's five schemes reach the best-known N = 6 optimum on each terrain, and by how much did they miss."""
    runs = store.runs
    n = nearest_n(runs["n"], options.paths_n)
    schemes = [label for label in store.labels if label in PAPER_SCHEMES]
    notes = [] if n == options.paths_n else [f"N = {options.paths_n} is not in the store; checked N = {n}"]
    if not schemes:
        schemes = store.labels
        notes.append("none of the paper's five schemes is in the store: every solver is checked")
    if runs["best_known_n"].isna().all():
        notes.append("no best_known_n in the store: the best-known value is the best any solver here found")
    at = runs[runs["n"] == n].sort_values(["terrain_seed", "instance_label"], na_position="last")
    if not (at["solver_family"] == "global").any():
        notes.append("no global-family solver (multistart, reference-polish) ran at this N: the best-known value "
                     "can only come from the schemes themselves, so an optimum they share goes unseen")
    raw, shown = check_rows(at, schemes, lower_bounds(runs), options.reach_rtol)
    reached = int(raw["all_reached"].sum())
    fooled = raw[raw["schemes_agree"] & ~raw["all_reached"]]
    summary = (f"On {reached} of {len(raw)} terrains every scheme reached the best-known N = {n} optimum "
               f"(within {options.reach_rtol * 100:g} %).")
    if len(fooled):
        summary += (f" On {len(fooled)} the schemes agreed with each other yet all missed it, by up to "
                    f"{fooled['worst_miss_pct'].max():.2f} %: agreement is no proof of a global optimum.")
    return Artifact("best_known_check", "table", f"Did the schemes reach the best-known N = {n} optimum? (issue 7)",
                    summary + " Miss = (mission − best-known) / best-known, median over a solver's seeds.",
                    write_table(raw, out, "best_known_check", shown), "; ".join(notes), to_html(shown))
