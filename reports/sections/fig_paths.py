"""Path figures on the terrain: every solver's N = 6 optimum (the paper's Fig. 2) and quasi-Newton iterates (Fig. 3)."""
import json

import numpy as np
from matplotlib.patches import Circle, Polygon

from roverbench.bench.results.contract import FAILED
from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import instance_order, nearest_n
from roverbench.reports.data.classes import params_of, zones_of
from roverbench.reports.style import legend, plt, save, solver_markers

MAX_ITERATES = 8   # intermediate paths drawn in fig3 (evenly spaced, first and last included)


def rebuild_problem(row, vehicle=None):
    """The cell's Problem rebuilt with problems.make (its terrain and waypoint x; `vehicle` replaces its vehicle when
    given); (None, why) if impossible."""
    params = json.loads(row["problem_params"] or "{}")
    params.pop("n", None)
    if vehicle is not None:
        params["vehicle"] = vehicle
    if "m" not in params and np.isfinite(row["m"]):
        params["m"] = int(row["m"])
    try:
        from roverbench import problems  # only the path figures need it; the rest of the report works without it
        return problems.make(row["problem"], n=int(row["n"]), **params), ""
    except Exception as exc:  # any failure only costs this figure its terrain; say why on the page
        return None, f"terrain of {row['instance_label']} could not be rebuilt ({type(exc).__name__}: {exc})"


def pick_instance(runs, terrain_seed):
    """The instance to draw: the requested terrain seed, else the first one (lowest seed); plus a note."""
    order = instance_order(runs)
    if terrain_seed is not None:
        seeds = runs.drop_duplicates("instance").set_index("instance")["terrain_seed"]
        chosen = [i for i in order if seeds[i] == terrain_seed]
        if chosen:
            return chosen[0], ""
        return order[0], f"terrain seed {terrain_seed} is not in the store; drew the first terrain"
    return order[0], ""


def polyline(problem, y, formulation="waypoints"):
    """x and y of the path start → waypoints → goal, or of a free path's own vertices (x and y in turn)."""
    if formulation == "free":
        xy = np.asarray(y, float).reshape(-1, 2)
        return xy[:, 0], xy[:, 1]
    xs = np.concatenate([[problem.start[0]], np.asarray(problem.x_nodes, float), [problem.goal[0]]])
    ys = np.concatenate([[problem.start[1]], np.asarray(y, float), [problem.goal[1]]])
    return xs, ys


def draw_zones(ax, zones):
    """Keep-out zones ({"circle": [cx, cy, r]} / {"polygon": [[x, y], ...]}) as hatched outlines, one legend entry."""
    for i, zone in enumerate(zones):
        style = dict(fill=False, edgecolor="crimson", hatch="//", lw=1.6, zorder=4,
                     label="keep-out zone" if i == 0 else None)
        if "circle" in zone:
            cx, cy, r = zone["circle"]
            ax.add_patch(Circle((cx, cy), r, **style))
        elif "polygon" in zone:
            ax.add_patch(Polygon(np.asarray(zone["polygon"], float), closed=True, **style))


def terrain_axes(problem, title, zones=(), size=(10.5, 5.6)):
    """A figure with the terrain as filled contours, the keep-out zones, the straight line, start and goal."""
    t = problem.terrain
    fig, ax = plt.subplots(figsize=size)
    filled = ax.contourf(np.asarray(t.x), np.asarray(t.y), np.asarray(t.z).T, levels=24, cmap="gist_earth")
    fig.colorbar(filled, ax=ax, label="terrain height H [m]", shrink=0.85)
    draw_zones(ax, zones)
    xs, ys = polyline(problem, problem.straight_line())
    ax.plot(xs, ys, "--", color="k", lw=1.3, label="straight line")
    for point, marker, size_, name in ((problem.start, "s", 8, "start"), (problem.goal, "*", 13, "goal")):
        ax.plot(*point, marker, color="k", mec="w", ms=size_, zorder=7, clip_on=False, label=name)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    ax.grid(False)
    return fig, ax


def has_path(row):
    """A cell with a finite mission time and a design vector of length n (a free path: vertices, x and y in turn)."""
    y = row["y"]
    if not (bool(np.isfinite(row["mission_time"])) and isinstance(y, (list, tuple, np.ndarray))):
        return False
    return len(y) >= 4 and len(y) % 2 == 0 if row["formulation"] == "free" else len(y) == row["n"]


PATHS_CAPTION = ("Filled contours: the terrain (square: start, star: goal; hatched: keep-out zones). Markers: the "
                 "design waypoints, one shape per solver; line widths decrease so that coinciding paths stay "
                 "visible; stochastic solvers: "
                 "the lowest seed with a path; dotted lines with x: infeasible, error or timeout cells.")


def paths_figure(store, instance, wanted_n, colors, out, name, title, notes=(), suffix=""):
    """Terrain, keep-out zones, straight line and each solver's path on one instance at the N nearest wanted_n;
    titled '<title> at N = n<suffix>'."""
    here = store.runs[store.runs["instance"] == instance]
    n = nearest_n(here["n"], wanted_n)
    notes = list(notes) + ([] if n == wanted_n else [f"N = {wanted_n} is not in the store for this terrain; "
                                                      f"drew N = {n}"])
    cells = here[here["n"] == n].sort_values("seed")
    problem, why = rebuild_problem(cells.iloc[0])
    if problem is None:
        return Artifact(name, "figure", title, note="; ".join(notes + ["skipped: " + why]))
    straight = cells["straight_time"].dropna()
    fig, ax = terrain_axes(problem, f"{cells['instance_label'].iloc[0]}, N = {n}: optimal path of every solver"
                           + (f" (straight line {straight.iloc[0]:.2f} s)" if len(straight) else ""),
                           zones_of(params_of(cells["problem_params"].iloc[0])))
    missing, widths, markers = [], np.linspace(7.0, 1.2, max(len(store.labels), 2)), solver_markers(store.labels)
    for width, label in zip(widths, store.labels):
        rows = [r for _, r in cells[cells["label"] == label].iterrows()]
        drawn = next((r for r in rows if has_path(r)), None)
        if drawn is None:
            missing += [f"{label} ({r['status']})" for r in rows[:1]]
            continue
        xs, ys = polyline(problem, drawn["y"], drawn["formulation"])
        failed = drawn["status"] in FAILED
        ax.plot(xs, ys, ":" if failed else "-", marker="x" if failed else markers[label], color=colors[label],
                lw=width, ms=width + 3,
                label=f"{label}: {drawn['mission_time']:.2f} s" + (f" [{drawn['status']}]" if failed else ""))
    if missing:
        notes.append("no path for: " + ", ".join(missing))
        ax.text(0.01, 0.01, "no path: " + ", ".join(missing), transform=ax.transAxes, fontsize=8, color="firebrick")
    legend(ax)
    return Artifact(name, "figure", f"{title} at N = {n}{suffix}", PATHS_CAPTION, save(fig, out, name),
                    "; ".join(notes))


def fig2(store, options, colors, out):
    """Terrain, straight line and each solver's path at N = options.paths_n on one terrain (the paper's Fig. 2)."""
    instance, note = pick_instance(store.runs, options.terrain_seed)
    return paths_figure(store, instance, options.paths_n, colors, out, "fig2_paths", "Optimal paths",
                        [note] if note else [], " (paper Fig. 2)")


def pick_iterates(store, options, prefer_instance):
    """Iterate rows of the requested solver at the requested N, of one cell (the fig2 terrain when possible)."""
    it = store.iterates
    if it.empty:
        return None, "skipped: the store has no iterates (enable iterate recording for these cells in the config)"
    base = it["solver"].str.split("[").str[0]
    chosen = it[(base == options.iterations_solver) & (it["n"] == options.iterations_n)]
    if chosen.empty:
        have = sorted({f"{s} N={n}" for s, n in zip(it["solver"], it["n"])})
        return None, (f"skipped: no iterates of {options.iterations_solver} at N = {options.iterations_n} "
                      f"(the store has: {', '.join(have)})")
    keys = chosen.sort_values(["seed", "key"])
    on_prefer = keys[keys["instance"] == prefer_instance]
    key = (on_prefer if len(on_prefer) else keys)["key"].iloc[0]
    return improving(chosen[chosen["key"] == key].sort_values("iteration")), ""


def improving(rows):
    """The iterates that lowered the best mission time so far (the harness records every evaluated point)."""
    times = rows["mission_time"].to_numpy(float)
    before = np.minimum.accumulate(np.concatenate([[np.inf], times[:-1]]))
    return rows[times < before]


def fig3(store, options, colors, out):
    """Intermediate paths of one quasi-Newton solve at N = options.iterations_n with their mission times."""
    instance, _ = pick_instance(store.runs, options.terrain_seed)
    rows, why = pick_iterates(store, options, instance)
    if rows is None:
        return Artifact("fig3_iterations", "figure", "Iterations", note=why)
    cell = store.runs[store.runs["key"] == rows["key"].iloc[0]].iloc[0]
    problem, why = rebuild_problem(cell)
    if problem is None:
        return Artifact("fig3_iterations", "figure", "Iterations", note="skipped: " + why)
    picks = np.unique(np.linspace(0, len(rows) - 1, min(MAX_ITERATES, len(rows))).round().astype(int))
    fig, ax = terrain_axes(problem, f"{cell['label']} iterates, {cell['instance_label']}, N = {cell['n']}",
                           zones_of(params_of(cell["problem_params"])))
    shades = plt.get_cmap("plasma")(np.linspace(0.0, 0.85, len(picks)))
    for shade, (_, r) in zip(shades, rows.iloc[picks].iterrows()):
        xs, ys = polyline(problem, r["y"])     # iterates are waypoints in either formulation
        ax.plot(xs, ys, "-o", color=shade, lw=1.3, ms=3.5,
                label=f"I{int(r['iteration'])}: {r['mission_time']:.2f} s")
    legend(ax)
    return Artifact("fig3_iterations", "figure",
                    f"Intermediate paths of {cell['label']} at N = {cell['n']} (paper Fig. 3)",
                    f"{len(picks)} of the {len(rows)} iterates that improved the best mission time so far, evenly "
                    "spaced, first (the start) and last included; I_k: the k-th evaluation.",
                    save(fig, out, "fig3_iterations"))
