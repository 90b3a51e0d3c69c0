"""Continuous references for a grid's problems: t_ref per terrain, and the reference-seeded
N-waypoint optimum per problem, which enters best_known_n. Taken from problems.reference's cache, or
computed as jobs on the same workers as the cells (one job per distinct terrain/vehicle/endpoints)."""
import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import ClassVar

from roverbench.bench.cell.result import ReferenceResult

REFERENCE_COST = 10.0       # s: a 5 x 2.5 km map at 25 m cells takes about this CPU (more when rugged), plus polishes


@dataclass(frozen=True)
class ReferenceJob:
    """Compute one reference, then the seeded optimum of every grid problem that shares it."""
    kind: ClassVar[str] = "reference"
    alone: ClassVar[bool] = False
    apart: ClassVar[bool] = True
    result_type: ClassVar[type] = ReferenceResult
    warm_up_as: ClassVar[None] = None
    key: str
    recipe: tuple
    n: int
    problem_key: str
    variants: tuple         # (n, problem key) of every grid problem sharing this reference
    cost: float = REFERENCE_COST


@dataclass
class Known:
    """Per problem key: t_ref [s] (a feasible path's time), the lower end of its interval [s], and the
    reference-seeded optimum's mission time [s]."""
    t_ref: dict = field(default_factory=dict)
    seeded: dict = field(default_factory=dict)
    t_ref_lower: dict = field(default_factory=dict)


def plan(grid):
    """(Known for the references already cached, jobs for the missing ones)."""
    known = Known()
    try:
        from roverbench.problems.reference import cache as reference_cache
        from roverbench.problems.reference import compute as reference_lib
    except ImportError:     # the reference module is optional: without it the t_ref columns stay NaN
        return known, []
    groups = {}
    for key, problem in grid.problems.items():
        groups.setdefault(reference_lib.reference_key(problem), {})[key] = problem
    jobs = []
    for ref_key, members in groups.items():
        record = reference_cache.load(ref_key)
        if record is None:
            first = min(members, key=lambda k: members[k].n)
            recipe = next(c.recipe for c in grid.cells if c.problem_key == first)
            jobs.append(ReferenceJob(key=ref_key, recipe=recipe, n=members[first].n, problem_key=first,
                                     variants=tuple((p.n, k) for k, p in members.items())))
            continue
        ref = reference_lib.Reference.from_record(record)
        for key, problem in members.items():
            known.t_ref[key] = ref.t_ref
            known.t_ref_lower[key] = ref.t_ref_lower
            known.seeded[key] = reference_lib.reference_seeded_optimum(problem, ref)[1]
    return known, jobs


def compute(job, problem_of):
    """Worker side: the reference and the seeded optima of a job; problem_of(job-like) -> Problem."""
    from roverbench.problems.reference import compute as reference_lib

    start = time.perf_counter()
    ref = reference_lib.reference(problem_of(job))
    seeded = {key: reference_lib.reference_seeded_optimum(problem_of(dataclasses.replace(job, n=n, problem_key=key)),
                                                          ref)[1]
              for n, key in job.variants}
    return ReferenceResult("ok", t_ref=ref.t_ref, seeded=seeded, error_estimate=ref.error_estimate,
                           t_ref_lower=ref.t_ref_lower, wall_time=time.perf_counter() - start)


def absorb(job, result, known):
    """Add a finished job's values to `known`; False when it gave no usable t_ref."""
    if result.status != "ok" or not math.isfinite(result.t_ref):
        return False
    known.t_ref.update({key: result.t_ref for _, key in job.variants})
    known.t_ref_lower.update({key: result.t_ref_lower for _, key in job.variants})
    known.seeded.update(result.seeded)
    return True
