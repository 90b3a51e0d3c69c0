"""Dolan–Moré performance profiles and Moré–Wild data profiles on first-hit costs of the Moré–Wild target.

A problem is one (instance, N, seed). A run solves it at the first trace record (or its final point) whose
best-so-far feasible time f passes f(x0) − f ≥ (1 − τ)(f(x0) − f_L) (aggregate.more_wild_target); its cost
there is the first-hit cost of first_hit.records. A deterministic solver's single run stands for every seed
of its (instance, N); a stochastic solver missing a seed has not solved it.
"""
import numpy as np
import pandas as pd

from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import F0_TEXT, F_L_TEXT
from roverbench.reports.data.first_hit import grad_cost, more_wild_targets, run_hits
from roverbench.reports.style import footnote, legend, plt, reference_handle, save, solver_markers
from roverbench.reports.table_io import write_table

MEASURES = (("evals", "evaluations"), ("wall", "wall time"))
SUMMARY_ALPHAS = (1.0, 2.0, 10.0)
PROBLEM = ["instance", "n", "seed"]
ALONE = "solvers working alone"
GIVEN = "solvers given the continuous reference (ranked among themselves)"
SOLVED_TEXT = ("Solved: a feasible best-so-far time f with f(x0) − f ≥ (1 − τ)(f(x0) − f_L), f(x0) the start "
               f"value (the straight line where it is feasible). {F_L_TEXT}.")


def profile_hits(store, options):
    """Per run: first-hit evals and wall time of its Moré–Wild target at options.tau (inf when never reached)."""
    return run_hits(store, options, more_wild_targets(store.runs, options.tau))


def cost_table(hits, measure, labels):
    """Cost of each label on each problem (inf where not solved), problems as rows."""
    hits = hits.assign(cost=np.maximum(hits[measure].to_numpy(float), 1e-12))
    problems = hits[PROBLEM].drop_duplicates().sort_values(PROBLEM)
    table = pd.DataFrame(np.inf, index=pd.MultiIndex.from_frame(problems), columns=labels)
    for label in labels:
        rows = hits[hits["label"] == label]
        column = rows.groupby(PROBLEM)["cost"].min().reindex(table.index)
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


def rho(values, limits):
    """Fraction of the values at most each limit (the empirical distribution function at `limits`)."""
    ordered = np.sort(np.asarray(values, float))
    return np.searchsorted(ordered, np.asarray(limits, float), side="right") / max(len(ordered), 1)


def simplex_gradients(costs):
    """Evaluation costs in simplex gradients: each problem's cost / (N + 1) (the x of a Moré–Wild data profile)."""
    return costs.div(costs.index.get_level_values("n").to_numpy(float) + 1.0, axis=0)


def groups(store):
    """The ranking groups: (title, labels) of the solvers that worked alone, then of those given the continuous
    reference (its path is another method's answer, so they are ranked among themselves)."""
    given = store.reference_labels
    alone = [label for label in store.labels if label not in given]
    helped = [label for label in store.labels if label in given]
    return [(title, labels) for title, labels in ((ALONE, alone), (GIVEN, helped)) if labels]


def profile_ratios(store, options):
    """Per measure: the performance ratios of every problem and label, each group's against its own best."""
    hits = profile_hits(store, options)
    by_measure = {}
    for measure, _ in MEASURES:
        costs = cost_table(hits, measure, store.labels)
        by_measure[measure] = pd.concat([ratios(costs[labels]) for _, labels in groups(store)], axis=1)
    return by_measure


def summary(store, options, ratios_by_measure=None):
    """Per label and measure: its group, problems, ρ(1), ρ(2), ρ(10) and the fraction solved at all."""
    ratios_by_measure = ratios_by_measure or profile_ratios(store, options)
    group_of = {label: title for title, labels in groups(store) for label in labels}
    rows = []
    for measure, _ in MEASURES:
        r = ratios_by_measure[measure]
        for label in store.labels:
            values = rho(r[label], SUMMARY_ALPHAS)
            rows.append({"solver": label, "measure": measure, "group": group_of[label], "problems": len(r),
                         **{f"rho({a:g})": v for a, v in zip(SUMMARY_ALPHAS, values)},
                         "solved": float(np.isfinite(r[label]).mean()),
                         "uses_reference": label in store.reference_labels})
    return pd.DataFrame(rows)


def draw_shares(ax, values, low, high, color, label, dashed, marker):
    """Step curve of the fraction of `values` at most x, for x from low to high (dashed: uses the reference), with
    a few hollow markers so that coinciding curves stay distinguishable."""
    values = np.asarray(values, float)
    finite = values[np.isfinite(values) & (values >= low)]
    grid = np.unique(np.concatenate([[low], finite, [high]]))
    ax.plot(grid, rho(values, grid), drawstyle="steps-post", color=color, lw=1.6, ls="--" if dashed else "-",
            label=label, marker=marker, markevery=max(1, len(grid) // 6), ms=5, mfc="none")


def draw_labels(ax, values_by_label, store, colors, low=None):
    """One share curve per label (a DataFrame's columns or a dict of arrays), log x up to 1.5x the largest value."""
    every = np.concatenate([np.asarray(v, float) for _, v in values_by_label.items()] or [np.empty(0)])
    finite = every[np.isfinite(every)]
    low = low or (finite[finite > 0].min() if (finite > 0).any() else 1.0)
    high = max(2.0 * low, finite.max() * 1.5) if len(finite) else 2.0 * low
    markers = solver_markers(store.labels)
    for label, values in values_by_label.items():
        draw_shares(ax, values, low, high, colors[label], label, label in store.reference_labels, markers[label])
    ax.set_xscale("log")
    ax.set_ylim(-0.02, 1.02)


def cost_caption(store, options):
    """What a cost is: the first hit, in charged evaluations or wall time, the reference's time for its users."""
    legacy = store.runs["charged"].isna().any() or (not store.traces.empty and store.traces["charged"].isna().any())
    source = ("--grad-cost" if options.grad_cost is not None else "meta.json" if store.grad_cost is not None
              else "meta.json has none")
    older = (f" Rows of an older store without a charged count are charged nfev + g·ngev, g = "
             f"{grad_cost(store, options):g} ({source}; forward-difference gradients are counted in nfev already)."
             if legacy else "")
    return ("Cost = the first hit of the target: charged evaluations as the budget counts them (a value 1, a gradient, "
            "a constraint evaluation or Jacobian its declared share of a value), or wall time since the solve "
            "started; a solver given the harness's continuous reference (dashed) has the reference's time added to "
            f"its wall time, not to its evaluations.{older}")


def unknown_start(name, title, store):
    """The skipped artifact when f(x0) is unknown (every cost needs the Moré–Wild test), else None."""
    if store.runs["f0"].isna().all():
        return Artifact(name, "figure", title,
                        note="skipped: the store has no straight-line times or feasible start points, "
                             "so f(x0) of the convergence test is unknown")
    return None


def figure(store, options, colors, out, name="profiles", of=""):
    """Two performance-profile panels (evaluations, wall time) plus profiles.csv with the summary values; `name`
    and `of` (a title's end, e.g. " of the free formulation") for a figure of part of the store."""
    title = f"Performance profiles{of} (Dolan–Moré on first-hit costs, Moré–Wild test)"
    if (empty := unknown_start(name, title, store)) is not None:
        return empty
    ranked = groups(store)
    fig, axes = plt.subplots(len(ranked), 2, figsize=(12, 4.6 * len(ranked)), squeeze=False)
    by_measure = profile_ratios(store, options)
    for row, (group, labels) in zip(axes, ranked):
        for ax, (measure, what) in zip(row, MEASURES):
            r = by_measure[measure][labels]
            draw_labels(ax, r, store, colors, low=1.0)
            ax.set_xscale("log", base=2)
            ax.set_xlabel(f"performance ratio α ({what} / best {what} of the group) [-]")
            ax.set_ylabel("fraction of problems solved within α [-]")
            what_of = f"Dolan–Moré profile on first-hit {what} ({len(r)} problems, τ = {options.tau:g})"
            ax.set_title(what_of if len(ranked) == 1 else f"{group[0].upper()}{group[1:]}:\n{what_of}")
    others = [h for row in axes[1:] for h in row[0].get_legend_handles_labels()[0]]
    legend(axes[0][0], others + reference_handle(store))
    footnote(fig, SOLVED_TEXT)
    if len(ranked) > 1:
        fig.subplots_adjust(hspace=0.45)
    files = save(fig, out, name) + write_table(summary(store, options, by_measure), out, name, markdown=False)
    return Artifact(name, "figure", title,
                    "A problem is one (terrain, N, seed); solved when the best-so-far f passes f(x0) − f ≥ "
                    f"(1 − τ)(f(x0) − f_L). {F0_TEXT}. {F_L_TEXT}. "
                    + cost_caption(store, options) + " ρ(1) = share of problems where the solver was cheapest in "
                    "its group; the right end = share solved at all. Solvers given the continuous reference start "
                    "from another method's answer: they are ranked among themselves, in their own row of panels.",
                    files)


def data_table(costs):
    """Per label and problem (long format): the first-hit evaluation cost and it in simplex gradients."""
    long = pd.DataFrame({"evals": costs.stack(), "simplex_gradients": simplex_gradients(costs).stack()})
    long.index.names = [*PROBLEM, "solver"]
    return long.reset_index()[["solver", *PROBLEM, "evals", "simplex_gradients"]]


def data_figure(store, options, colors, out, name="data_profiles", of=""):
    """The Moré–Wild data profile: fraction of problems solved vs budget in simplex gradients, plus its CSV (`name`
    and `of` as in figure)."""
    title = f"Data profile{of} (Moré–Wild, first-hit evaluations in simplex gradients)"
    if (empty := unknown_start(name, title, store)) is not None:
        return empty
    costs = cost_table(profile_hits(store, options), "evals", store.labels)
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    draw_labels(ax, simplex_gradients(costs), store, colors)
    ax.set_xlabel("budget κ [simplex gradients: evaluations / (N + 1)]")
    ax.set_ylabel("fraction of problems solved [-]")
    ax.set_title(f"Data profile ({len(costs)} problems, τ = {options.tau:g})")
    legend(ax, reference_handle(store))
    footnote(fig, SOLVED_TEXT)
    return Artifact(name, "figure", title,
                    "d_s(κ) = share of problems (terrain, N, seed) the solver solved (Moré–Wild test, as in the "
                    "performance profiles) within κ (N + 1) evaluations, N + 1 evaluations being one simplex "
                    "gradient. " + cost_caption(store, options),
                    save(fig, out, name) + write_table(data_table(costs), out, name, markdown=False))
