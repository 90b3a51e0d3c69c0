"""The scale study: per solver, the time per charged evaluation and per solve against N (waypoints), M (path
samples) and the map's size (its grid nodes), on log-log axes, with the exponent of a power law fitted to all
three at once (time ~ N^a M^b nodes^c, least squares on the logs). Written when the store spans two values of M
or of map size (N alone is Fig. 5's)."""
import numpy as np
import pandas as pd

from roverbench.bench.results.contract import FAILED
from roverbench.reports.artifact import Artifact
from roverbench.reports.data.classes import params_of
from roverbench.reports.data.coverage import covered
from roverbench.reports.data.first_hit import charged, grad_cost
from roverbench.reports.data.numbers import sig
from roverbench.reports.style import log_ticks, plt, save
from roverbench.reports.table_io import to_html, write_table

NAME = "scale"
AXES = (("n", "N (waypoints)"), ("m", "M (path samples)"), ("nodes", "map nodes"))
MEASURES = (("per_eval_us", "µs per charged evaluation", "Per evaluation"), ("wall", "s per solve", "Per solve"))


def map_nodes(params_json):
    """The grid nodes of a generated map (its size_x, size_y and cell: round(size / cell) + 1 per axis, the terrain
    sources' rule, restated because the report works without the problem library); NaN for a DEM whose size the
    row does not say."""
    params = params_of(params_json)
    try:
        return (round(float(params["size_x"]) / float(params["cell"])) + 1) * \
            (round(float(params["size_y"]) / float(params["cell"])) + 1)
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        return float("nan")


def scale_runs(runs, g):
    """Per timed run with charged evaluations: solver label, N, M, map nodes, wall time [s], µs per evaluation,
    and whether the run failed (infeasible, error, timeout: timed, but its answer is a miss)."""
    evals = charged(runs["nfev"], runs["ngev"], runs["gradient"], g, runs["charged"])
    timed = np.isfinite(runs["wall_time"]) & (runs["wall_time"] > 0) & (evals > 0)
    rows = runs.loc[timed]
    return pd.DataFrame({"label": rows["label"].astype(str), "n": rows["n"].astype(float),
                         "m": rows["m"].astype(float), "nodes": [map_nodes(p) for p in rows["problem_params"]],
                         "wall": rows["wall_time"], "per_eval_us": 1e6 * rows["wall_time"] / evals[timed],
                         "failed": rows["status"].isin(FAILED)})


def varied(frame):
    """The axes with at least two values among the runs (and known map sizes for the map axis)."""
    return [axis for axis, _ in AXES if frame[axis].notna().all() and frame[axis].nunique() >= 2]


def fit(frame, axes, measure):
    """Exponents of measure ~ prod(axis^k) by least squares on the logs, {axis: exponent}; NaN where the runs do
    not determine one (fewer runs than unknowns)."""
    design = np.column_stack([np.ones(len(frame))] + [np.log(frame[axis].to_numpy(float)) for axis in axes])
    if len(frame) <= len(axes) or np.linalg.matrix_rank(design) < design.shape[1]:
        return dict.fromkeys(axes, float("nan"))
    coefficients, *_ = np.linalg.lstsq(design, np.log(frame[measure].to_numpy(float)), rcond=None)
    return dict(zip(axes, coefficients[1:]))


def exponents(frame, labels):
    """Per solver (report order): runs, failed runs, the slowest solve [s], then the fitted exponent of each
    measure against each varied axis."""
    axes = varied(frame)
    rows = []
    for label in [label for label in labels if label in set(frame["label"])]:
        mine = frame[frame["label"] == label]
        row = {"solver": label, "runs": len(mine), "failed": int(mine["failed"].sum()), "slowest": mine["wall"].max()}
        for measure, _, _ in MEASURES:
            row.update({f"{measure}_vs_{axis}": value for axis, value in fit(mine, axes, measure).items()})
        rows.append(row)
    return pd.DataFrame(rows), axes


def shown(table, axes):
    """The exponents as the page shows them."""
    out = {"Solver": table["solver"], "Runs": table["runs"], "Failed": table["failed"],
           "Slowest solve [s]": table["slowest"].map(lambda v: sig(v, 3))}
    for measure, _, title in MEASURES:
        for axis, text in AXES:
            if axis in axes:
                out[f"{title} vs {text.split(' (')[0]}"] = \
                    table[f"{measure}_vs_{axis}"].map(lambda v: f"{v:+.2f}" if np.isfinite(v) else "—")
    return pd.DataFrame(out)


def figure(frame, table, axes, colors, out):
    """A panel per measure and axis: per solver the median over the other axes at each value, log-log; the
    legend gives the fitted exponent."""
    fig, grid = plt.subplots(len(MEASURES), len(axes), figsize=(4.2 * len(axes), 7.2), squeeze=False)
    exponent = table.set_index("solver")
    for row, (measure, unit, _) in enumerate(MEASURES):
        for col, axis in enumerate(axes):
            ax = grid[row][col]
            for label in table["solver"]:
                medians = frame[frame["label"] == label].groupby(axis)[measure].median()
                slope = exponent.at[label, f"{measure}_vs_{axis}"]
                ax.plot(medians.index, medians.to_numpy(), marker="o", color=colors.get(label, "0.3"),
                        label=f"{label} ({slope:+.2f})" if np.isfinite(slope) else label)
            ax.set_xscale("log")
            ax.set_yscale("log")
            log_ticks(ax, axis="y")
            ax.set_xlabel(dict(AXES)[axis])
            ax.set_ylabel(unit if col == 0 else "")
            ax.legend(fontsize=7, title="fitted exponent", title_fontsize=7)
    fig.suptitle("Scale: time against N, M and map size (median over the other axes)")
    fig.tight_layout()
    return save(fig, out, NAME)


def artifacts(store, options, colors, out):
    """The scale figure and its table of exponents, when the store spans two M or two map sizes."""
    frame = scale_runs(store.runs, grad_cost(store, options))
    table, axes = exponents(frame, store.labels)
    if frame.empty or not ({"m", "nodes"} & set(axes)):
        return []
    files = figure(frame, table, axes, colors, out) + write_table(table, out, NAME, shown(table, axes))
    span = ", ".join(f"{dict(AXES)[axis].split(' (')[0]} {sig(frame[axis].min())}–{sig(frame[axis].max())}"
                     for axis in axes)
    return [Artifact(NAME, "figure", "Scale: time per evaluation and per solve against N, M and map size",
                     "Per solver, the wall time of a run per charged evaluation (as the budget counts them) and of "
                     f"the whole solve, against each size that varies ({span}). Each point is the median over the "
                     "runs at that value (the other sizes pooled); the exponent in the legend and the table is "
                     "fitted to every run at once, time ∝ N^a · M^b · nodes^c (least squares on the logs), so each "
                     "one holds the other sizes fixed: 1 is linear growth, 0 none. Failed runs (infeasible, error, "
                     "timeout) are timed like the others and counted beside them, with each solver's slowest "
                     "solve.", files,
                     html=to_html(shown(table, axes)), scope=covered(store.runs))]
