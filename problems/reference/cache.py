"""Content-keyed JSON cache for references: in-process LRU plus atomic files on disk.

Directory: $ROVERBENCH_CACHE/reference, default ~/.cache/roverbench/reference.
"""
import json
import os
import tempfile
from collections import OrderedDict
from pathlib import Path

MEMORY_SIZE = 64
_memory = OrderedDict()


def cache_dir():
    """Where reference files live."""
    root = os.environ.get("ROVERBENCH_CACHE") or Path.home() / ".cache" / "roverbench"
    return Path(root) / "reference"


def load(key):
    """The cached record for key (a dict), or None; unreadable files count as missing."""
    if key in _memory:
        _memory.move_to_end(key)
        return _memory[key]
    try:
        record = json.loads((cache_dir() / f"{key}.json").read_text())
    except (OSError, ValueError):
        return None
    _remember(key, record)
    return record


def store(key, record):
    """Keep record (JSON-able dict) in memory and write it atomically to disk (best effort)."""
    _remember(key, record)
    folder = cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{key}.", suffix=".tmp", dir=folder)
    except OSError:
        return
    try:
        with os.fdopen(fd, "w") as handle:
            json.dump(record, handle)
        os.replace(tmp, folder / f"{key}.json")
    except OSError:
        Path(tmp).unlink(missing_ok=True)


def forget():
    """Drop the in-process entries (the disk files stay)."""
    _memory.clear()


def _remember(key, record):
    _memory[key] = record
    _memory.move_to_end(key)
    while len(_memory) > MEMORY_SIZE:
        _memory.popitem(last=False)
