"""Shared look of the figures: the Agg backend, one colour per solver, saving PNG+SVG, failure markers."""
import textwrap

import matplotlib
import matplotlib.pyplot as plt
import matplotlib.transforms as mtransforms
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, NullLocator

from roverbench.bench.results.contract import FAILED
from roverbench.reports.data.store import PAPER_SCHEMES

matplotlib.use("Agg")     # files only, never a window: pyplot resolves its backend at the first figure

PALETTE = [*plt.get_cmap("tab10").colors, *plt.get_cmap("Dark2").colors, *plt.get_cmap("tab20b").colors]
FAIL_MARKER = dict(marker="x", s=36, linewidths=1.6, zorder=5)
MARKERS = "osD^vPX*h<>p"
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


def tight_bbox(fig):
    """The bounding box [in] that savefig(bbox_inches="tight") finds for the PNG at DPI: the extents of every artist
    with the Agg renderer, padded by savefig.pad_inches."""
    fig.set_dpi(DPI)
    return fig.get_tightbbox(fig.canvas.get_renderer()).padded(matplotlib.rcParams["savefig.pad_inches"])


def save(fig, out_dir, name):
    """Write `name`.png and `name`.svg (no timestamps, so reruns give identical files); returns the file names.

    The tight box is found once, from the artists' extents, and given to both formats: "tight" would lay the
    figure out twice more per format (a draw that renders nothing, then the extents), most of the time a report
    takes. The PNG is byte for byte the one "tight" writes (tests/reports/test_figures.py); the SVG's margins
    follow the PNG's text metrics (a point or two from the ones its own would give)."""
    bbox = tight_bbox(fig)
    files = []
    for ext in ("png", "svg"):
        fig.savefig(out_dir / f"{name}.{ext}", dpi=DPI, bbox_inches=bbox, metadata={"Date": None} if ext == "svg"
                    else {"Software": None})
        files.append(f"{name}.{ext}")
    plt.close(fig)
    return files


def mark_failures(ax, cells, value, color, offset=0.0, edge=0.02):
    """Mark infeasible, error and timeout cells: an x at their value, or at height `edge` of the axes (the bottom
    edge by default) when they have none; returns the count."""
    bad = cells[cells["status"].isin(FAILED)]
    if bad.empty:
        return 0
    x = bad["n"].to_numpy(float) + offset
    y = bad[value].to_numpy(float)
    has = np.isfinite(y)
    if has.any():
        ax.scatter(x[has], y[has], color=color, **FAIL_MARKER)
    if (~has).any():
        where = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
        ax.scatter(x[~has], np.full((~has).sum(), edge), color=color, transform=where, clip_on=False, **FAIL_MARKER)
    return len(bad)


def failure_legend_handle():
    """Legend entry explaining the failure marker."""
    return Line2D([], [], color="0.3", marker="x", ls="none",
                  label="infeasible / error / timeout cell (on the axis: no value)")


def reference_handle(store):
    """Legend entry (a list, empty without such solvers) explaining the dashed lines of reference users."""
    if not store.reference_labels:
        return []
    return [Line2D([], [], color="0.3", ls="--", label="dashed: uses the reference (cost: the reference's time\n"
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


def plain(value):
    """A tick value in plain notation: 0.0001, 2, 500."""
    return np.format_float_positional(float(value), trim="-")


def log_ticks(ax, axis="y"):
    """Readable ticks on a log axis whatever its span: plain numbers, at least three labelled ticks (1-2-5 steps,
    every digit on a short span, or rounded even steps when that is still too few). Call after the limits are final."""
    which = ax.yaxis if axis == "y" else ax.xaxis
    low, high = ax.get_ylim() if axis == "y" else ax.get_xlim()
    span = high / low
    subs = (1.0,) if span >= 300 else (1.0, 2.0, 5.0) if span >= 20 else np.arange(1.0, 10.0)
    ticks = [t for t in LogLocator(base=10, subs=subs).tick_values(low, high) if low <= t <= high]
    if len(ticks) < 3:
        ticks = sorted({float(f"{t:.2g}") for t in np.geomspace(low, high, 4)[1:-1]} | set(ticks))
    which.set_major_locator(FixedLocator(ticks))
    which.set_major_formatter(FuncFormatter(lambda v, _: plain(v)))
    which.set_minor_locator(NullLocator())
    (ax.set_ylim if axis == "y" else ax.set_xlim)(low, high)


def draw_floor(ax, floor, text):
    """A labelled dashed line at the floor of a log axis, where values at or below it are drawn."""
    ax.axhline(floor, color="0.35", lw=1.0, ls=(0, (4, 2)), zorder=1)
    ax.annotate(text, xy=(0.01, floor), xycoords=("axes fraction", "data"), ha="left", va="bottom", fontsize=7,
                color="0.25", bbox=dict(fc="white", ec="none", alpha=0.75, pad=0.4), zorder=6)


def footnote(fig, text):
    """A definition line above the figure's panels (e.g. what f_L is), wrapped to its width, so the image explains
    itself."""
    width = int(fig.get_figwidth() * 15)
    fig.text(0.01, 1.0, textwrap.fill(text, width), ha="left", va="bottom", fontsize=8, color="0.2")


def solver_markers(labels):
    """A marker per label, so that coinciding lines of different solvers stay distinguishable."""
    return {label: MARKERS[i % len(MARKERS)] for i, label in enumerate(labels)}


def offsets(labels, width=0.3):
    """Small x offsets per label so that markers of different solvers at one N do not overlap."""
    k = len(labels)
    return {label: (i - (k - 1) / 2) * width / max(k, 1) for i, label in enumerate(labels)}
