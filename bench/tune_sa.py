"""Tune `sa` on held-out terrains only: a small grid of t0, cooling, step, block on gaussian seeds >= 1000.

The benchmark's terrains are gaussian seeds 0-9; these must never choose sa's settings. Each candidate
runs with solver seeds 0..K-1 (--solver-seeds, default 1) on every (terrain, N) at B N evaluations
(--budget-per-n, default 1000: at sa's own 3000 N and one seed seven candidates tie at zero gap on every
cell); its score is the share of runs within HIT of the best mission time any candidate found on that
(terrain, N) (the report's reach tolerance), then the median relative gap to it, then the mean gap, gaps
below TIE counting as 0; on a tie the defaults stay.
    .venv/bin/python -m roverbench.bench.tune_sa [--seeds 1000 ... 1009] [--n 6 10] [--budget-per-n 1000]
                                                 [--solver-seeds 1] [--candidates NAME ...]
"""
import argparse
import itertools
import statistics

import roverbench
from roverbench import solvers
from roverbench.bench.cell.solve import solve_one

HELD_OUT = 1000         # the first terrain seed that is not the benchmark's
TIE = 1e-6              # relative gaps below this are float noise of the quench (the README's "within 1e-6 rel.")
HIT = 1e-3              # a run within this relative gap reached the best (the report's --reach-rtol)
GRID = {"t0": (0.03, 0.1, 0.3), "cooling": (0.9, 0.95), "step": (0.05, 0.1), "block": (0.0, 0.4, 0.7)}


def candidates(grid=GRID):
    """Every combination of the grid as an sa option dict, the defaults first (they win ties)."""
    defaults = {key: solvers.available()["sa"].options[key] for key in grid}
    combos = [dict(zip(grid, values)) for values in itertools.product(*grid.values())]
    return sorted(combos, key=lambda options: options != defaults)


def spelling(options):
    """The canonical solver name of sa with these options."""
    plugin = solvers.available()["sa"]
    return solvers.canonical_name(plugin, {**plugin.options, **options})


def measure(names, seeds, ns, budget_per_n, solver_seeds=1):
    """{name: {(terrain seed, n, solver seed): mission time}}, one solve of each name on each cell and seed."""
    times = {name: {} for name in names}
    for seed, n in itertools.product(seeds, ns):
        problem = roverbench.make("gaussian", seed=seed, n=n)
        for name, run in itertools.product(names, range(solver_seeds)):
            out = solve_one(problem, name, seed=run, budget=budget_per_n * n)
            times[name][seed, n, run] = out.evaluation["mission_time"]
    return times


def score(times):
    """{name: (hit share, median, mean, worst relative gap to the best any name found on the run's (terrain, N))},
    best first."""
    runs = next(iter(times.values())).keys()
    best = {}
    for found in times.values():
        for (seed, n, _), value in found.items():
            best[seed, n] = min(best.get((seed, n), value), value)
    gaps = {name: [gap if gap >= TIE else 0.0 for gap in (found[run] / best[run[:2]] - 1 for run in runs)]
            for name, found in times.items()}
    table = {name: (statistics.fmean(gap <= HIT for gap in g), statistics.median(g), statistics.fmean(g), max(g))
             for name, g in gaps.items()}
    return dict(sorted(table.items(), key=lambda item: (-item[1][0], *item[1][1:3])))   # stable: defaults win ties


def main(argv=None):
    parser = argparse.ArgumentParser(prog="roverbench.bench.tune_sa", description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(HELD_OUT, HELD_OUT + 10)),
                        help=f"gaussian terrain seeds, all >= {HELD_OUT} (default 1000 ... 1009)")
    parser.add_argument("--n", type=int, nargs="+", default=[6, 10], help="waypoint counts (default 6 10)")
    parser.add_argument("--budget-per-n", type=int, default=1000,
                        help="evaluations per waypoint (default 1000; sa's own is 3000)")
    parser.add_argument("--solver-seeds", type=int, default=1, help="solver seeds per cell (default 1: seed 0)")
    parser.add_argument("--candidates", nargs="+", metavar="NAME",
                        help="sa spellings to compare (default: the grid, the defaults first)")
    args = parser.parse_args(argv)
    if min(args.seeds) < HELD_OUT:
        parser.error(f"terrain seeds below {HELD_OUT} are the benchmark's; tune on held-out seeds only")
    names = args.candidates or [spelling(options) for options in candidates()]
    table = score(measure(names, args.seeds, args.n, args.budget_per_n, args.solver_seeds))
    print(f"{'candidate':48s} {'hits':>6s} {'median gap':>11s} {'mean gap':>11s} {'worst gap':>11s}")
    for name, (hits, median, mean, worst) in table.items():
        print(f"{name:48s} {hits:6.3f} {median:11.3e} {mean:11.3e} {worst:11.3e}")
    print(f"winner: {next(iter(table))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
