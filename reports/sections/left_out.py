"""What the report did not pool, said where a reader sees it: the stored cells that are not in the config of their
store's last run, the cells on problems whose keys differ between stores (not comparable), and the stores read
(machine, date, commit, libraries) with the ones timed on another machine marked; each a table and a finding."""
import numpy as np
import pandas as pd

from roverbench.bench.results import archive as archive_lib
from roverbench.reports.artifact import Artifact
from roverbench.reports.data.coverage import covered
from roverbench.reports.table_io import to_html, write_table

OTHERS, APART, STORES = "not_in_config", "not_comparable", "stores"
NAMES = (OTHERS, APART, STORES)
MAX_LISTED = 4          # solvers or terrains named in a finding before "and k more"


def listed(names):
    """'a, b, c and 2 more'."""
    names = list(names)
    more = f" and {len(names) - MAX_LISTED} more" if len(names) > MAX_LISTED else ""
    return ", ".join(names[:MAX_LISTED]) + more


def ns_text(rows):
    """'4, 8' of the N values of rows."""
    return ", ".join(str(int(n)) for n in sorted(rows["n"].unique()))


def table(name, title, caption, frames, out, scope):
    """The one-table artifact list of a left-out section: raw rows to csv, shown rows to md and the page."""
    raw, shown = frames
    return [Artifact(name, "table", title, caption, write_table(raw, out, name, shown), html=to_html(shown),
                     scope=scope)]


def others_frames(others):
    """Raw and shown: per store, solver and version the cells not in the config, their terrains, N and statuses."""
    version = others["solver_version"].fillna("") if "solver_version" in others else pd.Series("", others.index)
    raw = []
    for (store, solver, v), rows in others.assign(version=version).groupby(["store", "solver", "version"],
                                                                           sort=True):
        statuses = ", ".join(f"{k}: {c}" for k, c in rows["status"].value_counts().sort_index().items())
        last = rows["started_at"].max() if "started_at" in rows else None
        raw.append({"store": store, "solver": solver, "version": v, "cells": len(rows),
                    "terrains": rows["instance"].nunique(), "n": ns_text(rows), "statuses": statuses,
                    "last_started": "" if last is None or pd.isna(last) else str(last)[:19]})
    raw = pd.DataFrame(raw)
    shown = pd.DataFrame({"Store": raw["store"], "Solver": raw["solver"], "Version": raw["version"],
                          "Cells": raw["cells"], "Terrains": raw["terrains"], "N": raw["n"],
                          "Statuses": raw["statuses"], "Last run": raw["last_started"]})
    return raw, shown


def others_table(store, out):
    """The stored cells outside the config of their store's last run (none: nothing)."""
    if store.others.empty:
        return []
    raw, shown = others_frames(store.others)
    if len(store.stores) < 2:
        raw, shown = raw.drop(columns="store"), shown.drop(columns="Store")
    return table(OTHERS, f"Stored cells not in the current config ({len(store.others)})",
                 "Cells the store holds that are not cells of the config of its last run (meta.json config_text, "
                 "expanded as `roverbench run` expands it): a solver or an option no longer in it, a plugin version "
                 "since bumped, an N or a terrain dropped. They are left out of every table, figure and finding "
                 "above; --all-cells (Options(every_cell=True)) includes them.",
                 (raw, shown), out, covered(store.others, "cells"))


def apart_frames(apart, stores):
    """Raw and shown: per store, terrain and N the cells whose problem key differs from the one compared, and which
    libraries of that store differ from the first store's."""
    base = stores[0]["meta"].get("packages") or {}
    meta = {s["name"]: s["meta"] for s in stores}
    raw = []
    for (store, label, n), rows in apart.groupby(["store", "instance_label", "n"], sort=True):
        packages = meta[store].get("packages") or {}
        changed = [f"{k} {packages.get(k)} vs {base.get(k)}" for k in sorted(set(packages) | set(base))
                   if packages.get(k) != base.get(k) and k != "roverbench"]
        raw.append({"store": store, "terrain": label, "n": int(n), "cells": len(rows),
                    "solvers": ", ".join(sorted(rows["solver"].unique())),
                    "problem_key": rows["problem_key"].iloc[0], "compared_key": rows["expected_key"].iloc[0],
                    "libraries_differing": "; ".join(changed)})
    raw = pd.DataFrame(raw)
    shown = pd.DataFrame({"Store": raw["store"], "Terrain": raw["terrain"], "N": raw["n"], "Cells": raw["cells"],
                          "Solvers": raw["solvers"], "Its problem key": raw["problem_key"],
                          "Key compared": raw["compared_key"],
                          "Libraries that differ": raw["libraries_differing"].replace("", "–")})
    return raw, shown


def apart_table(store, out):
    """The cells on problems whose key differs from the one the report compares (none: nothing)."""
    if store.apart.empty:
        return []
    return table(APART, f"Not comparable: the same terrain and N under another problem key ({len(store.apart)} cells)",
                 "A problem key hashes the problem's full specification and its terrain's heights, so two stores whose "
                 "keys differ for one terrain and N did not solve the same problem (another build of the terrain by "
                 "other library versions, other vehicle or zone parameters). Such cells are not pooled with the first "
                 "store's (the key compared) and enter no table, figure, f_L or finding above.",
                 apart_frames(store.apart, store.stores), out, covered(store.apart, "cells"))


def stores_frames(stores):
    """Raw and shown: one row per store read."""
    raw = []
    for s in stores:
        meta = s["meta"]
        git = meta.get("git") if isinstance(meta.get("git"), dict) else {}
        raw.append({"store": s["name"], "path": str(s["path"]), "role": "compared against" if s["against"]
                    else "reported", "cells": s["cells"], "left_out": s["left_out"],
                    "machine": archive_lib.machine_text(meta), "cross_machine": s["cross_machine"],
                    "started_at": meta.get("started_at") or "", "commit": (git.get("commit") or "")[:12],
                    "libraries": archive_lib.libraries(meta)})
    raw = pd.DataFrame(raw)
    shown = pd.DataFrame({"Store": raw["store"], "Role": raw["role"], "Cells": raw["cells"],
                          "Machine": raw["machine"] + np.where(raw["cross_machine"], " (another machine)", ""),
                          "Run started": raw["started_at"], "Commit": raw["commit"].replace("", "–"),
                          "Libraries": raw["libraries"], "Path": raw["path"]})
    return raw, shown


def stores_table(store, out):
    """The stores of a report that reads several (one store: nothing, its meta.json is on the page)."""
    if len(store.stores) < 2:
        return []
    return table(STORES, f"The {len(store.stores)} stores of this report",
                 "Cells are joined by problem key (the terrain, vehicle, zones and N) and kept apart by budget; f_L is "
                 "the best any store found on a problem; a solver whose name occurs in several stores carries its "
                 "store in its label. Machine: meta.json's CPU; a store run on another machine than the first has "
                 "its times shown as measured and marked, never ranked against the others'.",
                 stores_frames(store.stores), out, covered(store.runs, "cells"))


def artifacts(store, out):
    """Every left-out table this store needs, in page order."""
    return stores_table(store, out) + others_table(store, out) + apart_table(store, out)


def findings(store):
    """One plain line per kind of cell left out (outside the current config, not comparable) and per store timed on
    another machine."""
    lines = []
    others = store.others
    if len(others):
        solvers = [f"{solver} ({len(rows)} cells, N = {ns_text(rows)})" for solver, rows in
                   others.groupby("solver", sort=True)]
        lines.append(f"{len(others)} stored cell(s) are not in the config of the last run: {listed(solvers)}. They "
                     "are left out of this report (listed in the table of cells not in the current config; "
                     "--all-cells includes them).")
    apart = store.apart
    if len(apart):
        where = [f"{label} N = {int(n)}" for (label, n), _ in apart.groupby(["instance_label", "n"], sort=True)]
        lines.append(f"{len(apart)} cell(s) of {', '.join(sorted(set(apart['store'])))} are not comparable: their "
                     f"problem keys differ from the first store's on {listed(where)} (another terrain build or "
                     "other problem parameters); they are left out of every verdict.")
    for s in store.stores:
        if s["cross_machine"]:
            lines.append(f"The times of {s['name']} were measured on another machine "
                         f"({archive_lib.machine_text(s['meta'])}) than {store.stores[0]['name']}'s "
                         f"({archive_lib.machine_text(store.stores[0]['meta'])}): cross-machine, shown as measured "
                         "and not ranked against the others'.")
    return lines
