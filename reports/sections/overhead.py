"""The companion of the paper's Fig. 5: per solver, the time per evaluation split into the objective's part (time
inside the harness's counted calls, the store's `objective_time`) and the solver's own (the rest of the solve)."""
import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from roverbench.reports.artifact import Artifact
from roverbench.reports.data.coverage import covered
from roverbench.reports.data.first_hit import charged, grad_cost
from roverbench.reports.data.numbers import count, sig
from roverbench.reports.style import log_ticks, plt, save
from roverbench.reports.table_io import to_html, write_table

NAME = "overhead"
PARTS = (("objective_us", "objective", "o"), ("solver_us", "solver's own", "s"), ("total_us", "whole solve", "|"))


def per_evaluation(runs, g):
    """Per run with a measured objective time: charged evaluations (the stored count; older stores nfev + g·ngev,
    g = 0 for forward differences) and µs per evaluation of the whole solve, inside the objective and outside it
    (the solver's own)."""
    objective = runs["objective_time"]
    evals = charged(runs["nfev"], runs["ngev"], runs["gradient"], g, runs["charged"])
    timed = np.isfinite(objective) & np.isfinite(runs["wall_time"]) & (evals > 0)
    rows = runs.loc[timed, ["label"]].assign(evals=evals[timed], wall=runs.loc[timed, "wall_time"],
                                             objective=objective[timed])
    per = 1e6 / rows["evals"]
    return rows.assign(total_us=rows["wall"] * per, objective_us=rows["objective"] * per,
                       solver_us=(rows["wall"] - rows["objective"]) * per, share=rows["objective"] / rows["wall"])


def summary(per_run, labels):
    """Per solver (report order): runs, median evaluations, median µs per evaluation of each part, objective share."""
    medians = per_run.groupby("label", observed=True).agg(
        runs=("evals", "size"), evals=("evals", "median"), total_us=("total_us", "median"),
        objective_us=("objective_us", "median"), solver_us=("solver_us", "median"), share=("share", "median"))
    return medians.reindex([label for label in labels if label in medians.index]).rename_axis("solver").reset_index()


def shown(table):
    """The table as the page shows it."""
    return pd.DataFrame({"Solver": table["solver"], "Runs": table["runs"],
                         "Evaluations (median)": table["evals"].map(count),
                         "Whole solve [µs/eval]": table["total_us"].map(lambda v: sig(v, 3)),
                         "Objective [µs/eval]": table["objective_us"].map(lambda v: sig(v, 3)),
                         "Solver's own [µs/eval]": table["solver_us"].map(lambda v: sig(v, 3)),
                         "Objective share [%]": (table["share"] * 100).map(lambda v: sig(v, 3))})


def figure(table, colors, out):
    """Per solver a row of markers on a log axis: µs per evaluation inside the objective, outside it, in all."""
    fig, ax = plt.subplots(figsize=(9, 0.45 * len(table) + 1.6))
    rows = np.arange(len(table))[::-1]
    shades = [colors.get(label, "0.3") for label in table["solver"]]
    for column, text, marker in PARTS:
        paint = {"facecolors": "none", "edgecolors": shades} if marker == "s" else {"c": shades}
        ax.scatter(table[column], rows, marker=marker, s=80 if marker == "|" else 36, label=text, linewidths=1.4,
                   **paint)
    for row, (total, share) in zip(rows, zip(table["total_us"], table["share"])):
        ax.annotate(f"{share * 100:.0f} % objective", (total, row), xytext=(8, -3), textcoords="offset points",
                    fontsize=8)
    ax.set_yticks(rows, table["solver"])
    ax.set_xscale("log")
    low, high = ax.get_xlim()
    ax.set_xlim(low, high * 1.6)                     # room for the share beside the last marker
    log_ticks(ax, axis="x")
    ax.set_xlabel("µs per charged evaluation (median over runs)")
    ax.set_title("Time per evaluation: the objective's and the solver's own")
    ax.legend(handles=[Line2D([], [], ls="", marker=marker, mfc="none" if marker == "s" else "0.3", color="0.3",
                              label=text) for _, text, marker in PARTS], loc="lower right")
    return save(fig, out, NAME)


def artifacts(store, options, colors, out):
    """The overhead figure and table when the store has objective times, else nothing."""
    g = grad_cost(store, options)
    per_run = per_evaluation(store.runs, g)
    table = summary(per_run, store.labels)
    if table.empty:
        return []
    files = figure(table, colors, out) + write_table(table, out, NAME, shown(table))
    return [Artifact(NAME, "figure", "Time per evaluation: objective and solver overhead (companion of Fig. 5)",
                     "Per solver, the median over its runs of the solve's wall time per charged evaluation "
                     "(as the budget counts them: a value 1, a gradient, constraint evaluation or Jacobian its "
                     "declared share), split into the time inside the harness's counted objective calls (values, "
                     "gradients, constraints: the problem's cost, the harness's counting included) and the rest (the "
                     "solver's own: its library's bookkeeping, linear algebra, random numbers). Objective share: the "
                     "median of objective time over wall time.", files, html=to_html(shown(table)),
                     scope=covered(store.runs.loc[per_run.index]))]
