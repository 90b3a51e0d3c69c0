"""Gap to f_L vs N as small multiples, one panel per solver: every terrain's line, the share of runs reaching f_L."""
import math

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import F_L_TEXT, converged, gap_to_bound, lower_bound_of
from roverbench.reports.sections.fig_vs_n import axis_n
from roverbench.reports.style import FAIL_MARKER, draw_floor, footnote, log_ticks, plt, save
from roverbench.reports.table_io import write_table

GAP_FLOOR_PCT = 1e-4   # gaps at or below 1e-6 (relative; a reached optimum is 0) are drawn on this labelled floor
FLOOR_TEXT = f"≤ {GAP_FLOOR_PCT:g} % (at f_L)"
MAX_TERRAIN_LINES = 40  # beyond this many terrains a panel draws their spread: more lines are no longer readable


def gap_table(store, tau):
    """Per (solver, N, terrain): the gap to f_L [%] (median over seeds of the feasible runs, NaN when none is
    feasible), the runs, how many reached the target (feasible and within τ of f_L, Table 2's success) and how far
    f_L itself is above the continuous optimum t_ref [%]."""
    runs = store.runs
    runs = runs.assign(gap_pct=gap_to_bound(runs) * 100, reached=converged(runs, tau),
                       f_l_vs_t_ref_pct=(lower_bound_of(runs, runs) / runs["t_ref"] - 1) * 100)
    grouped = runs.groupby(["label", "n", "instance"], observed=True)
    table = pd.DataFrame({"terrain": grouped["instance_label"].first(), "gap_pct": grouped["gap_pct"].median(),
                          "runs": grouped.size(), "reached": grouped["reached"].sum(),
                          "f_l_vs_t_ref_pct": grouped["f_l_vs_t_ref_pct"].first()})
    return table.reset_index().rename(columns={"label": "solver"})


def terrain_lines(ax, rows, color):
    """A thin line per terrain (floored)."""
    for _, terrain in rows.groupby("instance"):
        terrain = terrain.sort_values("n")
        ax.plot(terrain["n"], np.maximum(terrain["gap_pct"], GAP_FLOOR_PCT), "-o", color=color, lw=0.9, ms=2.5,
                alpha=0.6)


def terrain_spread(ax, rows, color):
    """Over the terrains, per N: the median (line), the middle half (band) and the worst terrain (dotted)."""
    gaps = rows.assign(gap_pct=np.maximum(rows["gap_pct"], GAP_FLOOR_PCT)).groupby("n")["gap_pct"]
    spread = pd.DataFrame({q: gaps.quantile(q) for q in (0.25, 0.5, 0.75)}).assign(worst=gaps.max()).dropna()
    ax.fill_between(spread.index, spread[0.25], spread[0.75], color=color, alpha=0.25, lw=0)
    ax.plot(spread.index, spread[0.5], "-o", color=color, lw=1.2, ms=2.5)
    ax.plot(spread.index, spread["worst"], ":", color=color, lw=1.0)


def panel(ax, rows, color, y_top):
    """One solver: every terrain's line (their spread when there are more than MAX_TERRAIN_LINES), x on the top
    edge at an N where a terrain has no feasible result, the share of runs reaching f_L as bars on a right-hand
    axis, the worst terrain named."""
    (terrain_lines if rows["instance"].nunique() <= MAX_TERRAIN_LINES else terrain_spread)(ax, rows, color)
    missing = np.unique(rows.loc[rows["gap_pct"].isna(), "n"])
    ax.scatter(missing, np.full(len(missing), y_top / 1.5), color=color, **FAIL_MARKER)
    worst = rows.loc[rows["gap_pct"].idxmax()] if rows["gap_pct"].notna().any() else None
    if worst is not None and worst["gap_pct"] > 10 * GAP_FLOOR_PCT:
        leftmost = worst["n"] == rows["n"].min()          # name it inside the panel, on the side with room
        ax.annotate(worst["terrain"], (worst["n"], worst["gap_pct"]), fontsize=6.5, xytext=(2 if leftmost else -2, 3),
                    textcoords="offset points", ha="left" if leftmost else "right", color="0.15")
    share = ax.twinx()
    per_n = rows.groupby("n")[["reached", "runs"]].sum()
    share.bar(per_n.index, per_n["reached"] / per_n["runs"], width=0.6, color="0.5", alpha=0.18, zorder=0)
    share.set_ylim(0, 1)
    share.set_yticks([0, 0.5, 1])
    share.set_yticklabels(["0", "50 %", "100 %"], fontsize=7)
    share.grid(False)
    ax.set_zorder(share.get_zorder() + 1)
    ax.patch.set_visible(False)
    return int(per_n["reached"].sum()), int(per_n["runs"].sum())


def t_ref_line(ax, table):
    """Median over terrains of how far f_L is above t_ref, per N (dashed): the part of a gap no solver can close."""
    limit = table.drop_duplicates(["n", "instance"]).groupby("n")["f_l_vs_t_ref_pct"].median().dropna()
    if len(limit):
        ax.plot(limit.index, np.maximum(limit, GAP_FLOOR_PCT), ls="--", color="k", lw=1.0)
    return len(limit) > 0


def fig_gap(store, options, colors, out):
    """Small multiples of the gap to f_L vs N, one panel per solver, with every terrain and the share reaching f_L."""
    table = gap_table(store, options.tau)
    if table["gap_pct"].isna().all():
        return Artifact("fig_gap_vs_n", "figure", "Gap to the best-known value vs N",
                        note="skipped: no cell has a feasible mission time, so no gap to f_L exists")
    labels = [label for label in store.labels if label in set(table["solver"])]
    cols = min(4, len(labels))
    rows_ = math.ceil(len(labels) / cols)
    fig, axes = plt.subplots(rows_, cols, figsize=(3.4 * cols + 0.6, 2.8 * rows_ + 0.9), squeeze=False, sharey=True)
    y_top = max(table["gap_pct"].max(), 10 * GAP_FLOOR_PCT) * 4
    has_t_ref = False
    for ax, label in zip(axes.flat, labels):
        reached, runs = panel(ax, table[table["solver"] == label], colors[label], y_top)
        has_t_ref |= t_ref_line(ax, table)
        ax.set_yscale("log")
        ax.set_ylim(GAP_FLOOR_PCT / 3, y_top)
        draw_floor(ax, GAP_FLOOR_PCT, FLOOR_TEXT)
        axis_n(ax, store.runs)
        ax.set_title(f"{label}: {reached}/{runs} runs reach f_L", fontsize=9)
    for ax in axes.flat[len(labels):]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("gap to f_L [%]")
        log_ticks(ax)
    spread = table["instance"].nunique() > MAX_TERRAIN_LINES
    lines = [Line2D([], [], color="0.3", marker="o", ms=2.5, lw=1.2, label="median over terrains"),
             Patch(color="0.3", alpha=0.25, label="middle half of the terrains"),
             Line2D([], [], color="0.3", ls=":", label="dotted: the worst terrain")] if spread else \
        [Line2D([], [], color="0.3", marker="o", ms=2.5, lw=0.9, label="one line per terrain (median over seeds)")]
    handles = [*lines,
               Patch(color="0.5", alpha=0.3, label="bars, right axis: share of runs reaching f_L (within τ)"),
               Line2D([], [], color="0.3", marker="x", ls="none", label="x at the top: no feasible result")]
    if has_t_ref:
        handles.append(Line2D([], [], color="k", ls="--", label="f_L above the continuous optimum t_ref (median)"))
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=2, frameon=False, fontsize=8)
    footnote(fig, F_L_TEXT + f". Gap = (mission − f_L) / f_L; at or below {GAP_FLOOR_PCT:g} % a run is drawn on "
             "the floor line.")
    fig.subplots_adjust(wspace=0.35, hspace=0.45)
    drawn = (f"A terrain's gap is the median over seeds of its feasible runs; with {table['instance'].nunique()} "
             "terrains a panel draws, per N, their median (line), their middle half (band) and the worst terrain "
             "(dotted)") if spread else "Each thin line is one terrain (median over seeds of the feasible runs)"
    return Artifact("fig_gap_vs_n", "figure", "Gap to the best-known value f_L vs N, every terrain",
                    f"One panel per solver. {F_L_TEXT}. {drawn}; gaps at or below {GAP_FLOOR_PCT:g} % (including 0, "
                    "f_L reached) sit on the labelled floor line, they are not measured values; x on the top edge: "
                    "a terrain has no feasible result at that N. Grey bars (right axis): the share of runs whose "
                    f"final point is feasible and within τ = {options.tau:g} of f_L (Table 2's success). Dashed: how "
                    "far f_L is above the continuous optimum t_ref, the part of any gap to t_ref that more "
                    "waypoints, not a better solver, would close. The worst terrain of a panel is named.",
                    save(fig, out, "fig_gap_vs_n") + write_table(table.drop(columns="instance"), out, "fig_gap_vs_n",
                                                                 markdown=False))
