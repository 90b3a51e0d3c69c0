"""Read a results store (runs, traces, iterates parquet dirs + meta.json) into normalized pandas frames.

Optional columns the harness may not have written (reference columns, counts, ...) are added as NaN (flags as
False), so every figure can rely on them; gaps are recomputed from their reference values where those exist;
an older store's statuses are read as the new ones; each row gets its feasibility (derived where the store predates
the column), its problem class, vehicle model and terrain (reports/data/classes.py), a readable instance label, its
solver label (labels.py), its time with the reference's cost, and what its verdicts are judged against (targets.py).
"""
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from roverbench.bench.results.contract import BOUND_TOL, LEGACY_STATUSES, ZONE_TOL
from roverbench.reports.data import combine, sources, targets
from roverbench.reports.data.classes import RECIPE, describe, params_of, per_recipe, vehicle_model, zones_of
from roverbench.reports.data.keys import keys_at, rows_of, taken
from roverbench.reports.data.labels import solver_labels
from roverbench.reports.data.sources import ReportError

PAPER_SCHEMES = ("interior-point", "sqp", "active-set", "quasi-newton", "sa")
REQUIRED = ("solver", "n", "status", "mission_time")
NUMERIC = ("terrain_seed", "m", "seed", "budget", "straight_time", "improvement", "improvement_pct",
           "wall_time", "cpu_time", "objective_time", "nfev", "ngev", "nit", "ncev", "ncgev", "min_speed",
           "bound_violation", "max_violation", "max_slope_deg", "t_ref", "gap", "best_known_n", "gap_best",
           "reference_seeded", "calibration", "reference_time", "charged", "charge_gradient", "charge_constraint",
           "charge_jacobian", "first_feasible")
FLAGS = ("stochastic", "plugin_success", "uses_reference", "reference_violated")   # False when the store lacks them
TEXT_DEFAULTS = {"problem": "problem", "problem_key": "", "problem_params": "{}", "solver_family": "",
                 "gradient": "exact", "message": "", "solver_params": "{}", "constraint_mode": "",
                 "formulation": "waypoints"}


@dataclass
class StoreTables:
    """The normalized tables of one store, plus what the loader had to note about it."""
    path: Path
    runs: pd.DataFrame
    traces: pd.DataFrame
    iterates: pd.DataFrame
    meta: dict
    notes: list = field(default_factory=list)
    grad_cost: float | None = None       # meta.json's measured cost of a gradient in value evaluations, if any
    leave_one_out: bool = False          # f_L of every run is the best of the other solvers (targets.for_options)
    others: pd.DataFrame = field(default_factory=pd.DataFrame)   # stored cells not in their last run's config
    apart: pd.DataFrame = field(default_factory=pd.DataFrame)    # cells on problems whose keys differ: not compared
    stores: list = field(default_factory=list)   # the stores read: name, path, meta, cells, cross_machine, against
    warnings: list = field(default_factory=list)     # one line per store that is half-written or did not finish

    @property
    def labels(self):
        """Solver labels in report order: the paper's five schemes first, then the rest sorted."""
        return list(self.runs["label"].cat.categories)

    @property
    def reference_labels(self):
        """Labels of the solvers that used the harness's continuous reference (shown as their own category)."""
        return set(self.runs.loc[self.runs["uses_reference"], "label"])


def instance_key(problem, params_json, m, formulation="waypoints"):
    """Identify one problem instance (terrain + vehicle + sampling + formulation) independently of N: the free
    formulation's cells are a problem of their own, never pooled with the waypoints'."""
    try:
        params = json.loads(params_json) if isinstance(params_json, str) and params_json else {}
    except json.JSONDecodeError as exc:
        raise ReportError(f"problem_params is not JSON: {params_json!r}") from exc
    if not isinstance(params, dict):
        raise ReportError(f"problem_params is not a JSON object: {params_json!r}")
    params.pop("n", None)
    m_part = "" if m is None or (isinstance(m, float) and np.isnan(m)) else f"|m={int(m)}"
    free_part = "" if formulation == "waypoints" else f"|{formulation}"
    return f"{problem}|{json.dumps(params, sort_keys=True)}{m_part}{free_part}"


def instance_labels(runs):
    """Short human label per row: 'gaussian seed 3', then '+ 4 zones' and '[exact]' when they apply, and ' #k'
    where instances would still share a label."""
    first = runs.drop_duplicates("instance").set_index("instance")
    texts = {}
    for instance, row in first.iterrows():
        params = params_of(row["problem_params"])
        seed, zones, model = row["terrain_seed"], len(zones_of(params)), vehicle_model(params)
        text = f"{row['problem']} seed {int(seed)}" if np.isfinite(seed) else row["problem"]
        text += f" + {zones} zone{'s' if zones > 1 else ''}" if zones else ""
        texts[instance] = text + (f" [{model}]" if model != "seed" else "") + (
            f" ({row['formulation']})" if row["formulation"] != "waypoints" else "")
    texts = pd.Series(texts, dtype=str)
    numbered = texts + " #" + (texts.groupby(texts).cumcount() + 1).astype(str)
    return runs["instance"].map(texts.where(~texts.duplicated(keep=False), numbered))


def natural(name):
    """A sort key reading the numbers in a name as numbers ('budget 500·N' before 'budget 3000·N')."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


def solver_order(names):
    """The paper's schemes in the paper's order, then every other solver alphabetically (numbers by value)."""
    base = {name: name.split("[")[0].strip() for name in names}
    paper = sorted((n for n in names if base[n] in PAPER_SCHEMES),
                   key=lambda n: (PAPER_SCHEMES.index(base[n]), natural(n)))
    return paper + sorted((n for n in names if base[n] not in PAPER_SCHEMES), key=natural)


def normalize_runs(runs):
    """Check required columns, add optional ones, derive instance, label and recomputed gaps."""
    missing = [c for c in REQUIRED if c not in runs.columns]
    if missing:
        raise ReportError(f"runs table lacks column(s): {', '.join(missing)}")
    runs = runs.copy()
    for col in NUMERIC:
        runs[col] = pd.to_numeric(runs[col], errors="coerce").astype(float) if col in runs else np.nan
    for col, default in TEXT_DEFAULTS.items():
        runs[col] = runs[col].fillna(default).astype(str) if col in runs else default
    runs["mission_time"] = pd.to_numeric(runs["mission_time"], errors="coerce").astype(float)
    runs["n"] = pd.to_numeric(runs["n"], errors="raise").astype(int)
    runs["status"] = runs["status"].astype(str)
    runs["seed"] = runs["seed"].fillna(0).astype(int)
    for col in FLAGS:
        runs[col] = runs[col].fillna(False).astype(bool) if col in runs else False
    if "key" not in runs:
        runs["key"] = [f"row{i}" for i in range(len(runs))]
    if "y" not in runs:
        runs["y"] = None
    runs["straight_feasible"] = runs["straight_feasible"].astype("boolean") if "straight_feasible" in runs \
        else pd.Series(pd.NA, runs.index, "boolean")
    runs["best_known_by"] = runs["best_known_by"].astype(object) if "best_known_by" in runs else None
    derive_values(runs)
    runs["feasible"] = judged_feasible(runs)
    runs["instance"] = per_recipe(runs, instance_key, (*RECIPE, "formulation"))
    runs["instance_label"] = instance_labels(runs)
    describe(runs)
    labelled(runs)
    runs["total_time"] = solve_seconds(runs) + runs["reference_time"].fillna(0.0).where(runs["uses_reference"], 0.0)
    return runs


def solve_seconds(runs):
    """A solve's own time: its processor time where that is less than its wall time (the worker shared its core
    or waited), else the wall time (solves are single-threaded, so on an idle core the two agree)."""
    return np.fmin(runs["wall_time"], runs["cpu_time"])


def labelled(runs):
    """Set each row's solver label (labels.py), ordered as the report orders solvers (in place); returns runs."""
    labels = solver_labels(runs)
    runs["label"] = pd.Categorical(labels, categories=solver_order(set(labels)))
    return runs


def derive_values(runs):
    """Fill improvement from straight_time and recompute gap / gap_best from t_ref / best_known_n (relative)."""
    mt = runs["mission_time"]
    runs["improvement"] = runs["improvement"].where(runs["improvement"].notna(), runs["straight_time"] - mt)
    for gap, ref in (("gap", "t_ref"), ("gap_best", "best_known_n")):
        recomputed = (mt - runs[ref]) / runs[ref]
        runs[gap] = recomputed.where(runs[ref].notna() & mt.notna(), runs[gap])


def judged_feasible(runs):
    """The harness's `feasible` (bounds and zones), derived from the violations where a row lacks it; never for
    an infeasible status."""
    stored = runs["feasible"].astype("boolean") if "feasible" in runs else pd.Series(pd.NA, runs.index, "boolean")
    bound, zone = runs["bound_violation"], runs["max_violation"]
    derived = (bound.isna() | (bound <= BOUND_TOL)) & (zone.isna() | (zone <= ZONE_TOL))
    return stored.fillna(derived).astype(bool) & (runs["status"] != "infeasible")


def migrate_statuses(runs, notes):
    """Read an older store's statuses as the new ones (ok → converged, failed → budget), with a note."""
    legacy = runs["status"].isin(list(LEGACY_STATUSES))
    if legacy.any():
        counts = runs.loc[legacy, "status"].value_counts().sort_index()
        notes.append("older statuses read as the new ones: " + ", ".join(
            f"{k} → {LEGACY_STATUSES[k]} ({v} cell(s))" for k, v in counts.items()))
        runs["status"] = runs["status"].replace(LEGACY_STATUSES)
    return runs


def declared_grad_cost(meta, notes):
    """meta.json's grad_cost (time of value+gradient / time of value); None with a note when absent or unusable."""
    value = meta.get("grad_cost")
    if isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value) and value >= 0:
        return float(value)
    why = "has no grad_cost" if value is None else f"has an unusable grad_cost {value!r}"
    notes.append(f"meta.json {why}: a gradient evaluation is charged 1.0 value evaluation (unless --grad-cost)")
    return None


CELL_COLUMNS = ("label", "solver", "problem_key", "instance", "instance_label", "n", "seed", "straight_time")
TRACE_CELL_COLUMNS = ("label", "n")     # what the sections read beside a trace record; the rest is the run's, by key


def attach_cells(table, runs, name, notes, columns=CELL_COLUMNS):
    """Give trace/iterate rows `columns` of their cell by key (a table's own copies are dropped: runs is the
    authority on what a key is). Rows are matched by category codes and the cell's text columns come as
    categories, so millions of trace rows cost integers, not strings."""
    if table is None or table.empty:
        notes.append(f"no {name} table in the store")
        return pd.DataFrame()
    if "key" not in table:
        raise ReportError(f"{name} table lacks column: key")
    cell = rows_of(table["key"], runs)
    kept = cell >= 0
    joined = table.loc[kept, [c for c in table.columns if c not in CELL_COLUMNS]].reset_index(drop=True)
    joined["key"] = keys_at(cell[kept], runs)
    for column in columns:
        joined[column] = taken(runs[column], cell[kept])
    if len(joined) < len(table):
        notes.append(f"{len(table) - len(joined)} {name} row(s) belong to no cell in runs and are ignored")
    return joined


def load_store(path, every_cell=False):
    """Read the store at `path`; raises FileNotFoundError / ReportError when it has no readable runs. Only the cells
    of its last run's config are covered unless every_cell."""
    return load_stores([sources.store_source(path)], every_cell)


def load_stores(found, every_cell=False):
    """Read several Sources (sources.py) as one store: the first one's path and meta.json, every store's rows
    tagged with it; cells left out, set apart or shared are kept aside or noted (combine.py)."""
    found = sources.unique_names(list(found))
    merged = combine.merge(found, every_cell)
    notes = list(merged.notes)
    runs = migrate_statuses(normalize_runs(merged.runs), notes)
    runs, apart, elsewhere = combine.comparable(runs, merged.stores)
    if len(elsewhere):
        notes.append(f"{len(elsewhere)} cell(s) of {', '.join(sorted(set(elsewhere['store'])))} are on problems the "
                     "reported stores did not run: left out")
    runs = labelled(runs.reset_index(drop=True))
    others = labelled(normalize_runs(merged.others)) if len(merged.others) else pd.DataFrame()
    meta = found[0].meta
    if not meta:
        notes.append("no meta.json in the store")
    traces = attach_cells(merged.traces, runs, "traces", notes, TRACE_CELL_COLUMNS)
    if not traces.empty and "ngev" not in traces:
        traces["ngev"] = 0
        notes.append("the traces have no ngev (an older store): gradient evaluations before a first hit count as 0")
    if not traces.empty:
        traces["charged"] = pd.to_numeric(traces["charged"], errors="coerce").astype(float) \
            if "charged" in traces else np.nan
    iterates = attach_cells(merged.iterates, runs, "iterates", notes)
    targets.attach(runs, traces, notes)
    # a row that counted nothing (an error before the first call) has no cost to charge
    counted = runs["nfev"].fillna(0) > 0
    uncharged = int((runs["charged"].isna() & counted).sum()) + (int(traces["charged"].isna().sum())
                                                                  if not traces.empty else 0)
    grad_cost = declared_grad_cost(meta, notes if uncharged else [])
    if uncharged:
        notes.append(f"{uncharged} run or trace row(s) have no charged evaluation count (an older store): they are "
                     "charged nfev + g·ngev, g the gradient cost of meta.json or --grad-cost, and no constraint "
                     "evaluations")
    warnings = [w for source in found for w in source.warnings]
    notes += warnings
    return StoreTables(found[0].path, runs, traces, iterates, meta, notes, grad_cost, others=others, apart=apart,
                       stores=merged.stores, warnings=warnings)
