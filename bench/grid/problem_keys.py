"""Problem keys cached by recipe, so that planning a grid whose terrains were keyed before builds none of them.

An entry is keyed by the terrain source, the [[problems]] parameters as the config gives them, M and a hash of
the code that could change the result (the problems package; numpy, scipy, numba and matplotlib versions): any
edit there keys afresh. It holds what the grid reads from a built problem: each N's problem key, the source's
full parameters, placed zones as concrete shapes, and the kernels it calls. Only the built-in sources are
cached: a file can change under the same path, and a plugin's or a session's source is not in the hash. One
JSON file, replaced atomically:
$ROVERBENCH_CACHE/problem-keys.json (default ~/.cache/roverbench).
"""
import functools
import hashlib
import json
import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from roverbench.bench.grid.recipe import rebuild

FORMAT = 1
UNCACHED_SOURCES = ("file", "geotiff")
LIBRARIES = ("numpy", "scipy", "numba", "matplotlib")


@dataclass(frozen=True)
class Planned:
    """What the grid needs of a problem without building it."""
    key: str
    n: int
    source: str
    source_params: dict     # the source's full parameters (defaults filled)
    kernels: str            # vehicle model, "+constraints" when it has some
    recipe: tuple           # (source, make() keywords as JSON, M): how a worker rebuilds it
    placement: str | None = None    # the version of the method that placed its zones (on the optimum), if any



class ProblemsByKey(Mapping):
    """The grid's problems by key, built from their recipes on first access (the ones planning built are kept)."""

    def __init__(self, planned, built):
        self._planned = {p.key: p for p in planned}
        self._built = dict(built)
        self._bases = {}

    def __getitem__(self, key):
        if key not in self._built:
            plan = self._planned[key]
            problem = rebuild(plan.recipe, plan.n, self._bases)
            if problem.key != key:
                raise RuntimeError(f"problem {key} rebuilt from its recipe has key {problem.key}: stale "
                                   f"problem-key cache? (delete {cache_path()})")
            self._built[key] = problem
        return self._built[key]

    def __iter__(self):
        return iter(self._planned)

    def __len__(self):
        return len(self._planned)


def kernels_of(problem):
    """The kernels a problem's cells call: its vehicle model, "+constraints" when it has some."""
    return problem.vehicle.MODEL + ("+constraints" if problem.n_constraints else "")


def cache_path():
    root = os.environ.get("ROVERBENCH_CACHE") or Path.home() / ".cache" / "roverbench"
    return Path(root) / "problem-keys.json"


def entry_key(source, params, m):
    """The cache key of one [[problems]] combination, or None for a source that is never cached."""
    if source in UNCACHED_SOURCES or not _built_in(source):
        return None
    blob = json.dumps({"format": FORMAT, "source": source, "params": params, "m": m, "code": _code()},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def _built_in(source):
    """Whether the source's builder is the problems package's own (its code is then in the hash)."""
    from roverbench.problems.terrain.sources import sources

    builder = sources().get(source)
    return builder is not None and getattr(builder.build, "__module__", "").startswith("roverbench.problems.")


@functools.cache
def _code():
    """Hash of the code a problem key depends on (taken once per process, like the worker fingerprint)."""
    from roverbench.bench.execution import fingerprint

    parts = [fingerprint.package_hash("roverbench.problems")]
    parts += [f"{lib}={version}" for lib, version in fingerprint.versions(LIBRARIES).items()]
    return hashlib.sha256("\0".join(parts).encode()).hexdigest()[:16]


class KeyCache:
    """The cache file's entries, read once; `save` writes them back when something was added."""

    def __init__(self, path=None):
        self.path = Path(path or cache_path())
        try:
            data = json.loads(self.path.read_text())
            self.entries = data["entries"] if data.get("format") == FORMAT else {}
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            self.entries = {}
        self.added = False

    def lookup(self, key, ns):
        """The entry (source_params, zones, kernels, keys by N) when it holds every N in ns, else None."""
        entry = self.entries.get(key) if key else None
        if entry is None or not all(str(n) in entry["keys"] for n in ns):
            return None
        return entry

    def put(self, key, source_params, zones, kernels, keys):
        """Record an entry (merged with the N values already there)."""
        if key is None:
            return
        entry = self.entries.setdefault(key, {"keys": {}})
        entry.update(source_params=source_params, zones=zones, kernels=kernels)
        entry["keys"].update(keys)
        self.added = True

    def save(self):
        """Replace the file atomically (best effort: a read-only cache costs only the rebuild next time)."""
        if not self.added:
            return
        temporary = None
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with tempfile.NamedTemporaryFile("w", dir=self.path.parent, delete=False, suffix=".tmp") as handle:
                temporary = handle.name
                json.dump({"format": FORMAT, "entries": self.entries}, handle, sort_keys=True, default=str)
            os.replace(temporary, self.path)
        except OSError:
            if temporary:
                Path(temporary).unlink(missing_ok=True)
