"""The free formulation's profiles and runtime ECDF apart from the waypoints': in a store holding both, each of those
figures is drawn once per formulation (the free one named *_free), so no curve pools an N-waypoint problem with a
free-path one (their instances are apart already: reports.data.store.instance_key)."""
from dataclasses import replace

from roverbench.reports.data.store import labelled
from roverbench.reports.sections import ecdf, profiles

FIGURES = ((profiles.figure, "profiles"), (profiles.data_figure, "data_profiles"), (ecdf.figure, "runtime_ecdf"))
NAMES = [f"{name}_free" for _, name in FIGURES]     # every name this module can write
PARTS = {"waypoints": " of the waypoint formulation", "free": " of the free formulation"}


def split(store):
    """{formulation: the store restricted to its cells} when the store holds both, else {}."""
    free = store.runs["formulation"] == "free"
    if free.all() or not free.any():
        return {}
    return {"waypoints": _only(store, ~free), "free": _only(store, free)}


def _only(store, rows):
    """The store with only the runs `rows` (labels re-ordered over them) and their traces and iterates."""
    runs = labelled(store.runs[rows].copy())
    keys = set(runs["key"])
    return replace(store, runs=runs, traces=_of_cells(store.traces, keys), iterates=_of_cells(store.iterates, keys))


def _of_cells(table, keys):
    """The rows of a traces or iterates table that belong to the cells `keys` (a table without rows has no key)."""
    return table[table["key"].isin(keys)] if "key" in table else table


def figures(store, options, colors, out):
    """The profiles, data profiles and runtime ECDF: of the whole store, or, when it holds both formulations, of
    each apart."""
    parts = split(store)
    if not parts:
        return [make(store, options, colors, out) for make, _ in FIGURES]
    return [make(parts["waypoints"], options, colors, out, of=PARTS["waypoints"]) for make, _ in FIGURES] + [
        make(parts["free"], options, colors, out, name=f"{name}_free", of=PARTS["free"]) for make, name in FIGURES]
