"""The results store: parquet parts under DIR/{runs,traces,iterates} plus DIR/meta.json, written atomically.

A batch is one part name written to traces/ and iterates/ first and to runs/ last: a runs part commits
its batch, and on open the rows of traces/iterates parts whose key is not in the same-named runs part
are dropped (left by a kill between the writes, or by a removal). Temporary files start with '.', which
pyarrow's dataset reader skips, so `pd.read_parquet(DIR / "runs")` always sees committed parts only.
A cell that runs again keeps its old rows until its new row commits; the old rows of all such cells go in one
pass over the store, at the next read or at close (a kill before that leaves both rows: open() keeps the newest).
A clean close lists the parts it leaves in DIR/.intact.json (with the notes readers left, such as the inputs of
the last annotation); open() deletes it, and skips reading every traces and iterates row when the parts are still
the ones listed: a kill, a failed write or a hand-edited part leaves no list, or one that no longer matches.
"""
import fcntl
import json
import os
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from roverbench.bench.results.contract import (
    SCHEMAS,
    TABLES,
    StoreError,
    committed_parts,
    conformed,
    read_meta,
    read_part,
    read_table,
)

INTACT = ".intact.json"     # at the root, beside meta.json: no table's reader sees it


def _mutation(method):
    """A method that changes parts: the store is not intact while one runs, and an exception out of one leaves it
    so for good (a close lists nothing: the next open() repairs)."""
    def changing(self, *args, **kwargs):
        self._changing += 1
        result = method(self, *args, **kwargs)
        self._changing -= 1
        return result
    changing.__name__, changing.__doc__ = method.__name__, method.__doc__
    return changing


class Store:
    """One results directory; open() locks it for this process and repairs interrupted writes."""

    def __init__(self, root):
        self.root = Path(root)
        self._lock = None
        self._counter = 0
        self._superseded = set()        # cells that run again, not yet committed
        self._replaced = {}             # rerun cell key -> the part holding its new row (older rows still on disk)
        self._changing = 0              # part changes begun and not completed (left above 0 by an exception)
        self.notes = {}                 # facts about the rows as they are (kept by a clean close, voided by a change)

    def open(self):
        """Create or reuse the store; refuse a non-empty directory that is not a store."""
        if self.root.exists() and not self.root.is_dir():
            raise StoreError(f"results path {self.root} exists and is not a directory")
        if self.root.is_dir() and any(self.root.iterdir()) and not (self.root / "runs").is_dir():
            raise StoreError(f"results directory {self.root} is not empty and is not a roverbench store")
        for table in TABLES:
            (self.root / table).mkdir(parents=True, exist_ok=True)
        self._lock = os.open(self.root, os.O_RDONLY)      # flock on the directory itself: no lock file
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(self._lock)
            self._lock = None
            raise StoreError(f"results directory {self.root} is in use by another run") from None
        listed = _read_intact(self.root / INTACT)
        (self.root / INTACT).unlink(missing_ok=True)       # from here the parts may change
        intact = listed is not None and listed["parts"] == self._listing()
        self.notes = dict(listed["notes"]) if intact else {}
        self._repair(committed=not intact)
        return self

    def close(self):
        """Drop the rows of rerun cells that newer rows replace, list the parts left (when every change
        completed), then release the store."""
        if self._lock is None:
            return
        self._settle()
        if not self._changing:
            tmp = self.root / f".{INTACT}.tmp"
            tmp.write_text(json.dumps({"parts": self._listing(), "notes": self.notes}))
            os.replace(tmp, self.root / INTACT)
        os.close(self._lock)
        self._lock = None

    def _listing(self):
        """Every committed part as [table/name, size, mtime_ns]: what an intact close leaves."""
        return [[f"{table}/{p.name}", (st := p.stat()).st_size, st.st_mtime_ns]
                for table in TABLES for p in self.parts(table)]

    def parts(self, table):
        """Committed part files of a table, oldest first."""
        return committed_parts(self.root, table)

    def read(self, table_name, columns=None):
        """One table as a pyarrow Table in the contract's columns (empty when there are no parts); columns a
        part predates read as nulls."""
        self._settle()
        return read_table(self.root, table_name, columns)

    def keys(self, table="runs"):
        """The set of cell keys present in a table."""
        return set(self.read(table, columns=["key"]).column("key").to_pylist())

    @_mutation
    def write(self, runs, traces=(), iterates=()):
        """Commit one batch of rows (lists of dicts) as a new part; runs last."""
        if not runs:
            return
        self.notes = {}
        name = self._new_part()
        for table, rows in (("traces", traces), ("iterates", iterates), ("runs", runs)):
            if rows or table == "runs":
                _write_atomic(self.root / table / name, pa.Table.from_pylist(list(rows), schema=SCHEMAS[table]))
        rerun = {row["key"] for row in runs} & (self._superseded | self._replaced.keys())   # the newest row wins
        self._superseded -= rerun
        self._replaced.update(dict.fromkeys(rerun, name))

    @_mutation
    def compact(self):
        """Rewrite the store as one part per table (a read opens one file instead of one per batch); True when
        it did. Kill-safe: the merged part is committed like a batch (traces and iterates first, runs last)
        before the old parts go (runs first), so a kill at any moment leaves the old parts, or the merged one
        beside old rows that open() resolves to the newest (the merged) ones."""
        self._settle()
        old = {table: self.parts(table) for table in TABLES}
        if len(old["runs"]) <= 1:
            return False
        merged = {table: self.read(table) for table in TABLES}
        name = self._new_part()
        for table in ("traces", "iterates", "runs"):
            if merged[table].num_rows or table == "runs":
                _write_atomic(self.root / table / name, merged[table])
        for table in TABLES:
            for part in old[table]:
                part.unlink()
        return True

    def _new_part(self):
        """A part name later than every earlier one of this store (its time, pid and a counter)."""
        self._counter += 1
        return f"part-{time.time_ns():020d}-{os.getpid()}-{self._counter:05d}.parquet"

    def supersede(self, keys):
        """These cells run again: each one's old rows stay until its new row is committed, and go with the
        others' in one pass at the next read or close (so an interrupted rerun loses nothing it has not
        replaced, and a kill before the pass leaves rows open() resolves to the newest)."""
        self._superseded = set(keys)

    def remove(self, keys):
        """Drop every row of the given cell keys."""
        keys = set(keys)
        if keys:
            self._drop(lambda name: keys)

    @_mutation
    def rewrite_runs(self, update):
        """Replace each runs part by update(pyarrow Table), unless it returns None (atomic per part); the notes
        go (the caller that knows what changed notes it again)."""
        self._settle()
        self.notes = {}
        for part in self.parts("runs"):
            new = update(conformed(read_part(part), SCHEMAS["runs"]))
            if new is not None:
                _write_atomic(part, new.cast(SCHEMAS["runs"]))

    def read_meta(self):
        return read_meta(self.root)

    def write_meta(self, meta):
        """Write meta.json atomically."""
        tmp = self.root / ".meta.json.tmp"
        tmp.write_text(json.dumps(meta, indent=2, default=str))
        os.replace(tmp, self.root / "meta.json")

    @_mutation
    def _repair(self, committed=True):
        """Drop temporary files, rows superseded by a newer part of the same cell (a rerun killed before it
        dropped the old row), and the traces/iterates rows no same-named runs part commits (read only with
        `committed` or after such a rerun: an intact store has none)."""
        for table in TABLES:
            for tmp in (self.root / table).glob(".*"):
                tmp.unlink()
        newer = set()
        for part in reversed(self.parts("runs")):
            keys = read_part(part, ["key"]).column("key").to_pylist()
            stale = newer.intersection(keys)
            if stale:       # their traces and iterates rows go with them, below
                self.notes, committed = {}, True
                self._filter_part(part, stale, keep=False)
            newer.update(keys)
        for table in ("traces", "iterates") if committed else ():
            for part in self.parts(table):
                runs_part = self.root / "runs" / part.name
                if not runs_part.exists():
                    part.unlink()
                    continue
                self._filter_part(part, read_part(runs_part, ["key"]).column("key"), keep=True)

    def _settle(self):
        """Drop the old rows of the rerun cells committed since the last pass: one pass over the store."""
        if self._replaced:
            replaced = self._replaced
            self._drop(lambda name: [key for key, part in replaced.items() if part != name])
            self._replaced = {}

    @_mutation
    def _drop(self, dropped):
        """Drop the rows whose key is in dropped(part name), runs first (a kill in between leaves only traces
        and iterates rows that open() drops)."""
        self.notes = {}
        for table in TABLES:
            for part in self.parts(table):
                self._filter_part(part, dropped(part.name), keep=False)

    def _filter_part(self, part, keys, keep):
        """Rewrite (or delete) a part to the rows whose key is among `keys` (keep) or not (not keep); reads only
        the keys unless some row goes and some stays (vectorized: a traces part holds millions of rows)."""
        values = keys if isinstance(keys, (pa.Array, pa.ChunkedArray)) else pa.array(list(keys), type=pa.string())
        mask = key_mask(part, values)
        mask = mask if keep else pc.invert(mask)
        if pc.all(mask).as_py() is not False:
            return
        if pc.any(mask).as_py():
            _write_atomic(part, read_part(part).filter(mask))
        else:
            part.unlink()


def key_codes(part):
    """A part's key column read dictionary-encoded as (distinct keys, each row's index into them): a traces part
    holds millions of rows of far fewer keys, and strings are read once per key."""
    column = read_part(part, ["key"], read_dictionary=["key"]).unify_dictionaries().column("key")
    if not column.num_chunks:
        return pa.array([], pa.string()), pa.array([], pa.int32())
    return column.chunk(0).dictionary, pa.concat_arrays([chunk.indices for chunk in column.chunks])


def key_mask(part, values):
    """Per row of a part: its key is among `values` (each distinct key tested once)."""
    keys, rows = key_codes(part)
    return pc.take(pc.is_in(keys, value_set=values), rows)


def closed_intact(root):
    """Whether the store at `root` was last closed intact (and not opened since)."""
    return (Path(root) / INTACT).is_file()


def _read_intact(path):
    """The parts and notes an intact close listed, or None (none listed, or unreadable)."""
    try:
        listed = json.loads(path.read_text())
        return {"parts": listed["parts"], "notes": dict(listed["notes"])}
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _write_atomic(path, table):
    tmp = path.with_name(f".{path.name}.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)
