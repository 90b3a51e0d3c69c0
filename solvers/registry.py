"""Discovery of solver plugins and the variant-name syntax "name[:SELECTOR][[key=value,...]]"."""
import dataclasses
import difflib
import functools
import importlib
import importlib.metadata
import pkgutil
import re
import warnings

from roverbench.solvers.penalty import with_penalty
from roverbench.solvers.plugin import Plugin, SolverError

ENTRY_POINT_GROUP = "roverbench.solvers"
PRESET = "preset"       # the option naming one of a plugin's presets (Plugin.presets)
BUILTIN = "roverbench.solvers.builtin"     # the shipped plugins' package
_NAME = re.compile(r"^(?P<name>[^:\[\]\s]+)(?::(?P<selector>[^\[\]\s]+))?(?:\[(?P<options>[^\[\]]*)\])?$")


def _builtin_plugins():
    """Every PLUGINS list defined by a module of the builtin package; a module named with a leading underscore
    defines none (compiled helpers) and is not imported here."""
    package = importlib.import_module(BUILTIN)
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{BUILTIN}.{info.name}")
        for plugin in getattr(module, "PLUGINS", ()):
            yield plugin, f"built in ({module.__name__})"


def _entry_point_plugins():
    """Plugins declared by installed packages: an entry point loads a Plugin or a list of them.

    A broken entry point is skipped with a warning, so one bad package cannot disable every solver.
    """
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        dist = f"{ep.dist.name} {ep.dist.version}" if ep.dist is not None else "an unknown distribution"
        origin = f"{dist} (entry point {ep.name} = {ep.value})"
        try:
            loaded = ep.load()
            plugins = [loaded] if isinstance(loaded, Plugin) else list(loaded)
        except Exception as exc:  # any import-time failure of a third-party package
            warnings.warn(f"roverbench: skipped solver {origin}: {type(exc).__name__}: {exc}", stacklevel=2)
            continue
        for plugin in plugins:
            if not isinstance(plugin, Plugin):
                warnings.warn(f"roverbench: skipped solver {origin}: {plugin!r} is not a roverbench.Plugin",
                              stacklevel=2)
                continue
            yield plugin, origin


@functools.cache
def _discover():
    """(name -> Plugin, name -> where it comes from) for the built-ins and every installed entry point.

    A plugin whose name is malformed or already taken (case-insensitively) is skipped with a warning naming
    both origins, so one bad package cannot disable the other solvers."""
    found, origins = {}, {}
    for plugin, origin in [*_builtin_plugins(), *_entry_point_plugins()]:
        if not isinstance(plugin, Plugin):
            raise SolverError(f"{origin} provides {plugin!r}, not a roverbench.Plugin")
        if not _NAME.match(plugin.name) or ":" in plugin.name:
            warnings.warn(f"roverbench: skipped solver {plugin.name!r} from {origin}: a name may not contain "
                          f"':', '[', ']' or spaces", stacklevel=2)
            continue
        taken = next((name for name in found if name.lower() == plugin.name.lower()), None)
        if taken is not None:
            warnings.warn(f"roverbench: skipped solver {plugin.name!r} from {origin}: the name is taken by "
                          f"{taken!r} from {origins[taken]}", stacklevel=2)
            continue
        found[plugin.name], origins[plugin.name] = plugin, origin
    return found, origins


def available():
    """Name -> Plugin for the built-ins and every installed entry point (cached; see refresh)."""
    return dict(_discover()[0])


def origin(name):
    """Where a registered plugin comes from: "built in (module)" or its distribution's name and version."""
    return _discover()[1][name]


def refresh():
    """Forget the cached discovery (after installing a package that declares plugins)."""
    _discover.cache_clear()


def lookup(name):
    """The registered plugin of a name, case-insensitively; unknown names suggest the closest ones."""
    plugins = available()
    if name in plugins:
        return plugins[name]
    by_lower = {key.lower(): key for key in plugins}
    if name.lower() in by_lower:
        return plugins[by_lower[name.lower()]]
    close = difflib.get_close_matches(name.lower(), by_lower, n=3, cutoff=0.6)
    hint = f"; did you mean {' or '.join(repr(by_lower[c]) for c in close)}?" if close else \
        f"; known: {', '.join(sorted(plugins))}"
    raise SolverError(f"unknown solver {name!r}{hint}")


def _coerce(plugin, key, text):
    """Convert an option's text to the type of its default."""
    default = plugin.options[key]
    try:
        if isinstance(default, bool):
            lowered = text.lower()
            if lowered not in ("true", "false", "1", "0", "yes", "no"):
                raise ValueError(text)
            return lowered in ("true", "1", "yes")
        if isinstance(default, int):
            value = float(text)
            if value != int(value):
                raise ValueError(text)
            return int(value)
        if isinstance(default, float):
            return float(text)
    except (ValueError, OverflowError):
        raise SolverError(f"option {key}={text!r} of solver {plugin.name!r} "
                          f"must be a {type(default).__name__}") from None
    return text


def resolve(spec):
    """A name such as "sa[t0=50]" or "nlopt:LD_MMA[xtol_rel=1e-8]" (the name case-insensitive), or a Plugin
    object (registered or not, its default options) -> (plugin, full options dict)."""
    if isinstance(spec, Plugin):
        return _configure(spec, {})
    match = _NAME.match(spec.strip()) if isinstance(spec, str) else None
    if match is None:
        raise SolverError(f"bad solver name {spec!r}: expected name, name:SELECTOR or name[key=value,...]")
    plugin = lookup(match["name"])
    given = {}
    if match["selector"] is not None:
        if plugin.selector is None:
            raise SolverError(f"solver {plugin.name!r} takes no ':' selector")
        given[plugin.selector] = match["selector"]
    for item in filter(None, (part.strip() for part in (match["options"] or "").split(","))):
        key, sep, value = (s.strip() for s in item.partition("="))
        if not sep or key not in plugin.options:
            known = ", ".join(sorted(plugin.options)) or "none"
            raise SolverError(f"bad option {item!r} for solver {plugin.name!r}; options: {known}")
        given[key] = value
    return _configure(plugin, given)


def _configure(plugin, given):
    """Options (defaults, then a named preset's values, then the given texts), the specialized plugin, penalty
    mode when it has no constraint handling of its own."""
    options = dict(plugin.options)
    preset = given.get(PRESET, options.get(PRESET))
    if preset is not None:
        if preset not in _presets(plugin):
            raise SolverError(f"unknown preset {preset!r} of solver {plugin.name!r}; presets: "
                              f"{', '.join(_presets(plugin))}")
        options.update(_presets(plugin)[preset])
    options.update({key: _coerce(plugin, key, value) for key, value in given.items()})
    if plugin.specialize is not None:
        plugin = dataclasses.replace(plugin, **plugin.specialize(options))
    if not plugin.handles_constraints:      # keep-out constraints reach it as quadratic penalties
        plugin = dataclasses.replace(plugin, solve=with_penalty(plugin.solve, plugin.budget_driven))
    return plugin, options


def canonical_name(plugin, options):
    """The one name string for a plugin and its options: selector shown, then the options that differ from the
    defaults (or from the named preset's values) sorted."""
    name = plugin.name
    if plugin.selector is not None:
        name += f":{options[plugin.selector]}"
    reference = {**plugin.options, **_presets(plugin).get(options.get(PRESET), {})}
    extra = [f"{k}={options[k]}" for k in sorted(options)
             if k != plugin.selector and options[k] != reference[k]]
    return name + (f"[{','.join(extra)}]" if extra else "")


def _presets(plugin):
    """A plugin's named option sets, "default" among them when it has any."""
    return {"default": {}, **plugin.presets} if plugin.presets else {}
