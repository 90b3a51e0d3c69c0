"""Read and validate a grid config (TOML) into a `Config`; every error names its key."""
import difflib
import hashlib
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from roverbench import problems as problems_lib
from roverbench.bench.execution import memory
from roverbench.bench.grid.formulations import DEFAULT as DEFAULT_FORMULATION
from roverbench.bench.grid.formulations import FORMULATIONS
from roverbench.bench.grid.gradients import GRADIENTS

TOP_KEYS = {"name", "description", "n", "m", "solvers", "repetitions", "gradient", "formulation", "budget",
            "timeout", "memory", "workers", "problems", "iterates", "reference"}
ITERATE_KEYS = {"solver", "n", "terrain_seed", "seed"}
POSE_KEYS = ("vehicle", "start_y", "goal_y", "zones")   # [[problems]] keys passed to problems.make beside the source's


class ConfigError(ValueError):
    """A grid config that cannot be run; the message names the offending key."""


@dataclass(frozen=True)
class ProblemAxis:
    """One [[problems]] table: a source, its fixed params and its swept params (lists)."""
    source: str
    params: dict            # name -> list of values (length 1 for fixed params)
    n: tuple                # N values for this family
    where: str              # "problems[i]", for error messages


@dataclass(frozen=True)
class Config:
    """A validated grid declaration; `text` and `hash` identify it in the store."""
    name: str
    text: str
    hash: str
    problems: tuple
    solvers: tuple
    m: tuple                # path samples M, one grid axis
    repetitions: int
    gradients: tuple
    budgets: tuple          # Budget rules, one grid axis
    timeout: float
    workers: int
    memory: int | None = None   # bytes a cell may allocate; None: each worker machine's default share
    reference: bool = True  # compute t_ref (continuous reference) for every problem
    iterates: dict | None = field(default=None)   # filter: key -> tuple of values; {} = every cell
    formulations: tuple = (DEFAULT_FORMULATION,)     # one grid axis: "waypoints", "free" (problems.free)


def load(path):
    """Parse and validate the config file at `path`; relative terrain paths in it are the file's own."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"config file not found: {path}")
    return parse(path.read_text(), default_name=path.stem, base=path.resolve().parent)


def unknown_key(key, known, what="unknown key"):
    """A ConfigError for an unknown key, with the closest known one when there is one."""
    close = difflib.get_close_matches(key.rsplit(".", 1)[-1], sorted(known), n=1)
    hint = f"did you mean '{close[0]}'? " if close else ""
    return ConfigError(f"config key '{key}': {what} ({hint}known: {', '.join(sorted(known))})")


def parse(text, default_name="config", base=None):
    """Parse and validate config `text`; raise ConfigError naming the first bad key. A terrain parameter named
    `path` that is relative is taken from `base` (the config file's directory; default: the current one) and
    stored absolute, so that a report finds the file from anywhere."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config is not valid TOML: {exc}") from None
    unknown = sorted(set(raw) - TOP_KEYS)
    if unknown:
        raise unknown_key(unknown[0], TOP_KEYS)
    name = raw.get("name", default_name)
    if not isinstance(name, str) or not name or "/" in name:
        raise ConfigError("config key 'name': must be a non-empty string without '/'")
    ns = _int_axis(raw.get("n"), "n", minimum=1) if "n" in raw else None
    return Config(
        name=name,
        text=text,
        hash=hashlib.sha256(text.encode()).hexdigest()[:16],
        problems=_problems(raw.get("problems"), ns, Path(base) if base is not None else Path.cwd()),
        solvers=_solvers(raw.get("solvers")),
        m=_int_axis(raw.get("m", 1000), "m", minimum=2),
        repetitions=_int(raw.get("repetitions", 1), "repetitions", minimum=1),
        gradients=_gradients(raw.get("gradient", "exact")),
        budgets=_budgets(raw.get("budget", DEFAULT_BUDGET)),
        timeout=_positive(raw.get("timeout", 60.0), "timeout"),
        memory=_memory(raw.get("memory")),
        workers=_int(raw.get("workers", 2), "workers", minimum=1),
        reference=_bool(raw.get("reference", True), "reference"),
        iterates=_iterates(raw.get("iterates")),
        formulations=_choices(raw.get("formulation", DEFAULT_FORMULATION), "formulation", FORMULATIONS),
    )


def _int(value, key, minimum):
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(f"config key '{key}': expected an integer >= {minimum}, got {value!r}")
    return value


def _bool(value, key):
    if not isinstance(value, bool):
        raise ConfigError(f"config key '{key}': expected true or false, got {value!r}")
    return value


def _positive(value, key):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise ConfigError(f"config key '{key}': expected a positive number, got {value!r}")
    return float(value)


def _memory(value):
    if value is None:
        return None
    try:
        return memory.parse(value)
    except ValueError as exc:
        raise ConfigError(f"config key 'memory': {exc}") from None


def _axis(value, key):
    """A scalar or a non-empty list, as a tuple of values."""
    values = value if isinstance(value, list) else [value]
    if not values:
        raise ConfigError(f"config key '{key}': empty axis (give at least one value)")
    return tuple(values)


def _int_axis(value, key, minimum):
    values = _axis(value, key)
    for i, v in enumerate(values):
        _int(v, f"{key}[{i}]" if isinstance(value, list) else key, minimum)
    if len(set(values)) != len(values):
        raise ConfigError(f"config key '{key}': repeated value")
    return values


def _solvers(value):
    if value is None:
        raise ConfigError("config key 'solvers': missing (a list of solver names)")
    names = _axis(value, "solvers")
    for i, name in enumerate(names):
        if not isinstance(name, str) or not name.strip():
            raise ConfigError(f"config key 'solvers[{i}]': expected a solver name string, got {name!r}")
    return names


def _gradients(value):
    return _choices(value, "gradient", GRADIENTS)


def _choices(value, key, known):
    """An axis of distinct values out of `known`."""
    values = _axis(value, key)
    for v in values:
        if v not in known:
            raise ConfigError(f"config key '{key}': expected one of {', '.join(known)}, got {v!r}")
    if len(set(values)) != len(values):
        raise ConfigError(f"config key '{key}': repeated value")
    return values


@dataclass(frozen=True)
class Budget:
    """A grid's evaluation budget, the same rule for every solver: a total, K per waypoint, or "paper"
    (each plugin's Table 1 budget: 500 N, SA 3000 N)."""
    total: int | None = None
    per_n: int | None = None

    def evals(self, plugin, n):
        """The function-evaluation budget of plugin on an n-waypoint problem."""
        if self.total is not None:
            return self.total
        return plugin.default_budget(n) if self.per_n is None else self.per_n * n


DEFAULT_BUDGET = "3000*N"   # equal for every solver: the most the paper gives any scheme


def parse_budget(v):
    """A Budget from 1000 (total), "1000*N" (per waypoint) or "paper"; ConfigError otherwise."""
    if v == "paper":
        return Budget()
    if isinstance(v, int) and not isinstance(v, bool) and v >= 1:
        return Budget(total=v)
    if isinstance(v, str) and v.replace(" ", "").upper().endswith("*N"):
        k = v.replace(" ", "")[:-2]
        if k.isdigit() and int(k) >= 1:
            return Budget(per_n=int(k))
    raise ConfigError(f"config key 'budget': expected an integer >= 1, \"K*N\" (e.g. \"3000*N\") or \"paper\", "
                      f"got {v!r}")


def _budgets(value):
    budgets = tuple(parse_budget(v) for v in _axis(value, "budget"))
    if len(set(budgets)) != len(budgets):
        raise ConfigError("config key 'budget': repeated value")
    return budgets


def _problems(value, ns, base):
    """The [[problems]] tables; params are checked against problems.sources(), relative paths taken from base."""
    if value is None:
        raise ConfigError("config key 'problems': missing (at least one [[problems]] table)")
    if not isinstance(value, list) or not value or not all(isinstance(t, dict) for t in value):
        raise ConfigError("config key 'problems': expected one or more [[problems]] tables")
    sources = problems_lib.sources()
    axes = []
    for i, table in enumerate(value):
        where = f"problems[{i}]"
        source = table.get("source")
        if source not in sources:
            raise ConfigError(f"config key '{where}.source': unknown problem source {source!r} "
                              f"(known: {', '.join(sorted(sources))})")
        defaults = sources[source].params
        params = {}
        for key, v in table.items():
            if key in ("source", "n"):
                continue
            if key == "vehicle":
                params[key] = _vehicle_axis(v, f"{where}.vehicle")
                continue
            if key == "zones":
                params[key] = _zones_axis(v, f"{where}.zones")
                continue
            if key in POSE_KEYS:
                params[key] = _axis(v, f"{where}.{key}")
                continue
            if key not in defaults:
                raise unknown_key(f"{where}.{key}", defaults, f"unknown parameter of source '{source}'")
            params[key] = _param_axis(v, defaults[key], f"{where}.{key}")
            if key == "path":
                params[key] = tuple(str(base / p) if isinstance(p, str) else p for p in params[key])
        if "n" in table:
            n = _int_axis(table["n"], f"{where}.n", minimum=1)
        elif ns is not None:
            n = ns
        else:
            raise ConfigError(f"config key 'n': missing (give n at the top level or in {where})")
        axes.append(ProblemAxis(source=source, params=params, n=n, where=where))
    return tuple(axes)


def _vehicle_axis(value, key):
    """One [problems.vehicle] table (fixed) or a list of them (swept); each checked by problems.make_vehicle."""
    tables = value if isinstance(value, list) else [value]
    if not tables or not all(isinstance(t, dict) for t in tables):
        raise ConfigError(f"config key '{key}': expected a table of vehicle parameters or a list of tables")
    for table in tables:
        try:
            problems_lib.make_vehicle(table)
        except ValueError as exc:
            raise ConfigError(f"config key '{key}': {exc}") from None
    return tuple(tables)


PLACE_KEYS = {"count", "radius", "seed", "on"}


def _zones_axis(value, key):
    """One zone set or a list of sets (swept). A set is a list of {circle = [...]} / {polygon = [...]} tables,
    or {place = {count, radius, seed, on = "straight" | "optimum"}}: seeded circles placed per problem."""
    def is_set(v):
        return isinstance(v, list) or (isinstance(v, dict) and "place" in v)
    sets = value if isinstance(value, list) and value and all(is_set(v) for v in value) else [value]
    for zones in sets:
        if isinstance(zones, dict) and "place" in zones:
            place = zones["place"]
            if set(zones) != {"place"} or not isinstance(place, dict) or not set(place) <= PLACE_KEYS:
                raise ConfigError(f"config key '{key}': place takes a table of {', '.join(sorted(PLACE_KEYS))}")
            continue
        try:
            problems_lib.parse_zones(zones)
        except ValueError as exc:
            raise ConfigError(f"config key '{key}': {exc}") from None
    return tuple(sets)


def _param_axis(value, default, key):
    """A swept param is a list; for a list-valued param a sweep is a list of lists."""
    list_valued = isinstance(default, (list, tuple))
    if isinstance(value, dict):
        raise ConfigError(f"config key '{key}': expected a value or a list of values, got a table")
    if list_valued and not (isinstance(value, list) and value and all(isinstance(v, list) for v in value)):
        return (value,)
    return _axis(value, key)


def _iterates(value):
    if value is None:
        return None
    if not isinstance(value, dict):
        raise ConfigError("config key 'iterates': expected a table, e.g. [iterates] solver = \"quasi-newton\"")
    unknown = sorted(set(value) - ITERATE_KEYS)
    if unknown:
        raise unknown_key(f"iterates.{unknown[0]}", ITERATE_KEYS)
    return {key: _axis(v, f"iterates.{key}") for key, v in value.items()}
