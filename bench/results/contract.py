"""The store contract: its tables and their columns, the statuses a cell may have, the feasibility tolerances,
and the one reader of committed parts. The writer (results/store.py) and every reader (compare, reference
--check, reports) import it, so a column or a status is defined once."""
import json
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from roverbench.problems.zones.shapes import FEASIBLE_VIOLATION

TABLES = ("runs", "traces", "iterates")
SCHEMA_VERSION = 1      # the store layout: meta.json's "schema" (absent in stores older than the field: this one)
_STR, _F, _I, _B = pa.string(), pa.float64(), pa.int64(), pa.bool_()
SCHEMAS = {
    "runs": pa.schema([
        ("key", _STR), ("config_hash", _STR), ("problem", _STR), ("problem_key", _STR),
        ("problem_params", _STR), ("terrain_seed", _I), ("n", _I), ("m", _I), ("solver", _STR),
        ("solver_family", _STR), ("solver_params", _STR), ("solver_version", _STR), ("solver_source", _STR),
        ("stochastic", _B),
        ("seed", _I), ("gradient", _STR), ("formulation", _STR), ("budget", _I), ("status", _STR), ("message", _STR),
        ("traceback", _STR),
        ("plugin_success", _B),
        ("mission_time", _F), ("straight_time", _F), ("straight_feasible", _B), ("first_feasible", _F),
        ("improvement", _F), ("improvement_pct", _F),
        ("wall_time", _F), ("cpu_time", _F), ("objective_time", _F), ("nfev", _I), ("ngev", _I), ("nit", _I),
        ("ncev", _I), ("ncgev", _I), ("charged", _F), ("charge_gradient", _F), ("charge_constraint", _F),
        ("charge_jacobian", _F), ("constraint_mode", _STR), ("min_speed", _F), ("stalled", _B),
        ("bound_violation", _F), ("max_violation", _F), ("max_slope_deg", _F), ("feasible", _B), ("y", pa.list_(_F)),
        ("t_ref", _F), ("t_ref_lower", _F), ("gap", _F), ("best_known_n", _F), ("best_known_by", _STR),
        ("gap_best", _F), ("reference_seeded", _F),
        ("uses_reference", _B),
        ("reference_time", _F), ("calibration", _F), ("reference_violated", _B),
        ("started_at", pa.timestamp("us", tz="UTC"))]),
    "traces": pa.schema([("key", _STR), ("problem_key", _STR), ("n", _I), ("solver", _STR), ("seed", _I),
                         ("nfev", _I), ("ngev", _I), ("charged", _F), ("wall_time", _F),
                         ("best_mission_time", _F)]),
    "iterates": pa.schema([("key", _STR), ("solver", _STR), ("iteration", _I), ("y", pa.list_(_F)),
                           ("mission_time", _F)]),
}

# A cell's status, judged by the harness (bench/cell/status.py says when each applies).
STATUSES = ("converged", "limit", "budget", "infeasible", "error", "timeout")
COMPLETED = ("converged", "limit", "budget", "infeasible")   # ran to an end: its counts and times mean something
FAILED = ("infeasible", "error", "timeout")          # no usable answer
LEGACY_STATUSES = {"ok": "converged", "failed": "budget"}   # what stores written before the harness judged held

BOUND_TOL = 1e-9                    # m of bound violation still on the map
ZONE_TOL = FEASIBLE_VIOLATION       # m of keep-out intrusion still feasible (the problem library's rule)


class StoreError(ValueError):
    """A results directory that cannot be used: missing, not a store, malformed, or in use by another run."""


def read_meta(root):
    """The store's meta.json as a dict ({} when it has none); StoreError when it is not JSON."""
    path = Path(root) / "meta.json"
    if not path.exists():
        return {}
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise StoreError(f"{path} is not valid JSON: {exc}") from None


def committed_parts(root, table):
    """The committed part files of a table, oldest first: temporary files (a leading '.') are not parts."""
    directory = Path(root) / table
    return sorted(p for p in directory.glob("*.parquet") if not p.name.startswith((".", "_")))


def read_table(root, table, columns=None, conform=True):
    """One table of the store at `root` as a pyarrow Table of its committed parts (None when it has none,
    unless conform). With conform, the contract's columns (or `columns` of them) in order, those a part
    predates as nulls; without, the columns the parts hold (a reader of older stores says what is missing)."""
    parts = committed_parts(root, table)
    schema = SCHEMAS[table]
    if not parts:
        if not conform:
            return None
        # from_batches: an empty table without pyarrow's first-table import of pandas (0.3 s)
        return pa.Table.from_batches([], schema if columns is None else pa.schema([schema.field(c) for c in columns]))
    try:
        tables = [_typed(read_part(p, columns), schema, p) for p in parts]
        merged = pa.concat_tables(tables, promote_options="permissive")
    except (OSError, pa.ArrowInvalid, pa.ArrowTypeError) as exc:
        raise StoreError(f"{root}: {table} table unreadable: {' '.join(str(exc).split())}") from None
    return conformed(merged, schema, columns) if conform else merged


def read_part(path, columns=None, read_dictionary=None):
    """One part file as a pyarrow Table of `columns` (those it has; all by default): pyarrow's file reader, not
    pq.read_table's dataset layer, whose first use imports pandas (0.7 s that a rerun or a repair need not pay)."""
    with pq.ParquetFile(path, read_dictionary=read_dictionary) as part:
        names = part.schema_arrow.names
        return part.read(columns=None if columns is None else [c for c in columns if c in names])


def _typed(part, schema, path):
    """A part's columns in the contract's types (a part written by another tool may hold int64 for float64,
    or large_string for string); a column that cannot be cast is an error naming it."""
    for i, name in enumerate(part.column_names):
        if name in schema.names and part.schema.field(name).type != schema.field(name).type:
            try:
                part = part.set_column(i, schema.field(name), part.column(i).cast(schema.field(name).type))
            except (pa.ArrowInvalid, pa.ArrowNotImplementedError) as exc:
                raise StoreError(f"{path}: column {name} is {part.schema.field(name).type}, not "
                                 f"{schema.field(name).type} ({' '.join(str(exc).split())})") from None
    return part


def conformed(table, schema, columns=None):
    """The table with the schema's columns (or `columns` of it) in order; a column written before it existed
    in the schema (an older part) comes back as nulls."""
    for name in columns or schema.names:
        if name not in table.column_names:
            field = schema.field(name)
            table = table.append_column(field, pa.nulls(len(table), field.type))
    return table.select(columns or schema.names)
