"""Anytime curves from the traces table: best-so-far mission time vs charged evaluations and vs wall time."""
import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import F_L_TEXT, lower_bound_of, nearest_n
from roverbench.reports.data.first_hit import grad_cost, records
from roverbench.reports.sections.fig_gap import FLOOR_TEXT, GAP_FLOOR_PCT
from roverbench.reports.style import draw_floor, footnote, legend, log_ticks, plt, save, solver_markers

GRID_POINTS = 300


def best_so_far(x, value, grid):
    """The running minimum of `value` at each grid point (last record at or before it; the first one before)."""
    order = np.argsort(x, kind="stable")
    x, best = np.asarray(x, float)[order], np.minimum.accumulate(np.asarray(value, float)[order])
    return best[np.clip(np.searchsorted(x, grid, side="right") - 1, 0, None)]


def excess_pct(traces, runs):
    """Trace rows with their excess over f_L of their (instance, N) in percent, floored for the log axis."""
    ref = lower_bound_of(traces, runs)
    pct = (traces["best_mission_time"].to_numpy(float) - ref) / ref * 100
    return traces.assign(excess_pct=np.maximum(pct, GAP_FLOOR_PCT))


def median_curves(traces, x, grid):
    """Per label: the median and the worst (largest) over its runs of the best-so-far excess on `grid`."""
    curves = {}
    for label, rows in traces.groupby("label", observed=True):
        run = pd.factorize(rows["key"])[0]
        order = np.argsort(run, kind="stable")
        split = np.flatnonzero(np.diff(run[order])) + 1         # one stretch of records per run
        runs = np.vstack([best_so_far(xs, values, grid) for xs, values in
                          zip(np.split(rows[x].to_numpy(float)[order], split),
                              np.split(rows["excess_pct"].to_numpy(float)[order], split))])
        curves[label] = (np.median(runs, axis=0), runs.max(axis=0))
    return curves


def figure(store, options, colors, out):
    """Median anytime curves per solver at N = options.paths_n (the nearest N with traces)."""
    if store.traces.empty:
        return Artifact("convergence", "figure", "Convergence", note="skipped: the store has no traces")
    n = nearest_n(store.traces["n"], options.paths_n)
    recs = records(store, grad_cost(store, options))
    at = excess_pct(recs[recs["n"] == n].dropna(subset=["best_mission_time"]), store.runs)
    at = at[np.isfinite(at["excess_pct"])]
    if at.empty:
        return Artifact("convergence", "figure", "Convergence", note=f"skipped: no usable trace rows at N = {n}")
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    markers = solver_markers(store.labels)
    for ax, x, xlabel in ((axes[0], "evals", "charged evaluations [count]"), (axes[1], "wall", "wall time [s]")):
        xs = at[x].to_numpy(float)
        positive = xs[xs > 0]
        if not len(positive):
            ax.text(0.5, 0.5, f"no positive {x} in the traces", transform=ax.transAxes, ha="center")
            continue
        grid = np.geomspace(positive.min(), xs.max() * 1.05, GRID_POINTS)
        for label, (median, worst) in median_curves(at, x, grid).items():
            ax.plot(grid, median, drawstyle="steps-post", color=colors[label], lw=1.6, label=label,
                    marker=markers[label], markevery=(GRID_POINTS // 10, GRID_POINTS // 5), ms=5, mfc="none")
            ax.plot(grid, worst, drawstyle="steps-post", color=colors[label], lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(GAP_FLOOR_PCT / 3, max(ax.get_ylim()[1], 10 * GAP_FLOOR_PCT))
        draw_floor(ax, GAP_FLOOR_PCT, FLOOR_TEXT)
        log_ticks(ax)
        log_ticks(ax, "x")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("best-so-far mission time above f_L [%]")
    axes[0].set_title(f"Anytime curves vs evaluations, N = {n} (median over runs; dotted: worst run)")
    axes[1].set_title(f"Anytime curves vs wall time, N = {n}")
    legend(axes[0], [Line2D([], [], color="0.3", ls=":", label="dotted: the solver's worst run")])
    footnote(fig, F_L_TEXT + ".")
    note = "" if n == options.paths_n else f"no traces at N = {options.paths_n}; drew N = {n}"
    return Artifact("convergence", "figure", f"Convergence at N = {n}",
                    f"Best-so-far feasible mission time above f_L, median over every run (terrains and seeds) and "
                    f"the worst run (dotted), which the median hides. {F_L_TEXT}. A finished run keeps its final "
                    f"value; values at or below {GAP_FLOOR_PCT:g} % (f_L reached) sit on the labelled floor line. "
                    "Evaluations are charged as the budget counts them (a value 1, a gradient, constraint "
                    "evaluation or Jacobian its declared share; see the profiles); the wall time of a solver given "
                    "the reference includes the time the reference took.",
                    save(fig, out, "convergence"), note)
