"""The per-cell memory limit: sizes such as "2GiB", the default share of a machine, and a cap on the address space.

A worker caps its own address space (RLIMIT_AS, Linux) at its size when a solve begins plus the limit, and
restores the previous limit after the solve, so an allocation past it fails inside the plugin as MemoryError.
"""
import contextlib
import os
import re
import resource
import threading

UNITS = {"B": 1, "KiB": 2**10, "MiB": 2**20, "GiB": 2**30, "TiB": 2**40,
         "KB": 10**3, "MB": 10**6, "GB": 10**9, "TB": 10**12}
_BY_UPPER = {unit.upper(): size for unit, size in UNITS.items()}
MINIMUM = 64 * 2**20        # below this a worker cannot even evaluate a problem
DEFAULT_SHARE = 0.8         # of the machine's memory, divided among its cores
_SIZE = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*([A-Za-z]+)\s*$")


def parse(value):
    """Bytes from "2GiB", "512 MiB", "1.5GB" or an integer count of bytes; ValueError otherwise."""
    if isinstance(value, int) and not isinstance(value, bool):
        nbytes = value
    else:
        match = _SIZE.match(value) if isinstance(value, str) else None
        if match is None or match[2].upper() not in _BY_UPPER:
            raise ValueError(f"expected a size such as \"2GiB\" (units {', '.join(UNITS)}), got {value!r}")
        nbytes = int(float(match[1]) * _BY_UPPER[match[2].upper()])
    if nbytes < MINIMUM:
        raise ValueError(f"expected at least 64 MiB, got {value!r}")
    return nbytes


def describe(nbytes):
    """A size for messages: "2 GiB", "9.4 GiB", "300 MiB" (the problem library's format)."""
    from roverbench.problems.memory import size

    return size(nbytes)


def default():
    """DEFAULT_SHARE of this machine's memory (or of its cgroup's limit, when lower) per core."""
    total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    try:
        text = open("/sys/fs/cgroup/memory.max").read().strip()
        total = min(total, int(text)) if text.isdigit() else total
    except OSError:
        pass
    return int(DEFAULT_SHARE * total / (os.cpu_count() or 1))


def resolve(limit):
    """The limit a worker applies: the config's bytes, or its own machine's default when there is none."""
    return default() if limit is None else limit


def address_space():
    """This process's address space in bytes (VmSize), None where /proc is missing."""
    try:
        with open("/proc/self/statm") as handle:
            return int(handle.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        return None


class _Cap:
    """RLIMIT_AS lowered while at least one block runs (threads of one worker share it), then restored."""

    def __init__(self):
        self._lock, self._active, self._saved = threading.Lock(), 0, None

    @contextlib.contextmanager
    def __call__(self, nbytes):
        with self._lock:
            if self._active == 0:
                self._lower(nbytes)
            self._active += 1
        try:
            yield
        finally:
            with self._lock:
                self._active -= 1
                if self._active == 0 and self._saved is not None:
                    resource.setrlimit(resource.RLIMIT_AS, self._saved)
                    self._saved = None

    def _lower(self, nbytes):
        size = address_space()
        if nbytes is None or size is None:
            return
        soft, hard = self._saved = resource.getrlimit(resource.RLIMIT_AS)
        cap = size + nbytes
        for bound in (soft, hard):
            if bound != resource.RLIM_INFINITY:
                cap = min(cap, bound)
        resource.setrlimit(resource.RLIMIT_AS, (cap, hard))


limit = _Cap()
