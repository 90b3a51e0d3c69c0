"""Figures against N: improvement (the paper's Fig. 4, with each terrain's shortfall) and cost (the paper's Fig. 5)."""
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import F_L_TEXT, feasible, lower_bound_of, per_instance
from roverbench.reports.data.first_hit import charged, grad_cost
from roverbench.reports.style import (
    failure_legend_handle,
    footnote,
    legend,
    log_ticks,
    mark_failures,
    offsets,
    plt,
    save,
    solver_markers,
)

RASTER_POINTS = 2000    # more dots than this are drawn as pixels in the SVG too: a vector file of 10^5 dots is 20 MB


def axis_n(ax, runs):
    """x axis of N: every N as a tick (up to 15), room for the offsets."""
    ns = np.unique(runs["n"].to_numpy(int))
    ax.set_xlim(ns[0] - 0.6, ns[-1] + 0.6)            # marks drawn in axes coordinates do not autoscale
    ax.set_xlabel("N (design waypoints)")
    if ns.size <= 15:
        ax.set_xticks(ns)
    else:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))


def solver_lines(ax, runs, labels, colors, value, worst=None):
    """Per solver: the median over terrains of its per-terrain seed medians vs N, with its own marker and a small x
    offset so that coinciding solvers stay visible; with worst ('max' / 'min') also the worst run as a thin dotted
    line; failures marked. Returns how many failed cells were marked."""
    shift, markers, marked = offsets(labels, 0.45), solver_markers(labels), 0
    widths = dict(zip(labels, np.linspace(2.4, 1.0, max(len(labels), 2))))
    for label in labels:
        cells = runs[runs["label"] == label]
        medians = per_instance(cells, value).groupby("n")[value].median()
        if len(medians):
            ax.plot(medians.index + shift[label], medians, marker=markers[label], color=colors[label],
                    lw=widths[label], ms=5, mfc="none", label=label)
        if worst and len(medians):
            extreme = cells[np.isfinite(cells[value])].groupby("n")[value].agg(worst)
            ax.plot(extreme.index + shift[label], extreme, ls=":", color=colors[label], lw=0.9)
        marked += mark_failures(ax, cells, value, colors[label], shift[label])
    axis_n(ax, runs)
    return marked


def continuous_limit(ax, runs):
    """Each terrain's straight_time − t_ref (thin) and their median (dashed) over the drawn N, the axis kept to the
    solvers' curves and the median (a terrain whose limit is far above the medians would squash them); (the
    median, how many terrains' lines are above the axis), or None."""
    ref = runs.dropna(subset=["t_ref", "straight_time"])
    limit = (ref["straight_time"] - ref["t_ref"]).groupby(ref["instance"]).first()
    if limit.empty:
        return None
    bottom, top = ax.get_ylim()                       # autoscaled to the solvers' curves drawn so far
    top = max(top, limit.median() + 0.05 * (max(top, limit.median()) - bottom))
    low, high = runs["n"].min() - 0.3, runs["n"].max() + 0.3
    ax.hlines(limit, low, high, color="0.45", lw=0.7, ls=":")
    ax.hlines(limit.median(), low, high, color="k", lw=1.3, ls="--")
    ax.set_ylim(bottom, top)
    return limit.median(), int((limit > top).sum())


def shortfall(ax, runs, labels, colors):
    """mission − f_L [s] of each (terrain, N) per solver as dots (feasible points; median over seeds), offset per
    solver; failures on the top edge."""
    shift, markers = offsets(labels, 0.45), solver_markers(labels)
    ok = feasible(runs)
    ok = ok.assign(short=ok["mission_time"] - lower_bound_of(ok, runs))
    for label in labels:
        per = per_instance(ok[ok["label"] == label], "short")
        ax.scatter(per["n"] + shift[label], per["short"], s=14, marker=markers[label], edgecolors=colors[label],
                   alpha=0.75, lw=0.8, facecolors="none", rasterized=len(per) > RASTER_POINTS)
        mark_failures(ax, runs[runs["label"] == label].assign(short=np.nan), "short", colors[label], shift[label],
                      edge=0.97)
    axis_n(ax, runs)
    ax.set_ylim(bottom=min(-0.02 * max(ax.get_ylim()[1], 1e-9), -1e-3))
    ax.set_ylabel("mission time − f_L [s] (0: reached f_L)")


def fig4(store, options, colors, out):
    """Improvement over the straight line vs N per solver, the continuous limit, and each terrain's shortfall."""
    runs, labels = store.runs, store.labels
    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 4.8))
    marked = solver_lines(left, runs, labels, colors, "improvement")
    limit = continuous_limit(left, runs)
    limit, above = limit if limit is not None else (None, 0)
    left.set_ylabel("improvement over straight line [s] (higher is better)")
    left.set_title("Improvement vs N (median over terrains)")
    shortfall(right, runs, labels, colors)
    right.set_title("Each terrain: mission time above f_L (one dot per terrain and solver)")
    extra = [failure_legend_handle()] if marked else []
    if limit is not None:
        extra += [Line2D([], [], color="k", ls="--",
                         label=f"continuous limit straight − t_ref, median ({limit:.1f} s)"),
                  Line2D([], [], color="0.45", ls=":", label="continuous limit of each terrain"
                         + (f" ({above} above the axis)" if above else ""))]
    legend(left, extra)
    footnote(fig, F_L_TEXT + ". t_ref: a feasible path's time over all paths (no waypoint limit), an upper bound on "
             "the continuous optimum.")
    return Artifact("fig4_improvement_vs_n", "figure", "Improvement vs N (paper Fig. 4)",
                    "Left: straight-line time minus mission time, median over terrains of each terrain's median over "
                    "seeds; each solver has its own marker and a small horizontal offset, so coinciding solvers stay "
                    "visible. Dashed: the continuous optimum over all paths, the ceiling any N can reach (dotted: "
                    "each terrain's). Right: what the medians hide, each terrain's mission time above the best-known "
                    f"N-waypoint value f_L (0 = reached), one dot per terrain. {F_L_TEXT}.",
                    save(fig, out, "fig4_improvement_vs_n"),
                    "" if limit is not None else "the store has no t_ref: the continuous limit is not drawn")


def fig5(store, options, colors, out):
    """Wall time and objective evaluations vs N per solver (median and worst run), log scale."""
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    runs = store.runs
    runs = runs.assign(evals=charged(runs["nfev"], runs["ngev"], runs["gradient"], grad_cost(store, options),
                                     runs["charged"]))
    marked = 0
    for ax, value, ylabel in ((axes[0], "total_time", "computation time of the solve [s]"),
                              (axes[1], "evals", "charged evaluations [count]")):
        marked += solver_lines(ax, runs, store.labels, colors, value, worst="max")
        ax.set_yscale("log")
        log_ticks(ax)
        ax.set_ylabel(ylabel)
    axes[0].set_title("Computation time vs N (median over terrains; dotted: worst run)")
    axes[1].set_title("Charged evaluations vs N (median over terrains; dotted: worst run)")
    worst = Line2D([], [], color="0.3", ls=":", label="dotted: the solver's worst run at that N")
    legend(axes[0], [worst] + ([failure_legend_handle()] if marked else []))
    return Artifact("fig5_time_vs_n", "figure", "Computation time and evaluations vs N (paper Fig. 5)",
                    "Median over terrains of each terrain's median over seeds, and the worst run (dotted). Only the "
                    "solve is timed, plus the computation of the continuous reference for a solver given it; "
                    "evaluations are counted by the harness, not reported by the solver, and charged as the budget "
                    "is: a value 1, a gradient, a constraint evaluation and a constraint Jacobian their declared "
                    "share of a value.",
                    save(fig, out, "fig5_time_vs_n"))
