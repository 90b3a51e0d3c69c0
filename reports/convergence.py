"""Anytime curves from the traces table: best-so-far mission time vs charged evaluations and vs wall time."""
import numpy as np

from .aggregate import lower_bound_of, nearest_n
from .artifact import Artifact
from .fig_vs_n import GAP_FLOOR_PCT
from .first_hit import grad_cost, records
from .style import legend, plain_log_labels, plt, save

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
    """Per label: the median over its runs of the best-so-far excess on `grid`."""
    curves = {}
    for label, rows in traces.groupby("label", observed=True):
        runs = [best_so_far(r[x], r["excess_pct"], grid) for _, r in rows.groupby("key")]
        curves[label] = np.median(np.vstack(runs), axis=0)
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
    for ax, x, xlabel in ((axes[0], "evals", "evaluations nfev + g·ngev [count]"), (axes[1], "wall", "wall time [s]")):
        xs = at[x].to_numpy(float)
        positive = xs[xs > 0]
        if not len(positive):
            ax.text(0.5, 0.5, f"no positive {x} in the traces", transform=ax.transAxes, ha="center")
            continue
        grid = np.geomspace(positive.min(), xs.max() * 1.05, GRID_POINTS)
        for label, curve in median_curves(at, x, grid).items():
            ax.plot(grid, curve, drawstyle="steps-post", color=colors[label], lw=1.6, label=label)
        ax.set_xscale("log")
        ax.set_yscale("log")
        plain_log_labels(ax)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("best-so-far mission time above f_L [%]")
    axes[0].set_title(f"Anytime curves vs evaluations, N = {n} (median over terrains and seeds)")
    axes[1].set_title(f"Anytime curves vs wall time, N = {n}")
    legend(axes[0])
    note = "" if n == options.paths_n else f"no traces at N = {options.paths_n}; drew N = {n}"
    return Artifact("convergence", "figure", f"Convergence at N = {n}",
                    "f_L is the best-known N-waypoint value of each terrain (best_known_n, else the best any solver "
                    f"found). A finished run keeps its final value; values below {GAP_FLOOR_PCT:g} % sit on that "
                    f"floor. A gradient counts g = {grad_cost(store, options):g} evaluations (see the profiles); the "
                    "wall time of a solver that used the reference includes its reference_time.",
                    save(fig, out, "convergence"), note)
