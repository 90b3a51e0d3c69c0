"""The regression gate's measured power: planted regressions on resampled seeds, detection rate per scenario.

    python -m roverbench.bench.compare.power [--config bench/configs/quick.toml] [--pool results/gate_pool]
                                          [--pool-seeds 200] [--trials 1000] [--seed 0]

A pool run (the config's grid with `--pool-seeds` seeds per stochastic solver; resumed when the store exists)
gives real outcomes. Each trial draws, per stochastic solver and instance, 2R distinct pool seeds (R the
config's repetitions): R make the baseline, R the current store, so two runs of unchanged code that drew
different random numbers; deterministic cells are the pool's on both sides. A scenario plants its change
in the current store, both stores' f_L is recomputed as the harness would, and `compare_runs` (default
thresholds) decides; the rate is the share of trials whose gate failed (exit 1).
"""
import argparse
import re
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from roverbench.bench.compare.checks import INSTANCE, describe_terrain
from roverbench.bench.compare.comparison import compare_runs
from roverbench.bench.compare.store import load_runs
from roverbench.bench.grid import config as config_lib
from roverbench.bench.grid import expand as grid_lib
from roverbench.bench.results.contract import FAILED
from roverbench.bench.run import run

TIMES = ["wall_time", "cpu_time"]


def pool_store(config_path, out, seeds):
    """Run (or resume) the config's grid with `seeds` seeds per stochastic solver into `out`; the runs of that
    grid (a store kept from older code may hold other cells too)."""
    text = re.sub(r"(?m)^repetitions\s*=.*$", f"repetitions = {seeds}", Path(config_path).read_text())
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "pool.toml"
        path.write_text(text)
        run(path, out=out, out_stream=sys.stderr)
        keys = [cell.key for cell in grid_lib.expand(config_lib.load(path)).cells]
    runs = load_runs(out)
    return with_terrains(runs[runs.index.isin(keys)])


def with_terrains(runs):
    """The runs with a `terrain` column (describe_terrain's name): what the localized scenarios plant on."""
    return runs.assign(terrain=runs.apply(describe_terrain, axis=1))


def draw(pool, repetitions, rng):
    """One trial's (baseline, current) runs tables: disjoint random pool seeds per stochastic instance."""
    stochastic = pool["stochastic"].astype(bool)
    sides = ([pool[~stochastic]], [pool[~stochastic]])
    for _, rows in pool[stochastic].groupby(["solver", *INSTANCE], dropna=False):
        picked = rows.iloc[rng.permutation(len(rows))[:2 * repetitions]]
        for side, part in zip(sides, (picked.iloc[:repetitions], picked.iloc[repetitions:])):
            side.append(part.assign(seed=range(repetitions), key=[f"{rows['key'].iloc[0]}/{i}" for i in
                                                                  range(repetitions)]))
    return tuple(_best_known(pd.concat(side).set_index("key", drop=False)) for side in sides)


def _best_known(runs):
    """best_known_n as the harness writes it: the least feasible mission time of the store per problem."""
    feasible = runs["mission_time"].where(~runs["status"].isin(FAILED))
    return runs.assign(best_known_n=feasible.groupby(runs["problem_key"]).transform("min"))


def worse(solver, factor, share):
    """A scenario: each run of `solver` independently, with probability `share`, `factor` times slower
    (planted in place, like `doubled_evaluations`: the caller passes a copy)."""
    def plant(cur, rng):
        cur.loc[(cur["solver"] == solver) & (rng.random(len(cur)) < share), "mission_time"] *= factor
        return cur
    return plant


def localized(solver, terrain, factor, share):
    """A scenario: on one terrain only (describe_terrain's name), each run of `solver` with probability `share`
    `factor` times slower."""
    def plant(cur, rng):
        here = (cur["solver"] == solver) & (cur["terrain"] == terrain)
        cur.loc[here & (rng.random(len(cur)) < share), "mission_time"] *= factor
        return cur
    return plant


def basin_switch(solver, terrain, share, other):
    """A scenario: on one terrain, each run of `solver` with probability `share` ends in the basin `other` (a
    deterministic solver) stops in on the same instance, where that is worse: a real point of another basin."""
    def plant(cur, rng):
        there = cur[(cur["solver"] == other)].set_index(INSTANCE)["mission_time"]
        here = (cur["solver"] == solver) & (cur["terrain"] == terrain)
        switched = here & (rng.random(len(cur)) < share)
        values = there.reindex(pd.MultiIndex.from_frame(cur.loc[switched, INSTANCE])).to_numpy(float)
        cur.loc[switched, "mission_time"] = np.fmax(cur.loc[switched, "mission_time"].to_numpy(float), values)
        return cur
    return plant


def doubled_evaluations(solver):
    """A scenario: `solver` spends twice the evaluations (and so twice the time) in every cell."""
    def plant(cur, rng):
        cur.loc[cur["solver"] == solver, ["nfev", "ngev", *TIMES]] *= 2
        return cur
    return plant


def scenarios(pool):
    """(name, plant) per scenario: unchanged code; each stochastic solver 1/5/10 % worse on every run and on
    half its runs; localized: 3 % worse on half, 10 % worse on a quarter of the runs of each terrain alone;
    a basin switch on each terrain (half the runs end where quasi-newton stops); each solver with its
    evaluations doubled."""
    unchanged = [("unchanged code, fresh seeds (false alarms)", lambda cur, rng: cur)]
    stochastic = sorted(pool.loc[pool["stochastic"].astype(bool), "solver"].unique())
    terrains = sorted(pool["terrain"].unique())
    planted = [(f"{solver} {factor - 1:.0%} worse on {label}", worse(solver, factor, share))
               for solver in stochastic for share, label in ((1.0, "every run"), (0.5, "half its runs"))
               for factor in (1.01, 1.05, 1.10)]
    planted += [(f"{solver} {factor - 1:.0%} worse on {label} of {terrain} only", localized(solver, terrain, factor,
                                                                                         share))
                for solver in stochastic for terrain in terrains
                for factor, share, label in ((1.03, 0.5, "half the runs"), (1.10, 0.25, "a quarter of the runs"))]
    if "quasi-newton" in set(pool["solver"]):
        planted += [(f"{solver} in quasi-newton's basin on half the runs of {terrain}",
                     basin_switch(solver, terrain, 0.5, "quasi-newton"))
                    for solver in stochastic for terrain in terrains]
    doubled = [(f"{solver} evaluations doubled", doubled_evaluations(solver))
               for solver in sorted(pool["solver"].unique())]
    return unchanged + planted + doubled


def detection_rates(pool, planted, repetitions, trials, seed):
    """Per (name, plant) of `planted`: (name, share of trials that failed the gate, each check that fired with
    its share); every scenario plants into the same trials."""
    rng = np.random.default_rng(seed)
    pairs = [draw(pool, repetitions, rng) for _ in range(trials)]
    rows = []
    for name, plant in planted:
        fired = []
        for base, cur in pairs:
            comparison = compare_runs(base, plant(cur.copy(), rng))
            fired.append({f"{f.check} {f.solver}" + ("" if f.keys else f" [{f.cell}]")
                          for f in comparison.regressions})
        checks = sorted(set().union(*fired))
        rows.append((name, np.mean([bool(f) for f in fired]),
                     {check: np.mean([check in f for f in fired]) for check in checks}))
    return rows


def wilson(rate, trials, z=1.96):
    """The Wilson score interval of a binomial proportion (95 % by default)."""
    centre = (rate + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z / (1 + z * z / trials) * np.sqrt(rate * (1 - rate) / trials + z * z / (4 * trials * trials))
    return max(centre - half, 0.0), min(centre + half, 1.0)


def table(rows, trials):
    """The detection rates as a markdown table."""
    lines = ["| scenario | gate fails | 95 % interval | checks that fired |", "| --- | --- | --- | --- |"]
    for name, rate, checks in rows:
        low, high = wilson(rate, trials)
        fired = ", ".join(f"{check} {share:.1%}" for check, share in checks.items()) or "-"
        lines.append(f"| {name} | {rate:.1%} | {low:.1%}-{high:.1%} | {fired} |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m roverbench.bench.compare.power",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--config", default="bench/configs/quick.toml")
    parser.add_argument("--pool", default="results/gate_pool", help="store of the pool run (resumed if present)")
    parser.add_argument("--pool-seeds", type=int, default=200, help="seeds per stochastic cell in the pool")
    parser.add_argument("--repetitions", type=int, help="seeds per side (default: the config's repetitions)")
    parser.add_argument("--trials", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0, help="seed of the resampling")
    args = parser.parse_args(argv)
    repetitions = args.repetitions or config_lib.load(args.config).repetitions
    if 2 * repetitions > args.pool_seeds:
        parser.error(f"--pool-seeds must be at least twice the repetitions ({2 * repetitions})")
    pool = pool_store(args.config, args.pool, args.pool_seeds)
    rows = detection_rates(pool, scenarios(pool), repetitions, args.trials, args.seed)
    print(f"{args.trials} trials, {repetitions} seeds per stochastic cell and side, pool of {args.pool_seeds}")
    print(table(rows, args.trials))


if __name__ == "__main__":
    main()
