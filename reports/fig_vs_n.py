"""Figures against N: improvement (the paper's Fig. 4), cost (Fig. 5) and the optimality gap (issue 7)."""
import numpy as np
from matplotlib.ticker import MaxNLocator

from .aggregate import band
from .artifact import Artifact
from .style import draw_band, failure_legend_handle, legend, mark_failures, offsets, plain_log_labels, plt, save

GAP_FLOOR_PCT = 1e-4   # gaps below 1e-6 (relative) are drawn on this floor of the log axis


def solver_lines(ax, runs, labels, colors, value):
    """One median+IQR line per solver for `value`, failures marked; returns how many failed cells were marked."""
    shift, marked = offsets(labels), 0
    shade = min(0.15, max(0.04, 0.3 / len(labels)))   # stacked bands of coinciding solvers stay see-through
    for label in labels:
        cells = runs[runs["label"] == label]
        stats = band(cells, value)
        if not stats.empty:
            draw_band(ax, stats, colors[label], label, shade)
        marked += mark_failures(ax, cells, value, colors[label], shift[label])
    ns = np.unique(runs["n"].to_numpy(int))
    ax.set_xlim(ns[0] - 0.5, ns[-1] + 0.5)            # marks drawn in axes coordinates do not autoscale
    ax.set_xlabel("N (design waypoints)")
    if ns.size <= 15:
        ax.set_xticks(ns)
    else:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    return marked


def continuous_limit(runs):
    """straight_time − t_ref per instance (the improvement of the best continuous path), or empty."""
    ref = runs.dropna(subset=["t_ref", "straight_time"])
    return (ref["straight_time"] - ref["t_ref"]).groupby(ref["instance"]).first()


def fig4(store, options, colors, out):
    """Improvement over the straight line vs N per solver, with the continuous limit when t_ref is known."""
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    marked = solver_lines(ax, store.runs, store.labels, colors, "improvement")
    limit = continuous_limit(store.runs)
    note = ""
    if len(limit):
        ax.axhline(limit.median(), color="k", ls="--", lw=1.2,
                   label=f"continuous limit straight − t_ref (median {limit.median():.1f} s)")
        if len(limit) > 1:
            ax.axhspan(limit.quantile(0.25), limit.quantile(0.75), color="k", alpha=0.07, lw=0)
    else:
        note = "no t_ref in the store: the continuous limit line is not drawn"
    ax.set_ylabel("improvement over straight line [s]")
    ax.set_title("Mission-time improvement vs N (median over terrains, IQR band)")
    legend(ax, [failure_legend_handle()] if marked else [])
    return Artifact("fig4_improvement_vs_n", "figure", "Improvement vs N (paper Fig. 4)",
                    "Straight-line time minus mission time; higher is better. Dashed: the continuous optimum "
                    "over all paths (issue 7 reference), the ceiling any N can reach.", save(fig, out, "fig4_improvement_vs_n"),
                    note)


def fig5(store, options, colors, out):
    """Wall time and objective evaluations vs N per solver, log scale."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    marked = 0
    for ax, value, ylabel in ((axes[0], "wall_time", "wall time of the solve [s]"),
                              (axes[1], "nfev", "objective evaluations [count]")):
        marked += solver_lines(ax, store.runs, store.labels, colors, value)
        ax.set_yscale("log")
        plain_log_labels(ax)
        ax.set_ylabel(ylabel)
    axes[0].set_title("Computation time vs N (median over terrains, IQR band)")
    axes[1].set_title("Objective evaluations vs N")
    legend(axes[0], [failure_legend_handle()] if marked else [])
    return Artifact("fig5_time_vs_n", "figure", "Computation time and evaluations vs N (paper Fig. 5)",
                    "Only the solve is timed (harness rule). Evaluations are counted by the harness wrapper.",
                    save(fig, out, "fig5_time_vs_n"))


def fig_gap(store, options, colors, out):
    """Gap to the continuous reference and to the best-known N-waypoint optimum vs N, log scale."""
    runs = store.runs
    have_ref, have_best = runs["gap"].notna().any(), runs["gap_best"].notna().any()
    if not (have_ref or have_best):
        return Artifact("fig_gap_vs_n", "figure", "Optimality gap vs N",
                        note="skipped: no cell has a gap (the store has no t_ref / best_known_n, run the harness "
                             "with reference = true, or no cell has a mission time)")
    shown = store.runs.assign(gap_pct=np.maximum(runs["gap"] * 100, GAP_FLOOR_PCT),
                              gap_best_pct=np.maximum(runs["gap_best"] * 100, GAP_FLOOR_PCT))
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    marked = 0
    panels = ((axes[0], "gap_pct", have_ref, "gap to continuous reference t_ref [%]"),
              (axes[1], "gap_best_pct", have_best, "gap to best-known N-waypoint optimum [%]"))
    for ax, value, present, ylabel in panels:
        if present:
            marked += solver_lines(ax, shown, store.labels, colors, value)
        else:
            ax.text(0.5, 0.5, "not in the store", transform=ax.transAxes, ha="center")
        ax.set_yscale("log")
        plain_log_labels(ax)
        ax.set_ylabel(ylabel)
    axes[0].set_title("(mission − t_ref) / t_ref vs N (median over terrains, IQR band)")
    axes[1].set_title("(mission − best_known_n) / best_known_n vs N")
    legend(axes[0] if have_ref else axes[1], [failure_legend_handle()] if marked else [])
    return Artifact("fig_gap_vs_n", "figure", "Optimality gap vs N (issue 7)",
                    f"Gaps below {GAP_FLOOR_PCT:g} % (including a reached optimum, gap 0) are drawn on that floor.",
                    save(fig, out, "fig_gap_vs_n"))
