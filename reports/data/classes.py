"""Problem classes (smooth, rugged, constrained, real), vehicle models and terrains of a store's rows."""
import json

import numpy as np

CLASSES = {"smooth": "Smooth terrain (gaussian, no keep-out zones)",
           "rugged": "Rugged terrain (crater fields, no keep-out zones)",
           "constrained": "Keep-out zones (any terrain with zones)",
           "real": "Real terrain (Jacksboro and DEM files, no keep-out zones)",
           "other": "Other terrain sources"}
SOURCE_CLASS = {"gaussian": "smooth", "craters": "rugged", "jacksboro": "real", "file": "real"}
MODELS = ("seed", "exact", "slope-limited")    # the problem library's vehicle models, in report order


def params_of(params_json):
    """problem_params as a dict ({} when empty or not a JSON object)."""
    try:
        params = json.loads(params_json) if params_json else {}
    except json.JSONDecodeError:
        return {}
    return params if isinstance(params, dict) else {}


def zones_of(params):
    """The keep-out zone specs of a problem ([] when it has none)."""
    zones = params.get("zones")
    return zones if isinstance(zones, list) else []


def problem_class(problem, params):
    """'constrained' for any problem with zones, else the class of its terrain source ('other' when unknown)."""
    return "constrained" if zones_of(params) else SOURCE_CLASS.get(problem, "other")


def vehicle_model(params):
    """The vehicle model of a problem: problem_params' vehicle.model, 'seed' when absent."""
    vehicle = params.get("vehicle")
    return str(vehicle.get("model", "seed")) if isinstance(vehicle, dict) else "seed"


def terrain_key(problem, params, m):
    """The instance without its vehicle: what the vehicle models of one terrain (and zones) have in common."""
    rest = {k: v for k, v in params.items() if k not in ("n", "vehicle")}
    return f"{problem}|{json.dumps(rest, sort_keys=True)}|m={m}"


def model_order(models):
    """The library's models in their order, then any other one alphabetically."""
    return [m for m in MODELS if m in models] + sorted(set(models) - set(MODELS))


RECIPE = ("problem", "problem_params", "m")      # the columns that say which problem a row's terrain is


def per_recipe(runs, make, columns=RECIPE):
    """make(*row[columns]) for each row, called once per distinct combination (10^5 rows hold a few thousand),
    as an object array."""
    recipe = runs[list(columns)].astype(object)
    number = recipe.groupby(list(recipe.columns), dropna=False, sort=False).ngroup().to_numpy()
    distinct = recipe.drop_duplicates().itertuples(index=False)        # in the order ngroup numbers them
    values = np.empty(number.max() + 1 if len(number) else 0, dtype=object)
    values[:] = [make(*row) for row in distinct]
    return values[number]


def describe(runs):
    """Add the columns problem_class, vehicle_model, terrain and has_zones to normalized runs (in place)."""
    def columns(problem, params_json, m):
        params = params_of(params_json)
        return (problem_class(problem, params), vehicle_model(params), terrain_key(problem, params, m),
                bool(zones_of(params)))
    described = per_recipe(runs, columns)
    for i, name in enumerate(("problem_class", "vehicle_model", "terrain", "has_zones")):
        runs[name] = [row[i] for row in described]
    runs["has_zones"] = runs["has_zones"].astype(bool)
    return runs
