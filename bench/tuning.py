"""Tune a stochastic solver on held-out terrains only: a grid of its settings on gaussian seeds >= 1000.

The benchmark's terrains are gaussian seeds 0-29; these never choose a solver's settings. Every tuned solver
gets the same protocol: a grid of 36 settings (GRIDS), each run with solver seeds 0..K-1 (--solver-seeds) on
every (terrain, N) at B N evaluations (--budget-per-n); its score is the share of runs within HIT of the best
mission time any candidate found on that (terrain, N) (the report's reach tolerance), then the median relative
gap to it, then the mean gap, gaps below TIE counting as 0; on a tie the defaults stay. Runs go to both cores.
    .venv/bin/python -m roverbench.bench.tuning --solver sa [--seeds 1000 ... 1009] [--n 6 10]
                                                [--budget-per-n 1000] [--solver-seeds 1] [--candidates NAME ...]
"""
import argparse
import itertools
import os
import statistics
from concurrent.futures import ProcessPoolExecutor

HELD_OUT = 1000         # the first terrain seed that is not the benchmark's
TIE = 1e-6              # relative gaps below this are float noise of a final local step
HIT = 1e-3              # a run within this relative gap reached the best (the report's --reach-rtol)
GRIDS = {               # 36 settings each: the same tuning effort for every solver
    "sa": {"t0": (0.03, 0.1, 0.3), "cooling": (0.9, 0.95), "step": (0.05, 0.1), "block": (0.0, 0.4, 0.7)},
    "dual_annealing": {"initial_temp": (1000.0, 5230.0, 20000.0), "visit": (2.3, 2.62, 2.9), "accept": (-5.0, -1.0),
                       "restart_temp_ratio": (2e-5, 1e-3)},
    "differential_evolution": {"popsize": (5, 10, 15), "recombination": (0.3, 0.7, 0.9),
                               "mutation": ("0.5-1", "0.3-0.7", "0.5", "0.8")},
}
THREADS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")


def candidates(solver, grid=None):
    """Every combination of the solver's grid as an option dict, its defaults first (they win ties)."""
    from roverbench import solvers

    grid = grid or GRIDS[solver]
    defaults = {key: solvers.available()[solver].options[key] for key in grid}
    combos = [dict(zip(grid, values)) for values in itertools.product(*grid.values())]
    return sorted(combos, key=lambda options: options != defaults)


def spelling(solver, options):
    """The canonical solver name of `solver` with these options."""
    from roverbench import solvers

    plugin = solvers.available()[solver]
    return solvers.canonical_name(plugin, {**plugin.options, **options})


def _solve(job):
    """One run: (name, terrain seed, n, solver seed, budget) -> its final mission time."""
    import roverbench
    from roverbench.bench.cell.solve import solve_one

    name, seed, n, run, budget = job
    out = solve_one(roverbench.make("gaussian", seed=seed, n=n), name, seed=run, budget=budget)
    return out.evaluation["mission_time"]


def measure(names, seeds, ns, budget_per_n, solver_seeds=1, workers=2):
    """{name: {(terrain seed, n, solver seed): mission time}}, one solve of each name on each cell and seed."""
    jobs = [(name, seed, n, run, budget_per_n * n)
            for seed, n in itertools.product(seeds, ns) for name, run in itertools.product(names, range(solver_seeds))]
    for variable in THREADS:
        os.environ[variable] = "1"
    with ProcessPoolExecutor(workers) as pool:
        values = list(pool.map(_solve, jobs, chunksize=4))
    times = {name: {} for name in names}
    for (name, seed, n, run, _), value in zip(jobs, values):
        times[name][seed, n, run] = value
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
    parser = argparse.ArgumentParser(prog="roverbench.bench.tuning", description=__doc__.split("\n")[0])
    parser.add_argument("--solver", default="sa", choices=sorted(GRIDS), help="the solver to tune (default sa)")
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(HELD_OUT, HELD_OUT + 10)),
                        help=f"gaussian terrain seeds, all >= {HELD_OUT} (default 1000 ... 1009)")
    parser.add_argument("--n", type=int, nargs="+", default=[6, 10], help="waypoint counts (default 6 10)")
    parser.add_argument("--budget-per-n", type=int, default=1000,
                        help="evaluations per waypoint (default 1000)")
    parser.add_argument("--solver-seeds", type=int, default=1, help="solver seeds per cell (default 1: seed 0)")
    parser.add_argument("--workers", type=int, default=2, help="processes running the solves (default 2)")
    parser.add_argument("--candidates", nargs="+", metavar="NAME",
                        help="spellings to compare (default: the solver's grid, its defaults first)")
    args = parser.parse_args(argv)
    if min(args.seeds) < HELD_OUT:
        parser.error(f"terrain seeds below {HELD_OUT} are the benchmark's; tune on held-out seeds only")
    names = args.candidates or [spelling(args.solver, options) for options in candidates(args.solver)]
    table = score(measure(names, args.seeds, args.n, args.budget_per_n, args.solver_seeds, args.workers))
    width = max(len(name) for name in table)
    print(f"{'candidate':{width}s} {'hits':>6s} {'median gap':>11s} {'mean gap':>11s} {'worst gap':>11s}")
    for name, (hits, median, mean, worst) in table.items():
        print(f"{name:{width}s} {hits:6.3f} {median:11.3e} {mean:11.3e} {worst:11.3e}")
    print(f"winner: {next(iter(table))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
