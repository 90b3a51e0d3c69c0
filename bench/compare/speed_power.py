"""The speed gate's measured power: real A/B runs against a copy of the code with a slowdown planted in it,
then a resampling of their recorded timings.

    python -m roverbench.bench.compare.speed_power --store DIR [--solver sqp] [--factors 1.0 1.3 1.5]
                                                   [--rounds 5] [--repetitions 5] [--trials 1000]
                                                   [--save FILE | --load FILE]

Both sides are trees of this checkout (ab.arrange); the candidate's `solve.py` makes every solve of
`--solver` spin until it has taken FACTOR times its own time (inside the timed region, on the CPU), so the
slowdown is real code, not scaled numbers. Each round is one A/B of the store's timed cells; its verdict is
the gate's (checks.check_speed_ab, default thresholds). The resampling draws, per trial, one recorded round
and per cell its repetitions with replacement.
"""
import argparse
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from roverbench.bench.compare import ab
from roverbench.bench.compare.checks import ab_ratios, check_speed_ab
from roverbench.bench.compare.comparison import DEFAULTS
from roverbench.bench.compare.power import table
from roverbench.bench.compare.store import load_runs

PLANT = '''

# A planted slowdown (bench/compare/speed_power.py): every solve of {solver!r} takes {factor!r} times its time.
_UNPLANTED_RUN_PLUGIN = _run_plugin


def _run_plugin(plugin, options, objective, seed):
    entered = time.perf_counter()
    result = _UNPLANTED_RUN_PLUGIN(plugin, options, objective, seed)
    if plugin.name == {solver!r}:
        until = entered + {factor!r} * (time.perf_counter() - entered)
        while time.perf_counter() < until:
            pass
    return result
'''


def planted_tree(into, solver, factor):
    """This checkout arranged as a tree (ab.arrange), with `solver`'s solves `factor` times slower."""
    tree = ab.arrange(ab.repository(), Path(into))
    if factor != 1.0:
        solve = tree / "roverbench" / "bench" / "cell" / "solve.py"
        solve.write_text(solve.read_text() + PLANT.format(solver=solver, factor=float(factor)))
    return tree


def record(runs, solver, factors, rounds, repetitions):
    """Every (factor, round)'s A/B table of the runs' timed cells: baseline an unplanted tree, candidate the tree
    planted with that factor; the trees are made once (their numba caches compile once)."""
    cells = ab.timing_cells(runs)
    tables = []
    with tempfile.TemporaryDirectory(prefix="roverbench-speed-power-") as tmp:
        baseline = ab.Side("baseline", planted_tree(Path(tmp) / "baseline", solver, 1.0))
        candidates = {f: ab.Side("candidate", planted_tree(Path(tmp) / f"x{f:g}", solver, f)) for f in factors}
        for round_ in range(rounds):
            for factor in factors:
                timings = ab.time_sides(cells, [baseline, candidates[factor]], repetitions, seed=round_)
                tables.append(timings.assign(factor=factor, round=round_))
    return pd.concat(tables, ignore_index=True)


def verdict(runs, timings, thresholds=DEFAULTS):
    """The solvers the gate's speed check flags as slower on one A/B table."""
    return {f.solver for f in check_speed_ab(runs, ab_ratios(timings), thresholds) if f.regression}


def resampled(timings, rng):
    """One bootstrap replicate of an A/B table: per cell its repetitions drawn with replacement, each drawn
    repetition with both of its sides (the A/B times a pair moments apart, so the replicate keeps the pairs)."""
    parts = []
    for _, rows in timings.groupby("key"):
        repetitions = np.sort(rows["repetition"].unique())
        drawn = repetitions[rng.integers(0, len(repetitions), len(repetitions))]
        for new, repetition in enumerate(drawn):
            parts.append(rows[rows["repetition"] == repetition].assign(repetition=new))
    return pd.concat(parts, ignore_index=True)


def rates(runs, recorded, solver, trials, seed=0):
    """Per factor: (real rounds flagged for `solver`, real rounds, resampled detection rate, resampled rate of
    flagging any solver)."""
    rng, rows = np.random.default_rng(seed), []
    for factor, by_factor in recorded.groupby("factor"):
        tables = [t for _, t in by_factor.groupby("round")]
        real = sum(solver in verdict(runs, t) for t in tables)
        flagged = [verdict(runs, resampled(tables[rng.integers(len(tables))], rng)) for _ in range(trials)]
        rows.append((factor, real, len(tables), float(np.mean([solver in f for f in flagged])),
                     float(np.mean([bool(f) for f in flagged]))))
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m roverbench.bench.compare.speed_power",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--store", required=True, help="a store of the gate's grid (its cells are timed)")
    parser.add_argument("--solver", default="sqp", help="the deterministic solver the slowdown is planted in")
    parser.add_argument("--factors", type=float, nargs="+", default=[1.0, 1.3, 1.5])
    parser.add_argument("--rounds", type=int, default=5, help="real A/B runs per factor")
    parser.add_argument("--repetitions", type=int, default=ab.REPETITIONS)
    parser.add_argument("--trials", type=int, default=1000)
    parser.add_argument("--save", help="write the recorded timings here (parquet)")
    parser.add_argument("--load", help="resample timings saved by --save instead of recording new ones")
    args = parser.parse_args(argv)
    runs = load_runs(args.store)
    if args.load:
        recorded = pd.read_parquet(args.load)
        args.rounds, args.repetitions = recorded["round"].nunique(), recorded["repetition"].nunique()
    else:
        recorded = record(runs, args.solver, args.factors, args.rounds, args.repetitions)
    if args.save:
        recorded.to_parquet(args.save)
    rows = rates(runs, recorded, args.solver, args.trials)
    print(f"{args.rounds} real A/B runs per factor, {args.repetitions} repetitions, {args.trials} resampled trials")
    print(table([(f"{args.solver} {factor:g}x slower: {real}/{n} real runs flagged; any solver flagged "
                  f"{anything:.1%} resampled", rate, {}) for factor, real, n, rate, anything in rows], args.trials))


if __name__ == "__main__":
    main()
