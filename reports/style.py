"""Shared look of the figures: the Agg backend, one colour per solver, saving PNG+SVG, failure markers."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import matplotlib.transforms as mtransforms  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402

from .store import FAILED_STATUSES, PAPER_SCHEMES  # noqa: E402

PALETTE = [*plt.get_cmap("tab10").colors, *plt.get_cmap("Dark2").colors, *plt.get_cmap("tab20b").colors]
FAIL_MARKER = dict(marker="x", s=36, linewidths=1.6, zorder=5)
DPI = 110
matplotlib.rcParams.update({"svg.hashsalt": "roverbench", "axes.grid": True, "grid.alpha": 0.3,
                            "legend.fontsize": 8, "axes.titlesize": 10})


def solver_colors(labels):
    """Colour per label: the paper's five schemes keep the first five colours in every report, others follow."""
    colors, spare = {}, iter(PALETTE[len(PAPER_SCHEMES):])
    for label in labels:
        base = label.split("[")[0].strip()
        if base in PAPER_SCHEMES and label == base:
            colors[label] = PALETTE[PAPER_SCHEMES.index(base)]
        else:
            colors[label] = next(spare, None) or PALETTE[len(colors) % len(PALETTE)]
    return colors


def save(fig, out_dir, name):
    """Write `name`.png and `name`.svg (no timestamps, so reruns give identical files); returns the file names."""
    files = []
    for ext in ("png", "svg"):
        fig.savefig(out_dir / f"{name}.{ext}", dpi=DPI, bbox_inches="tight", metadata={"Date": None} if ext == "svg"
                    else {"Software": None})
        files.append(f"{name}.{ext}")
    plt.close(fig)
    return files


def draw_band(ax, stats, color, label, shade=0.15):
    """Median line with its interquartile band (edged, so overlapping bands stay apart; error bars for one N)."""
    x, med = stats["n"].to_numpy(), stats["median"].to_numpy()
    ax.plot(x, med, "-o", color=color, label=label, ms=4, lw=1.6)
    if len(x) > 1:
        ax.fill_between(x, stats["q25"], stats["q75"], color=color, alpha=shade, lw=0)
        for edge in ("q25", "q75"):
            ax.plot(x, stats[edge], color=color, lw=0.6, alpha=0.7)
    else:
        ax.errorbar(x, med, yerr=[med - stats["q25"].to_numpy(), stats["q75"].to_numpy() - med], color=color,
                    capsize=4, lw=1)


def mark_failures(ax, cells, value, color, offset=0.0):
    """Mark infeasible, error and timeout cells: an x at their value, or on the bottom edge when they have none;
    returns the count."""
    bad = cells[cells["status"].isin(FAILED_STATUSES)]
    if bad.empty:
        return 0
    x = bad["n"].to_numpy(float) + offset
    y = bad[value].to_numpy(float)
    has = np.isfinite(y)
    if has.any():
        ax.scatter(x[has], y[has], color=color, **FAIL_MARKER)
    if (~has).any():
        edge = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
        ax.scatter(x[~has], np.full((~has).sum(), 0.02), color=color, transform=edge, clip_on=False, **FAIL_MARKER)
    return len(bad)


def failure_legend_handle():
    """Legend entry explaining the failure marker."""
    return Line2D([], [], color="0.3", marker="x", ls="none",
                  label="infeasible / error / timeout cell (on the axis: no value)")


def reference_handle(store):
    """Legend entry (a list, empty without such solvers) explaining the dashed lines of reference users."""
    if not store.reference_labels:
        return []
    return [Line2D([], [], color="0.3", ls="--", label="dashed: uses the reference (cost: reference_time\n"
                   "in its wall time, not in its evaluations)")]


def legend(ax, extra=()):
    """Legend below the plot: under the axes of a one-panel figure, under the whole figure otherwise."""
    handles, labels = ax.get_legend_handles_labels()
    handles += list(extra)
    labels += [h.get_label() for h in extra]
    if not handles:
        return
    style = dict(loc="upper center", ncol=min(3, len(handles)), frameon=False, fontsize=9)
    panels = [a for a in ax.figure.axes if a.get_label() != "<colorbar>"]
    if len(panels) == 1:
        ax.legend(handles, labels, bbox_to_anchor=(0.5, -0.13), **style)
    else:
        ax.figure.legend(handles, labels, bbox_to_anchor=(0.5, 0.0), **style)


def plain_log_labels(ax):
    """Tick labels like 0.1, 1, 20 on a log y axis; the minor ticks get labels when it spans under a decade."""
    def minor(value, _):
        low, high = ax.get_ylim()
        return f"{value:g}" if 0 < low and high / low < 10 else ""
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(FuncFormatter(minor))


def offsets(labels, width=0.3):
    """Small x offsets per label so failure markers of different solvers at one N do not overlap."""
    k = len(labels)
    return {label: (i - (k - 1) / 2) * width / max(k, 1) for i, label in enumerate(labels)}
