"""Dolan–Moré performance profiles on wall time and evaluations, with the Moré–Wild convergence test.

A problem is one (instance, N, seed). A cell solves it when f(x0) − f(x) ≥ (1 − τ)(f(x0) − f_L), with
f(x0) the straight-line time and f_L the best-known value (aggregate.lower_bounds, capped at f(x0)). A deterministic solver's
single run stands for every seed of its (instance, N); a stochastic solver missing a seed has not solved it.
"""
import numpy as np
import pandas as pd

from .aggregate import feasible, lower_bound_of
from .artifact import Artifact
from .style import legend, plt, save
from .tables import write_table

MEASURES = (("wall_time", "wall time"), ("nfev", "objective evaluations"))
SUMMARY_ALPHAS = (1.0, 2.0, 10.0)


def converged(runs, tau):
    """Boolean per row: feasible and passing the Moré–Wild test with tolerance tau."""
    f_l = lower_bound_of(runs, runs)
    f0, f = runs["straight_time"].to_numpy(float), runs["mission_time"].to_numpy(float)
    f_l = np.fmin(f_l, f0)   # the straight line is a feasible point too: f_L never above f(x0)
    with np.errstate(invalid="ignore"):
        passed = (f0 - f) >= (1.0 - tau) * (f0 - f_l)
    return pd.Series(passed & runs.index.isin(feasible(runs).index), index=runs.index)


def cost_table(runs, measure, tau, labels):
    """Cost of each label on each problem (inf where not converged), problems as rows."""
    runs = runs.assign(cost=np.where(converged(runs, tau) & np.isfinite(runs[measure]),
                                     np.maximum(runs[measure].to_numpy(float), 1e-12), np.inf))
    problems = runs[["instance", "n", "seed"]].drop_duplicates().sort_values(["instance", "n", "seed"])
    table = pd.DataFrame(np.inf, index=pd.MultiIndex.from_frame(problems), columns=labels)
    for label in labels:
        rows = runs[runs["label"] == label]
        column = rows.groupby(["instance", "n", "seed"])["cost"].min().reindex(table.index)
        if not rows["stochastic"].any():
            single = rows.sort_values("seed").groupby(["instance", "n"])["cost"].first()
            column = column.fillna(pd.Series(single.reindex(table.index.droplevel("seed")).to_numpy(), table.index))
        table[label] = column.fillna(np.inf).to_numpy()
    return table


def ratios(costs):
    """Performance ratios r_{p,s} = t_{p,s} / min_s t_{p,s} (inf when s, or every solver, failed p)."""
    best = costs.min(axis=1).to_numpy()[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.where(np.isfinite(best), costs.to_numpy() / best, np.inf)
    return pd.DataFrame(r, index=costs.index, columns=costs.columns)


def rho(r, alphas):
    """Fraction of problems with ratio ≤ alpha, for each alpha."""
    ordered = np.sort(np.asarray(r, float))
    return np.searchsorted(ordered, np.asarray(alphas, float), side="right") / len(ordered)


def profile_ratios(store, tau):
    """Per measure: the performance ratios of every problem and label."""
    return {measure: ratios(cost_table(store.runs, measure, tau, store.labels)) for measure, _ in MEASURES}


def summary(store, tau, ratios_by_measure=None):
    """Per label and measure: problems, ρ(1), ρ(2), ρ(10) and the fraction solved at all."""
    ratios_by_measure = ratios_by_measure or profile_ratios(store, tau)
    rows = []
    for measure, _ in MEASURES:
        r = ratios_by_measure[measure]
        for label in store.labels:
            values = rho(r[label], SUMMARY_ALPHAS)
            rows.append({"solver": label, "measure": measure, "problems": len(r),
                         **{f"rho({a:g})": v for a, v in zip(SUMMARY_ALPHAS, values)},
                         "solved": float(np.isfinite(r[label]).mean())})
    return pd.DataFrame(rows)


def figure(store, options, colors, out):
    """Two profile panels (wall time, evaluations) plus profiles.csv with the summary values."""
    if store.runs["straight_time"].isna().all():
        return Artifact("profiles", "figure", "Performance profiles",
                        note="skipped: the store has no straight_time, so f(x0) of the convergence test is unknown")
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    by_measure = profile_ratios(store, options.tau)
    for ax, (measure, what) in zip(axes, MEASURES):
        r = by_measure[measure]
        finite = r.to_numpy()[np.isfinite(r.to_numpy())]
        top = max(2.0, finite.max() * 1.5) if len(finite) else 2.0
        for label in store.labels:
            grid = np.unique(np.concatenate([[1.0], r[label][np.isfinite(r[label])], [top]]))
            ax.plot(grid, rho(r[label], grid), drawstyle="steps-post", color=colors[label], lw=1.6, label=label)
        ax.set_xscale("log", base=2)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel(f"performance ratio α ({what} / best {what}) [-]")
        ax.set_ylabel("fraction of problems solved within α [-]")
        ax.set_title(f"Dolan–Moré profile on {what} ({len(r)} problems, τ = {options.tau:g})")
    legend(axes[0])
    files = save(fig, out, "profiles") + write_table(summary(store, options.tau, by_measure), out, "profiles",
                                                     markdown=False)
    return Artifact("profiles", "figure", "Performance profiles (Dolan–Moré, Moré–Wild test)",
                    "A problem is one (terrain, N, seed); solved when f(x0) − f(x) ≥ (1 − τ)(f(x0) − f_L), "
                    "f(x0) the straight line, f_L the best-known N-waypoint value. ρ(1) = share of problems where "
                    "the solver was cheapest; the right end = share solved at all.", files)
