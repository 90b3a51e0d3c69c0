"""Several stores as one set of rows: each store's cells of its last run's config (the others set aside), a cell held
by several stores kept once (two different results under one key are an error naming both), each row tagged with
its store and whether it was timed on another machine than the first store's; after normalization, the problems
whose keys differ between stores set apart as not comparable."""
from dataclasses import dataclass, field

import pandas as pd

from roverbench.bench.results import archive as archive_lib
from roverbench.reports.data import scope
from roverbench.reports.data.sources import ReportError


@dataclass
class Merged:
    """The rows of every store, and what was set aside or noted on the way."""
    runs: pd.DataFrame
    traces: pd.DataFrame | None
    iterates: pd.DataFrame | None
    others: pd.DataFrame                    # cells not in their store's last config (raw rows, tagged)
    stores: list                            # per store: name, path, meta, cells, cross_machine
    notes: list = field(default_factory=list)


def keyed(source, several):
    """The source's runs with a key per row (older stores have none: row numbers, prefixed by the store's name when
    the report reads several) and one row per key, the latest; notes what it dropped."""
    runs, notes = source.runs, []
    if "key" not in runs:
        prefix = f"{source.name}/" if several else ""
        runs = runs.assign(key=[f"{prefix}row{i}" for i in range(len(runs))])
    kept = archive_lib.latest(runs)
    if len(kept) < len(runs):
        where = f" of {source.name}" if several else ""
        notes.append(f"{len(runs) - len(kept)} repeated cell row(s){where} dropped (kept the latest per key)")
    return kept.reset_index(drop=True), notes


def in_config(source, runs, every_cell, several):
    """(current, others, notes): the source's rows split by the cell keys of its last run's config."""
    if not source.scoped:
        return runs, runs.iloc[:0], []
    keys, why = scope.config_keys(source.meta)
    current, others, unknown = scope.split(runs, keys)
    where = f"{source.name}: " if several else ""
    notes = []
    if why:
        notes.append(f"{where}the config of the last run (meta.json config_text) cannot be expanded here ({why}): "
                     "every stored cell is covered")
    if unknown:
        notes.append(f"{where}{unknown}: every stored cell is covered")
    if every_cell and len(others):
        notes.append(f"{where}every stored cell is covered (--all-cells), {len(others)} of them not in the config "
                     "of the last run")
        return runs, runs.iloc[:0], notes
    return current, others, notes


def one_copy(kept, name, runs):
    """The rows of `runs` whose key no earlier store holds; an error naming both stores when such a cell's values
    differ; the count of rows dropped."""
    for earlier, rows in kept:
        clash = archive_lib.differing(rows, runs)
        if clash:
            key, column, theirs, mine = clash
            raise ReportError(f"cell {key} differs between the stores {earlier} and {name}: {column} "
                              f"{archive_lib.shown(theirs)} vs {archive_lib.shown(mine)}")
    held = set().union(*(set(rows["key"]) for _, rows in kept)) if kept else set()
    fresh = ~runs["key"].isin(held)
    return runs[fresh], int((~fresh).sum())


def tables_of(sources, table, keys):
    """The sources' traces or iterates rows of their kept cells, concatenated (None when no store has any)."""
    frames = [getattr(s, table)[getattr(s, table)["key"].isin(k)] for s, k in zip(sources, keys)
              if getattr(s, table) is not None and "key" in getattr(s, table)]
    frames += [getattr(s, table) for s in sources if getattr(s, table) is not None and "key" not in getattr(s, table)]
    frames = [f for f in frames if len(f)]
    return pd.concat(frames, ignore_index=True) if frames else None


def merge(sources, every_cell=False):
    """Every source's rows as one frame (columns `store`, `cross_machine` added), with the cells set aside."""
    several = len(sources) > 1
    first = archive_lib.machine(sources[0].meta)
    kept, others, stores, notes, keys = [], [], [], [], []
    for source in sources:
        runs, said = keyed(source, several)
        current, outside, scoped = in_config(source, runs, every_cell, several)
        fresh, dropped = one_copy(kept, source.name, current)
        notes += said + scoped
        if dropped:
            notes.append(f"{dropped} cell(s) of {source.name} are held by an earlier store with the same values: "
                         "counted once, for that store")
        other_machine = several and (archive_lib.machine(source.meta) != first or not first)
        tag = {"store": source.name, "cross_machine": other_machine and source is not sources[0]}
        kept.append((source.name, fresh.assign(**tag)))
        others.append(outside.assign(**tag))
        keys.append(set(fresh["key"]))
        stores.append({"name": source.name, "path": source.path, "meta": source.meta, "cells": len(fresh),
                       "left_out": len(outside), "cross_machine": tag["cross_machine"], "against": source.against})
    runs = pd.concat([rows for _, rows in kept], ignore_index=True)
    if runs.empty:
        raise ReportError("no cells to report: every stored cell was left out")
    return Merged(runs, tables_of(sources, "traces", keys), tables_of(sources, "iterates", keys),
                  pd.concat(others, ignore_index=True), stores, notes)


def comparable(runs, stores):
    """(runs, apart, dropped): the rows of one problem key per terrain and N, the first store's (then its newest
    run's) key; `apart` the rows of other keys on the same terrain and N (not comparable: another terrain build,
    library or vehicle); `dropped` the rows of stores compared against on problems no reported store ran."""
    against = {s["name"] for s in stores if s["against"]}
    order = {s["name"]: i for i, s in enumerate(stores)}
    rank = runs["store"].map(order)
    newest = runs["started_at"] if "started_at" in runs else pd.Series(pd.NaT, index=runs.index)
    ranked = runs.assign(_rank=rank, _newest=newest).sort_values(["_rank", "_newest"], ascending=[True, False],
                                                                 kind="stable", na_position="last")
    known = ranked[ranked["problem_key"] != ""]
    record = known.drop_duplicates(["instance", "n"]).set_index(["instance", "n"])["problem_key"]
    at = pd.MultiIndex.from_arrays([runs["instance"], runs["n"]])
    expected = record.reindex(at).to_numpy(object)
    differs = (runs["problem_key"] != "").to_numpy() & pd.notna(expected) & (runs["problem_key"].to_numpy() != expected)
    own = runs[~runs["store"].isin(against)]
    ran = set(zip(own["instance"], own["n"]))
    elsewhere = runs["store"].isin(against).to_numpy() & ~pd.Series(list(zip(runs["instance"], runs["n"])),
                                                                      index=runs.index).isin(ran).to_numpy()
    if not own.empty:
        differs &= ~elsewhere
    else:
        elsewhere[:] = False
    apart = runs[differs].assign(expected_key=expected[differs])
    return runs[~differs & ~elsewhere], apart, runs[elsewhere]
