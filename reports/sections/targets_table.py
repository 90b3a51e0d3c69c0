"""Per terrain and N, what success is measured against: the start value f(x0) and where it comes from, the
best-known value f_L and who found it, and the target a run has to reach."""
import numpy as np
import pandas as pd

from roverbench.bench.results import anchors
from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import F0_TEXT, F_L_TEXT
from roverbench.reports.data.coverage import covered
from roverbench.reports.data.targets import circular_caveat, provenance
from roverbench.reports.table_io import to_html, write_table

NAME = "targets"
STARTS = {anchors.STRAIGHT: "the straight line", anchors.FIRST: "the slowest first feasible point of the runs",
          anchors.FINAL: "the slowest feasible final point (no first points stored)", anchors.NONE: "none"}


def straight_text(value):
    """Whether the straight line is feasible, as the table shows it."""
    return "not stored (taken as feasible)" if pd.isna(value) else "feasible" if value else "not feasible"


def finder_text(value):
    """Who found f_L, as the table shows it."""
    if not isinstance(value, str):
        return "–"
    return "the polish of the reference path" if value == anchors.REFERENCE else value


def targets_table(store, options, out):
    """One row per terrain and N: straight line feasible, f(x0) and its anchor, f_L and who found it, the target."""
    table = provenance(store.runs)
    f_l = np.where(table["f_L"] > table["f0"], table["f0"], table["f_L"])
    raw = table.drop(columns="instance").assign(
        target=anchors.targets(table["f0"], table["f_L"], options.tau), allowance=options.tau * (table["f0"] - f_l))
    shown = pd.DataFrame({"Terrain": raw["terrain"], "N": raw["n"],
                          "Straight line": raw["straight_feasible"].map(straight_text),
                          "Start value f(x0) [s]": raw["f0"].map(lambda v: f"{v:.2f}" if np.isfinite(v) else "–"),
                          "Start from": raw["anchor"].map(STARTS),
                          "f_L [s]": raw["f_L"].map(lambda v: f"{v:.2f}" if np.isfinite(v) else "–"),
                          "f_L found by": raw["f_L_by"].map(finder_text),
                          "Target [s]": raw["target"].map(lambda v: f"{v:.3f}" if np.isfinite(v) else "–"),
                          "Allowed above f_L [s]": raw["allowance"].map(lambda v: f"{v:.3g}" if np.isfinite(v)
                                                                        else "–")})
    caveat = circular_caveat(store.runs, store.leave_one_out)
    return Artifact(NAME, "table", "What success is measured against, per terrain and N",
                    f"A run succeeds when its final point is feasible and at or below the target f_L + τ (f(x0) − "
                    f"f_L), τ = {options.tau:g}: it closed all but τ of the gap between its start and the best "
                    f"known. {F0_TEXT}, never an infeasible point. {F_L_TEXT}; 'f_L found by' names the run "
                    "(solver and seed) or the reference polish that found it. The runtime ECDF's targets put ε in "
                    "place of τ." + (" Under leave-one-out each solver's own f_L is the best of the other "
                                     "solvers and the reference, not the shared value shown here."
                                     if store.leave_one_out else "") + (f" {caveat}" if caveat else ""),
                    write_table(raw, out, NAME, shown), html=to_html(shown), scope=covered(store.runs))
