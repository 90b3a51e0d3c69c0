"""Continuous references t_ref for a grid's problems: taken from problems.reference's cache, or computed
as jobs on the same workers as the cells (one per distinct terrain/vehicle/endpoints)."""
import math
import time
from dataclasses import dataclass

try:
    from problems import reference as reference_lib
    from problems import reference_cache
except ImportError:         # the reference module is optional: without it the t_ref columns stay NaN
    reference_lib = None

REFERENCE_COST = 6.0        # s: a 5 x 2.5 km map at 25 m cells on one core here


@dataclass(frozen=True)
class ReferenceJob:
    """Compute the reference of one problem (any N on its terrain shares it)."""
    key: str
    recipe: tuple
    n: int
    problem_key: str
    problem_keys: tuple     # every problem key of the grid that shares this reference
    cost: float = REFERENCE_COST


def plan(grid):
    """(t_ref by problem key for references already cached, jobs for the missing ones)."""
    if reference_lib is None:
        return {}, []
    ref_keys = {key: reference_lib.reference_key(p) for key, p in grid.problems.items()}
    by_ref = {}
    for cell in grid.cells:
        by_ref.setdefault(ref_keys[cell.problem_key], {})[cell.problem_key] = cell
    t_refs, jobs = {}, []
    for ref_key, cells in by_ref.items():
        record = reference_cache.load(ref_key)
        if record is not None:
            t_refs.update({problem_key: float(record["t_ref"]) for problem_key in cells})
        else:
            cell = min(cells.values(), key=lambda c: c.n)
            jobs.append(ReferenceJob(key=ref_key, recipe=cell.recipe, n=cell.n, problem_key=cell.problem_key,
                                     problem_keys=tuple(cells)))
    return t_refs, jobs


def compute(problem):
    """Worker side: the (cached) reference of the problem as a result dict."""
    start = time.perf_counter()
    ref = reference_lib.reference(problem)
    return {"status": "ok", "t_ref": ref.t_ref, "error_estimate": ref.error_estimate,
            "wall_time": time.perf_counter() - start, "message": ""}


def failed(result):
    """True when a reference job gave no usable t_ref."""
    return result.get("status") != "ok" or not math.isfinite(result.get("t_ref", math.nan))
