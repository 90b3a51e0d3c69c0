"""COCO-style runtime ECDF: the share of (run, target) pairs reached vs first-hit evaluations per waypoint and vs
wall time, one panel per N range (COCO draws one per dimension)."""
from roverbench.bench.cell.charges import RANGES, range_index, range_label
from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import F0_TEXT, F_L_TEXT
from roverbench.reports.data.first_hit import PRECISIONS, precision_targets, run_hits
from roverbench.reports.sections.profiles import cost_caption, draw_labels, rho
from roverbench.reports.style import footnote, legend, log_ticks, plt, reference_handle, save
from roverbench.reports.table_io import write_table

COLUMNS = ["label", "key", "instance_label", "n", "n_range", "seed", "target", "evals", "evals_per_n", "wall"]
MEASURES = (("evals_per_n", "charged evaluations / N"), ("wall", "wall time [s]"))
TARGET_TEXT = ("Target ε reached: best-so-far feasible time ≤ f_L + ε (f(x0) − f_L), i.e. all but the share ε of the "
               "achievable improvement made")


def pairs(store, options):
    """Every (run, target ε) pair with its first-hit charged evaluations (in all and per waypoint), wall time (inf
    when the run never reached it) and the N range of its run."""
    table = run_hits(store, options, precision_targets(store.runs))
    return table.assign(evals_per_n=table["evals"] / table["n"],
                        n_range=table["n"].map({n: range_label(n) for n in table["n"].unique()}))[COLUMNS]


def shares(table, measure, budgets):
    """Per label: the fraction of its (run, target) pairs reached within each budget."""
    return {label: rho(rows[measure], budgets) for label, rows in table.groupby("label", observed=True)}


def ranges_of(table):
    """The N ranges (bench/cell/charges.py) the pairs cover, in order, as their labels."""
    present = sorted({range_index(n) for n in table["n"].unique()})
    return [range_label(RANGES[i][0]) for i in present]


def figure(store, options, colors, out, name="runtime_ecdf", of=""):
    """ECDF panels, a row per measure (evaluations per waypoint, wall time) and a column per N range, plus
    runtime_ecdf.csv; `name` and `of` (a title's end) for a figure of part of the store."""
    table = pairs(store, options)
    ranges = ranges_of(table)
    fig, axes = plt.subplots(len(MEASURES), len(ranges), figsize=(6 * len(ranges), 4.4 * len(MEASURES)),
                             squeeze=False)
    for row, (measure, what) in zip(axes, MEASURES):
        for ax, span in zip(row, ranges):
            at = table[table["n_range"] == span]
            by_label = {label: rows[measure].to_numpy(float) for label, rows in at.groupby("label", observed=True)}
            draw_labels(ax, by_label, store, colors)
            log_ticks(ax, "x")
            ax.set_xlabel(f"first-hit {what}")
            ax.set_ylabel("fraction of (run, target) pairs reached [-]")
            ax.set_title(f"{span}: {at['key'].nunique()} runs × {len(PRECISIONS)} targets")
    legend(axes[0][0], reference_handle(store))
    fig.subplots_adjust(hspace=0.35)
    footnote(fig, f"{TARGET_TEXT}. {F0_TEXT}. {F_L_TEXT}.")
    csv = write_table(table.rename(columns={"label": "solver"}), out, name, markdown=False)
    return Artifact(name, "figure", f"Runtime ECDF{of} (COCO-style, targets ε = 1e-1 … 1e-7 of the improvement)",
                    f"Targets: a run reaches precision ε when its best-so-far feasible time f ≤ f_L + ε (f(x0) − "
                    f"f_L), for ε = 1e-1 … 1e-7: it has made all but the share ε of the improvement from its start "
                    f"to the best known, so a run at its start has reached none. {F0_TEXT}. {F_L_TEXT}. Each "
                    "solver's curve is the share of its (run, target) pairs over every terrain, N and seed of the "
                    "panel's N range reached within the budget; top: charged evaluations divided by N, bottom: wall "
                    "time. " + cost_caption(store, options), save(fig, out, name) + csv)
