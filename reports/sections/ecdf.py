"""COCO-style runtime ECDF: the share of (run, target) pairs reached vs first-hit evaluations and wall time."""
from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import F_L_TEXT
from roverbench.reports.data.first_hit import PRECISIONS, precision_targets, run_hits
from roverbench.reports.sections.profiles import MEASURES, cost_caption, draw_labels, rho
from roverbench.reports.style import footnote, legend, plt, reference_handle, save
from roverbench.reports.table_io import write_table

COLUMNS = ["label", "key", "instance_label", "n", "seed", "target", "evals", "wall"]


def pairs(store, options):
    """Every (run, target ε) pair with its first-hit evals and wall time (inf when the run never reached it)."""
    return run_hits(store, options, precision_targets(store.runs))[COLUMNS]


def shares(table, measure, budgets):
    """Per label: the fraction of its (run, target) pairs reached within each budget."""
    return {label: rho(rows[measure], budgets) for label, rows in table.groupby("label", observed=True)}


def figure(store, options, colors, out):
    """Two ECDF panels (evaluations, wall time) over every run, N and terrain, plus runtime_ecdf.csv."""
    table = pairs(store, options)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    for ax, (measure, what) in zip(axes, MEASURES):
        by_label = {label: rows[measure].to_numpy(float) for label, rows in table.groupby("label", observed=True)}
        draw_labels(ax, by_label, store, colors)
        ax.set_xlabel("first-hit evaluations nfev + g·ngev [count]" if measure == "evals"
                      else "first-hit wall time [s]")
        ax.set_ylabel("fraction of (run, target) pairs reached [-]")
        ax.set_title(f"Runtime ECDF vs {what} ({table['key'].nunique()} runs × {len(PRECISIONS)} targets)")
    legend(axes[0], reference_handle(store))
    footnote(fig, f"Target ε reached: best-so-far feasible time ≤ f_L + ε|f_L|. {F_L_TEXT}.")
    csv = write_table(table.rename(columns={"label": "solver"}), out, "runtime_ecdf", markdown=False)
    return Artifact("runtime_ecdf", "figure", "Runtime ECDF (COCO-style, targets 1e-1 … 1e-7)",
                    "Targets: a run reaches precision ε when its best-so-far feasible time f ≤ f_L + ε|f_L|, "
                    f"for ε = 1e-1 … 1e-7 ({F_L_TEXT}); each solver's curve is the share of "
                    "its (run, target) pairs over every terrain, N and seed reached within the budget. "
                    + cost_caption(store, options), save(fig, out, "runtime_ecdf") + csv)
