"""The declared cost of each kind of counted call, in value evaluations, per vehicle model and N range: the
budget's one unit, which never moves with the machine's load.

A value costs 1; an exact gradient `gradient` (what it adds to its value: an fg call costs 1 + gradient);
a constraint evaluation `constraint`; a constraint Jacobian `jacobian`. Under forward differences a gradient
or a Jacobian is its counted values (nothing more). The table was measured once by `python -m
roverbench.bench.cell.charges` (least CPU time of each call on representative problems, on this project's
2-core machine) and is committed here; CHARGES_VERSION enters every cell key, so a new table re-keys the cells.
"""
from dataclasses import dataclass

CHARGES_VERSION = "1"
RANGES = ((1, 10), (11, 30), (31, None))    # N ranges; each has its own row (a kernel's cost grows with N)
SAMPLE_N = (6, 20, 60)                      # the N each range was measured at


@dataclass(frozen=True)
class Charges:
    """Value evaluations charged per exact gradient, per constraint evaluation, per constraint Jacobian."""
    gradient: float
    constraint: float
    jacobian: float


# Measured 2026-12-18 (`python -m roverbench.bench.cell.charges`): gaussian seed 0 with four 150 m circles on the
# straight line, M = 1000; slope-limited problems carry their M - 1 slope rows among the constraints.
DECLARED = {
    "seed": (Charges(0.43, 1.20, 1.91), Charges(0.44, 1.26, 2.21), Charges(0.45, 1.39, 2.36)),
    "exact": (Charges(0.42, 0.80, 1.33), Charges(0.41, 0.84, 1.43), Charges(0.42, 0.91, 1.53)),
    "slope-limited": (Charges(0.18, 3.54, 7.10), Charges(0.17, 3.54, 8.58), Charges(0.18, 3.70, 13.81)),
}


def range_index(n):
    """The index of the N range holding n."""
    return next(i for i, (lo, hi) in enumerate(RANGES) if n >= lo and (hi is None or n <= hi))


def range_label(n):
    """A readable name of n's range, e.g. "N 11-30"."""
    lo, hi = RANGES[range_index(n)]
    return f"N {lo}-{hi}" if hi is not None else f"N {lo}+"


def charges(model, n, gradient="exact"):
    """The declared charges of a problem's calls: its vehicle model and N's range; under forward differences
    (gradient "fd") a gradient and a Jacobian cost only the values they count."""
    declared = DECLARED[model][range_index(n)]
    if gradient == "fd":
        return Charges(0.0, declared.constraint, 0.0)
    return declared


def measure(model, n, calls=300, repeats=5):
    """The charges measured now on the representative problem of (model, n): least CPU time of each call over
    that of a value (compilation excluded)."""
    import time

    import numpy as np

    from roverbench import problems
    from roverbench.problems.zones.placement import place_circles

    base = problems.make("gaussian", n=n, seed=0, vehicle={"model": model})
    problem = base.with_zones(place_circles(base, count=4, radius=150.0, seed=1, on="straight"))
    y = problem.straight_line() + 1.0

    def least(call):
        call(y)
        best = np.inf
        for _ in range(repeats):
            start = time.process_time()
            for _ in range(calls):
                call(y)
            best = min(best, time.process_time() - start)
        return best
    value = least(problem.mission_time)
    return Charges(round(least(problem.value_and_grad) / value - 1.0, 2),
                   round(least(problem.constraints) / value, 2), round(least(problem.constraints_jac) / value, 2))


def main():
    """Print the table measured now, in DECLARED's form, beside the declared one."""
    for model, declared in DECLARED.items():
        rows = ", ".join(repr(measure(model, n)) for n in SAMPLE_N)
        print(f'    "{model}": ({rows}),')
        print(f"    # declared: {', '.join(repr(c) for c in declared)}")


if __name__ == "__main__":
    main()
