"""Model error: per terrain and N, the best mission time under each vehicle model, and the best path of the first
model (seed) evaluated under the others (the problem library evaluates stored paths; no solver runs)."""
import numpy as np
import pandas as pd

from roverbench.reports.artifact import Artifact
from roverbench.reports.data.aggregate import feasible
from roverbench.reports.data.classes import model_order, params_of
from roverbench.reports.data.coverage import covered
from roverbench.reports.data.numbers import percent, seconds
from roverbench.reports.sections.fig_paths import rebuild_problem
from roverbench.reports.table_io import to_html, write_table

NAME = "model_error"


def best_by_model(runs):
    """The best feasible run per (terrain, n, vehicle model) of the (terrain, n) that more than one model ran: one
    row each, with its key, mission time and y."""
    ok = feasible(runs)
    best = ok.loc[ok.groupby(["terrain", "n", "vehicle_model"])["mission_time"].idxmin()]
    return best[best.groupby(["terrain", "n"])["vehicle_model"].transform("nunique") > 1]


def model_differences(runs):
    """Per (terrain, n) with every model: (best of model − best of the first model) / best of the first model."""
    models = model_order(runs["vehicle_model"].unique())
    best = best_by_model(runs).pivot_table(index=["terrain", "n"], columns="vehicle_model", values="mission_time")
    best = best.reindex(columns=models).dropna()
    return best[models[1:]].sub(best[models[0]], axis=0).div(best[models[0]], axis=0)


def under_model(row, vehicle):
    """The stored path of `row` evaluated with another vehicle: (mission time, feasible, max |v/v0 - 1|, why-not)."""
    problem, why = rebuild_problem(row, vehicle=vehicle)
    if problem is None:
        return np.nan, False, np.nan, why
    try:
        y = np.asarray(row["y"], float)
        ev = problem.evaluate(y)
        deviation = problem.max_speed_deviation(y)
    except Exception as exc:  # the path could not be evaluated under that model; say why on the page
        return np.nan, False, np.nan, f"{type(exc).__name__}: {exc}"
    return float(ev["mission_time"]), bool(ev.get("feasible", True)), deviation, ""


def rows_for(best, models, rtol):
    """Raw and shown rows, one per (terrain, n), plus the notes of evaluations that failed."""
    base = models[0]
    raw, shown, notes = [], [], []
    for (_, n), cells in best.groupby(["terrain", "n"], sort=True):
        by = {r["vehicle_model"]: r for _, r in cells.iterrows()}
        first = by.get(base, next(iter(by.values())))
        label = first["instance_label"].replace(f" [{first['vehicle_model']}]", "")
        rec, row = {"terrain": label, "n": n}, {"Terrain": label, "N": n}
        for model in models:
            rec[f"best_{model}"] = by[model]["mission_time"] if model in by else np.nan
            row[f"Best {model} [s]"] = seconds(rec[f"best_{model}"])
        if base in by:
            _, _, own, _ = under_model(by[base], params_of(by[base]["problem_params"]).get("vehicle"))
            rec[f"{base}_path_max_dv_{base}"] = own
            row[f"{base} path: max |v/v0 − 1| under {base}"] = _fraction(own)
        for model in models[1:]:
            diff = (rec[f"best_{model}"] - rec[f"best_{base}"]) / rec[f"best_{base}"]
            rec[f"diff_{model}_pct"] = diff * 100
            row[f"{model} vs {base}, best [%]"] = percent(diff)
            if base not in by or model not in by:
                continue
            vehicle = params_of(by[model]["problem_params"]).get("vehicle")
            time, ok, deviation, why = under_model(by[base], vehicle)
            if why:
                notes.append(f"{label} N = {n}: the {base} path could not be evaluated under {model} ({why})")
            error = (by[base]["mission_time"] - time) / time
            differs = ok and rec[f"best_{model}"] < time * (1 - rtol)
            rec.update({f"{base}_path_under_{model}": time, f"{base}_path_feasible_under_{model}": ok,
                        f"{base}_error_vs_{model}_pct": error * 100, f"{base}_path_max_dv_{model}": deviation,
                        f"{model}_optimum_differs": differs})
            row[f"{base} path under {model} [s]"] = seconds(time) + ("" if ok or why else " (infeasible)")
            row[f"{base} time error vs {model} [%]"] = percent(error)
            row[f"max |v/v0 − 1| under {model}"] = _fraction(deviation)
            row[f"{model} optimum elsewhere"] = (f"yes, {percent((time - rec[f'best_{model}']) / time)} % faster"
                                                 if differs else "no" if ok else "–")
        raw.append(rec)
        shown.append(row)
    return pd.DataFrame(raw), pd.DataFrame(shown), notes


def _fraction(value):
    """A speed deviation for the page: two decimals, – when unknown."""
    return "–" if not np.isfinite(value) else f"{value:.2f}"


def artifacts(store, options, out):
    """The model error table when the store holds more than one vehicle model, else nothing."""
    runs = store.runs
    models = model_order(runs["vehicle_model"].unique())
    if len(models) < 2:
        return []
    best = best_by_model(runs)
    raw, shown, notes = rows_for(best, models, options.reach_rtol)
    compared = runs.set_index(["terrain", "n"]).index.isin(best.set_index(["terrain", "n"]).index)
    return [Artifact(NAME, "table", f"Model error: {' vs '.join(models)}",
                     f"Per terrain and N: the best feasible mission time the store found under each vehicle model, "
                     f"their relative difference, and the best {models[0]} path evaluated under each other model: "
                     f"its time there, the error of the {models[0]} time on that same path "
                     f"((t_{models[0]} − t) / t), "
                     f"and whether the other model's own best path is faster than it by more than "
                     f"{options.reach_rtol * 100:g} % (its optimum is a different path). max |v/v0 − 1|: how far "
                     f"the speed strays from v0 along the best {models[0]} path under each model (the paper "
                     "claims the v ≈ v0 linearization holds within 10 %, i.e. 0.10).",
                     write_table(raw, out, NAME, shown), "; ".join(notes), to_html(shown),
                     scope=covered(runs[compared]))]
