"""The environment a cell's result depends on, as a comparable fingerprint: the client's and every worker's.

roverbench's version and a hash of the sources a worker runs (the roverbench, problems and solvers packages,
and bench without its client-only modules), each plugin's name, version and the hash of the module its solve
comes from, and the numpy, scipy and numba versions. A worker whose fingerprint differs from the client's is
refused before any cell runs on it.
"""
import fnmatch
import functools
import hashlib
import importlib
import sys
from dataclasses import dataclass
from pathlib import Path

PACKAGES = ("roverbench", "roverbench.problems", "roverbench.solvers", "roverbench.bench")
CLIENT_ONLY = tuple("roverbench.bench/" + pattern for pattern in (   # never imported by a worker: editing
    "cli/*", "compare/*", "execution/cluster.py", "microbench/*", "progress.py", "results/annotate.py",  # them
    "results/meta.py", "results/store.py", "results/writer.py", "run.py", "tuning.py"))  # mid-run
LIBRARIES = ("numpy", "scipy", "numba")
SHOWN = 4                   # differences named in a message, the rest counted


def compute():
    """This process's fingerprint: a dict of plain values (equal fingerprints mean the same code)."""
    from roverbench import __version__, solvers

    hashes = {}
    plugins = {name: [str(plugin.version), module_hash(plugin.solve, hashes)]
               for name, plugin in sorted(solvers.available().items())}
    return {"roverbench": __version__, "roverbench source": source_hash(), **versions(), "plugins": plugins}


@functools.cache
def versions(libraries=LIBRARIES):
    """The installed versions of `libraries` (from their package metadata: the client need not import them)."""
    from importlib import metadata

    return {lib: metadata.version(lib) for lib in libraries}


def _digest(data):
    return hashlib.sha256(data).hexdigest()[:16]


def _hashed_files():
    """(package, its root, path, package-relative name) of the .py files a worker may run, in hashing order."""
    for package in PACKAGES:
        root = Path(importlib.import_module(package).__path__[0])
        for path in sorted(root.rglob("*.py")):
            name = f"{package}/{path.relative_to(root).as_posix()}"
            if "__pycache__" not in path.parts and not any(fnmatch.fnmatch(name, p) for p in CLIENT_ONLY):
                yield package, root, path, name


@functools.cache
def _sources():
    """(hash of the hashed files' names and contents, {path: digest of each}), as they were when this process
    first asked: right after its imports, so a process forked later (a local worker) reports the code it
    inherited, not a file edited since."""
    blob, digests = hashlib.sha256(), {}
    for _, _, path, name in _hashed_files():
        data = path.read_bytes()
        blob.update(f"{name}\0".encode())
        blob.update(data)
        digests[str(path)] = _digest(data)
    return blob.hexdigest()[:16], digests


def package_hash(package):
    """Hash of one hashed package's files (relative names and contents), from this process's snapshot."""
    digests = _sources()[1]
    blob = hashlib.sha256()
    for owner, _, path, name in _hashed_files():
        if owner == package:
            blob.update(f"{name}\0{digests.get(str(path)) or _digest(path.read_bytes())}\0".encode())
    return blob.hexdigest()[:16]


def source_hash():
    """Hash of the .py files a worker may run (package-relative paths and contents), taken once per process."""
    return _sources()[0]


def hashed_modules():
    """The module names of the hashed files: what the forkserver imports, so that no forked worker loads one
    of them from disk later (edited since, it would run code the source hash does not describe)."""
    names = []
    for package, root, path, _ in _hashed_files():
        parts = path.relative_to(root).with_suffix("").parts
        names.append(".".join((package, *parts[:-1])) if parts[-1] == "__init__" else ".".join((package, *parts)))
    return names


def module_hash(solve, cache=None):
    """Hash of the source file of the module defining a plugin's solve ("builtin" without a file): the
    snapshot of the hashed sources for the built-in plugins, the file as it is now for the others (imported
    by this process's discovery just before). Wrappers (partials, functools.wraps) are looked through."""
    cache = {} if cache is None else cache
    while isinstance(solve, functools.partial) or hasattr(solve, "__wrapped__"):
        solve = solve.func if isinstance(solve, functools.partial) else solve.__wrapped__
    name = getattr(solve, "__module__", None) or type(solve).__module__
    path = getattr(sys.modules.get(name), "__file__", None)
    if path is None:
        return "builtin"
    if path not in cache:
        cache[path] = _sources()[1].get(path) or _digest(Path(path).read_bytes())
    return cache[path]


def differences(client, worker, first=()):
    """What differs between two fingerprints, one phrase each: the plugins named in `first` (the grid's)
    first, then roverbench and the libraries, then the other plugins."""
    def versus(what, a, b):
        return f"{what}: {a} on the client, {b} on the worker"

    def plugin(name):
        mine, theirs = client["plugins"].get(name), worker.get("plugins", {}).get(name)
        if mine == theirs:
            return []
        if theirs is None:
            return [f"plugin {name} missing on the worker"]
        if mine is None:
            return [f"plugin {name} only on the worker"]
        if mine[0] != theirs[0]:
            return [versus(f"plugin {name} version", mine[0], theirs[0])]
        return [versus(f"plugin {name} module", mine[1], theirs[1])]

    names = sorted(set(client["plugins"]) | set(worker.get("plugins", {})))
    first = [n for n in first if n in names]
    found = [d for name in first for d in plugin(name)]
    found += [versus(key, client[key], worker.get(key, "nothing")) for key in client
              if key != "plugins" and client[key] != worker.get(key)]
    return found + [d for name in names if name not in first for d in plugin(name)]


@dataclass(frozen=True)
class Environment:
    """The client's fingerprint, and the grid's plugin names (named first when a worker differs)."""
    fingerprint: dict
    plugins: tuple = ()

    def mismatch(self, worker):
        """"" when the worker's fingerprint equals the client's, else one line naming what differs."""
        if worker == self.fingerprint:
            return ""
        found = differences(self.fingerprint, worker, self.plugins) or ["the fingerprints differ"]
        more = f"; and {len(found) - SHOWN} more" if len(found) > SHOWN else ""
        return "; ".join(found[:SHOWN]) + more
