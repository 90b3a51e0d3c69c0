"""Expand a validated Config into cells (problem x N x solver x gradient x budget x seed), each with a content key."""
import contextlib
import functools
import gc
import hashlib
import itertools
import json
from dataclasses import dataclass
from typing import ClassVar

from roverbench import problems as problems_lib
from roverbench import solvers as solvers_lib
from roverbench.bench.cell.charges import CHARGES_VERSION
from roverbench.bench.cell.result import CellResult
from roverbench.bench.execution.fingerprint import module_hash
from roverbench.bench.grid import problem_keys
from roverbench.bench.grid.config import POSE_KEYS, ConfigError
from roverbench.bench.grid.formulations import DEFAULT as DEFAULT_FORMULATION
from roverbench.bench.grid.problem_keys import ProblemsByKey
from roverbench.problems.zones.placement import place_circles, placement_version


@dataclass(unsafe_hash=True, slots=True)
class Cell:
    """One unit of work; everything a worker needs, and everything a row records about its inputs. Never changed
    once made (not frozen: a frozen init's per-field setattr took 0.2 s of planning 10^5 cells)."""
    kind: ClassVar[str] = "cell"
    alone: ClassVar[bool] = False
    apart: ClassVar[bool] = False
    result_type: ClassVar[type] = CellResult
    key: str
    recipe: tuple           # (source, params JSON, m): rebuilds the problem's terrain in a worker
    n: int
    problem_key: str
    source: str
    problem_params: str     # JSON of the source params
    terrain_seed: int | None
    m: int
    solver: str             # the name as the config spells it (what solve_one resolves)
    solver_name: str        # canonical: plugin name plus non-default options
    solver_family: str
    solver_params: str      # JSON of the full option dict
    solver_version: str
    stochastic: bool
    seed: int
    gradient: str
    budget: int             # function-evaluation budget (the config's rule, the same for every solver)
    record_iterates: bool
    cost: float             # relative cost estimate, for scheduling and the ETA
    kernels: str = ""       # the kernels its problem calls: vehicle model, "+constraints" when it has some
    solver_source: str = ""     # hash of the plugin's module source: a change without a version bump is seen
    formulation: str = DEFAULT_FORMULATION      # "waypoints" or "free" (problems.free)

    @property
    def warm_up_as(self):
        """A worker warms up each (solver, gradient, kernels) once before its first such cell: a solver's code
        path differs with the kernels (the compiled sa covers no constraints), so each is compiled then."""
        return self.solver, self.gradient, self.kernels, self.formulation


@dataclass(frozen=True)
class Grid:
    """The expanded grid: its cells, and its problems by problem key (built on first access, for references)."""
    cells: tuple
    problems: ProblemsByKey


def expand(config):
    """Key every problem (building those the problem-key cache does not know, so bad values fail here) and
    resolve every solver, then list the cells."""
    planned, built = _problems(config)
    plugins = _solvers(config)
    with _no_cycle_collection():
        cells = _cells(config, planned, plugins)
    return Grid(cells=tuple(cells), problems=ProblemsByKey([p for _, p in planned], built))


@contextlib.contextmanager
def _no_cycle_collection():
    """Python's cycle collector off: 10^5 new cells hold no cycles, and its passes over them took 0.2-0.4 s."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _cells(config, planned, plugins):
    """The cells of every (problem, solver) pair: each combination of formulation, gradient, budget and seed."""
    selected = _iterate_filter(config, plugins)
    cells, seen, sources, templates = [], {}, {}, {}
    fixed = [{"solver": label, "solver_name": solvers_lib.canonical_name(plugin, options),
              "solver_family": plugin.family, "solver_params": json.dumps(options, sort_keys=True, default=str),
              "solver_version": str(plugin.version), "stochastic": bool(plugin.stochastic),
              "solver_source": module_hash(plugin.solve, sources)} for label, plugin, options in plugins]
    axes = [list(itertools.product(
        [f for f in config.formulations if plugin.formulation in (DEFAULT_FORMULATION, f)], config.gradients,
        config.budgets, range(config.repetitions) if plugin.stochastic else [0])) for _, plugin, _ in plugins]
    for where, problem in planned:
        terrain_seed = problem.source_params.get("seed")
        posed = {"recipe": problem.recipe, "n": problem.n, "problem_key": problem.key, "source": problem.source,
                 "problem_params": problem.recipe[1], "terrain_seed": terrain_seed, "m": problem.recipe[2],
                 "kernels": problem.kernels}
        for (label, plugin, options), solver, combos in zip(plugins, fixed, axes):
            for formulation, gradient, budget, seed in combos:
                budget = budget.evals(plugin, problem.n)
                template = templates.get((label, gradient, problem.placement, formulation))
                if template is None:
                    template = templates[label, gradient, problem.placement, formulation] = KeyTemplate(
                        plugin, options, gradient, problem.placement, formulation)
                key = template.key(problem.key, seed, budget)
                if key in seen:
                    raise ConfigError(f"config key '{where}': problem {problem.key} (n={problem.n}) with solver "
                                      f"'{label}' duplicates a cell of {seen[key]}")
                seen[key] = where
                cells.append(Cell(
                    key=key, seed=seed, gradient=gradient, budget=budget, formulation=formulation,
                    record_iterates=selected(label, solver["solver_name"], problem.n, terrain_seed, seed),
                    cost=_cost(problem.n, plugin, gradient, budget), **posed, **solver))
    return cells


def _key_fields(problem_key, plugin, options, seed, budget, gradient, placement, formulation):
    """Everything that determines a cell's result, the fields its key hashes as JSON (the plugin version stands for
    its code, the charges version for the unit its budget is counted in, `placement` for the method that placed
    its zones, if any, and the formulation when it is not the waypoints')."""
    fields = {"problem": problem_key, "solver": plugin.name, "options": options, "version": str(plugin.version),
              "seed": seed, "budget": budget, "gradient": gradient, "charges": CHARGES_VERSION}
    if placement is not None:       # only then: other cells keep their keys
        fields["placement"] = placement
    if formulation != DEFAULT_FORMULATION:      # likewise
        fields["formulation"] = formulation
    return fields


def _key_json(fields):
    return json.dumps(fields, sort_keys=True, default=str)


class KeyTemplate:
    """Content keys for the cells of one solver, gradient, placement and formulation: the first 20 hex digits of
    the sha256 of _key_fields' JSON (sorted keys), with what the cells share encoded once (10^5 cells: 1 s of
    json.dumps)."""

    VARYING = ("problem", "seed", "budget")

    def __init__(self, plugin, options, gradient, placement=None, formulation=DEFAULT_FORMULATION):
        fields = _key_fields(None, plugin, options, None, None, gradient, placement, formulation)
        pieces = (f"{json.dumps(name)}: " + ("{%s}" % name if name in self.VARYING else _braces(_key_json(value)))
                  for name, value in sorted(fields.items()))
        self._text = "{{" + ", ".join(pieces) + "}}"       # a str.format template of the fields' JSON

    def key(self, problem_key, seed, budget):
        """The content key of this template's cell at problem_key, seed and budget."""
        blob = self._text.format(problem=_encoded(problem_key), seed=_encoded(seed), budget=_encoded(budget))
        return hashlib.sha256(blob.encode()).hexdigest()[:20]


def _braces(text):
    return text.replace("{", "{{").replace("}", "}}")


@functools.lru_cache(maxsize=None, typed=True)      # problem keys, seeds and budgets repeat
def _encoded(value):
    """One varying field's JSON as _key_json writes it: a string or an integer by json's default encoder (the same
    text; _key_json's options build an encoder per call, 8 us for each of 10^4 problem keys)."""
    return json.dumps(value) if type(value) in (str, int) else _key_json(value)


def _make(source, n, m, params):
    """problems.make, with zones = {place = {...}} placed on the built problem (seeded, concrete)."""
    zones = params.get("zones")
    if not (isinstance(zones, dict) and "place" in zones):
        return problems_lib.make(source, n=n, m=m, **params)
    base = problems_lib.make(source, n=n, m=m, **{k: v for k, v in params.items() if k != "zones"})
    return base.with_zones(place_circles(base, **zones["place"]))


def _problems(config):
    """(Every (where, Planned) of the grid, {key: Problem} of those built here): one terrain per param set and
    M, built only when the problem-key cache does not know its combination."""
    planned, built, cache = [], {}, problem_keys.KeyCache()
    for axis, m in itertools.product(config.problems, config.m):
        names = list(axis.params)
        for combo in itertools.product(*(axis.params[k] for k in names)):
            params = dict(zip(names, combo))
            zones = params.get("zones")
            placed = placement_version(zones["place"]) if isinstance(zones, dict) and "place" in zones else None
            entry_key = problem_keys.entry_key(axis.source, params, m)
            entry = cache.lookup(entry_key, axis.n)
            if entry is None:
                label = f"{axis.where}" + (f" ({', '.join(f'{k}={v}' for k, v in params.items())})" if params else "")
                try:
                    entry = _key_by_building(axis, params, m, built)
                except (ValueError, TypeError) as exc:
                    raise ConfigError(f"config key '{label}': {exc}") from None
                cache.put(entry_key, **entry)
            if entry["zones"]:
                params = {**params, "zones": entry["zones"]}        # placed zones, as concrete shapes
            recipe = {**entry["source_params"], **{k: params[k] for k in POSE_KEYS if k in params}}
            recipe = (axis.source, json.dumps(recipe, sort_keys=True, default=str), m)
            for n in axis.n:
                planned.append((axis.where, problem_keys.Planned(entry["keys"][str(n)], n, axis.source,
                                                                 entry["source_params"], entry["kernels"], recipe,
                                                                 placed)))
    cache.save()
    return planned, built


def _key_by_building(axis, params, m, built):
    """Build the combination's problems (one terrain, re-posed per N) into `built`; the cache entry's fields."""
    base = _make(axis.source, axis.n[0], m, params)
    keys = {}
    for n in axis.n:
        problem = base if n == base.n else base.with_n(n)
        built[problem.key] = problem
        keys[str(n)] = problem.key
    return {"source_params": dict(base.source_params), "zones": base.zone_specs or None,
            "kernels": problem_keys.kernels_of(base), "keys": keys}


def _solvers(config):
    """(config label, plugin, options) per solver; unknown names or options fail naming the key."""
    resolved, seen = [], {}
    for i, label in enumerate(config.solvers):
        try:
            plugin, options = solvers_lib.resolve(label)
        except ValueError as exc:
            raise ConfigError(f"config key 'solvers[{i}]': {exc}") from None
        if plugin.formulation not in (DEFAULT_FORMULATION, *config.formulations):
            raise ConfigError(f"config key 'solvers[{i}]': '{label}' answers formulation = \"{plugin.formulation}\" "
                              f"only, which the grid does not pose (formulation = {list(config.formulations)})")
        name = solvers_lib.canonical_name(plugin, options)
        if name in seen:
            raise ConfigError(f"config key 'solvers[{i}]': '{label}' is the same solver as solvers[{seen[name]}]")
        seen[name] = i
        resolved.append((label, plugin, options))
    return resolved


def _iterate_filter(config, plugins):
    """A predicate choosing the cells whose iterates are recorded ([iterates] table)."""
    spec = config.iterates
    if spec is None:
        return lambda *cell: False
    if "solver" in spec:
        known = {label for label, _, _ in plugins} | {solvers_lib.canonical_name(p, o) for _, p, o in plugins}
        for v in spec["solver"]:
            if v not in known:
                raise ConfigError(f"config key 'iterates.solver': {v!r} is not one of the grid's solvers")

    def selected(label, name, n, terrain_seed, seed):
        values = {"solver": (label, name), "n": (n,),
                  "terrain_seed": (terrain_seed,), "seed": (seed,)}
        return all(any(v in spec[key] for v in values[key]) for key in spec)
    return selected


def _cost(n, plugin, gradient, budget):
    """Rough solve time [s] on one core here, for longest-first scheduling and the ETA: gradient
    solvers ~2 ms x N, stochastic ones spend their budget (~45x), forward differences cost N+1 per gradient."""
    cost = 0.002 * n * (45.0 if plugin.stochastic else 1.0)
    if gradient == "fd" and plugin.uses_gradient:
        cost *= n + 1
    return min(cost, budget * 2e-5)
