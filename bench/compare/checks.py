"""The checks of `compare`: each reads matched baseline/current rows and names what got worse or better."""
import dataclasses
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from roverbench.bench.compare.stats import (
    holm,
    mean_shift,
    one_sided_effects,
    paired_log_ratio_test,
    rounded,
    stratified_exact_test,
    stratified_rank_test,
)
from roverbench.bench.results import anchors
from roverbench.bench.results.contract import COMPLETED, FAILED

# Status severity: moving right is a regression, moving left an improvement.
STATUS_RANK = {"converged": 0, "limit": 1, "budget": 1, "infeasible": 2, "timeout": 3, "error": 3}
SOLVER_SPEED_CELLS = 8  # a solver's own speed is gated from this many timed cells; the overall median always
INSTANCE = ["problem", "problem_params", "terrain_seed", "n", "m", "gradient", "budget"]
TERRAIN = ["problem", "problem_params", "terrain_seed", "m", "gradient"]     # an instance without its N


@dataclass
class Finding:
    """One named change: a check, a solver, the cells it concerns, before/after and a readable line."""
    check: str
    solver: str
    regression: bool
    cell: str
    keys: list = field(default_factory=list)
    baseline: object = None
    current: object = None
    change: float | None = None
    detail: str = ""


def describe_instance(row):
    """A short readable name of a cell without its seed, e.g. `gaussian t=0 n=6 exact`."""
    terrain = "" if pd.isna(row["terrain_seed"]) else f" t={int(row['terrain_seed'])}"
    return f"{row['problem']}{terrain} n={int(row['n'])} {row['gradient']}"


def describe_cell(row):
    """A short readable name of a cell, e.g. `gaussian t=0 n=6 exact seed=0`."""
    return f"{describe_instance(row)} seed={int(row['seed'])}"


def _cell_finding(check, base_row, regression, baseline, current, change, detail):
    return Finding(check, base_row["solver"], regression, describe_cell(base_row), [base_row["key"]],
                   baseline, current, change, detail)


def check_status(base, cur, thresholds):
    """A cell whose status got more severe (converged -> budget -> infeasible -> timeout/error) or less."""
    findings = []
    for key in base.index:
        before, after = base.at[key, "status"], cur.at[key, "status"]
        if STATUS_RANK[after] != STATUS_RANK[before]:
            message = cur.at[key, "message"] if "message" in cur.columns else None
            reason = f": {message}" if isinstance(message, str) and message and after != "converged" else ""
            detail = f"status {before} -> {after}{reason}"
            findings.append(_cell_finding("status", base.loc[key], STATUS_RANK[after] > STATUS_RANK[before],
                                          before, after, None, detail))
    return findings


def check_quality(base, cur, thresholds):
    """Deterministic cells whose mission time moved by more than rtol_time (relative)."""
    both = ~base["stochastic"].astype(bool) & base["mission_time"].notna() & cur["mission_time"].notna()
    before, after = base.loc[both, "mission_time"], cur.loc[both, "mission_time"]
    change = (after - before) / before.abs()
    findings = []
    for key in change.index[change.abs() > thresholds.rtol_time]:
        detail = (f"mission time {before[key]:.6g} -> {after[key]:.6g} s ({change[key]:+.3%}, "
                  f"rtol {thresholds.rtol_time:g})")
        findings.append(_cell_finding("quality", base.loc[key], change[key] > 0, float(before[key]),
                                      float(after[key]), float(change[key]), detail))
    return findings


def check_cost(base, cur, thresholds):
    """Deterministic completed cells whose nfev or ngev moved by more than rtol_evals (relative)."""
    completed = (~base["stochastic"].astype(bool) & base["status"].isin(COMPLETED)
                 & cur["status"].isin(COMPLETED))
    findings = []
    for counter in ("nfev", "ngev"):
        before, after = base.loc[completed, counter], cur.loc[completed, counter]
        for key in before.index:
            b, a = int(before[key]), int(after[key])
            up, down = a > b * (1 + thresholds.rtol_evals), b > a * (1 + thresholds.rtol_evals)
            if up or down:
                change = (a - b) / b if b else float("inf")
                detail = f"{counter} {b} -> {a} ({change:+.1%}, tolerance {thresholds.rtol_evals:.0%})"
                findings.append(_cell_finding("cost", base.loc[key], up, b, a, change, detail))
    return findings


def solve_time(runs):
    """Wall time less the time spent waiting for a core: min(wall, cpu) per cell.

    Solves run single-threaded (BLAS/numba threads are 1), so cpu = wall on an idle core and wall > cpu
    only while another process holds the core; a multi-threaded solve (cpu > wall) keeps its wall time.
    """
    return np.fmin(runs["wall_time"], runs["cpu_time"])


def speed_ratios(base, cur):
    """Per completed cell: current / baseline solve time, divided by current / baseline calibration time.

    Each side's calibration is the least over its rows (each worker of a run times the same kernel, and
    interference only adds time), so a worker that calibrated on a busy core skews none of its cells.
    """
    machine = cur["calibration"].min() / base["calibration"].min()
    ratio = solve_time(cur) / solve_time(base) / machine
    usable = (base["status"].isin(COMPLETED) & cur["status"].isin(COMPLETED)
              & np.isfinite(ratio) & (ratio > 0))
    return ratio[usable]


def check_speed(base, ratios, thresholds):
    """The median calibrated solve-time ratio (`speed_ratios`) beyond max_slowdown (or below 1/it): overall,
    and per solver with at least SOLVER_SPEED_CELLS timed cells (fewer are too noisy to gate; still reported)."""
    solver_of = base.loc[ratios.index, "solver"]
    groups = [(solver, ratios[solver_of == solver]) for solver in sorted(solver_of.unique())]
    groups = [(solver, group) for solver, group in groups if len(group) >= SOLVER_SPEED_CELLS]
    findings = []
    for solver, group in groups + [("overall", ratios)]:
        if group.empty:
            continue
        median = float(group.median())
        if median > thresholds.max_slowdown or median < 1 / thresholds.max_slowdown:
            detail = (f"median calibrated solve-time ratio {median:.2f}x over {len(group)} cells "
                      f"(limit {thresholds.max_slowdown:g}x)")
            findings.append(Finding("speed", solver, median > thresholds.max_slowdown, f"{len(group)} cells",
                                    [], 1.0, median, median - 1, detail))
    return findings


@dataclass
class SeedTest:
    """One test of a stochastic solver over the seeds of its instances; `adjusted` holds Holm's p-values."""
    name: str               # "mission time", "success rate", "nfev" or "ngev"
    check: str              # the check its finding belongs to: "quality" or "cost"
    p: tuple | None         # (p_worse, p_better) before the correction; None when nothing can be tested
    effects: tuple          # (worsening, improvement), both >= 0, in the unit `describe` prints
    min_effect: float       # an effect must exceed this to count
    instances: int
    describe: str           # the numbers behind the effect, for the report line
    before: float | None = None
    after: float | None = None
    adjusted: list = field(default_factory=lambda: [None, None])


def _instances(base, solver):
    """(readable name, row positions) per problem instance of a stochastic solver's matched cells."""
    where = np.flatnonzero(base["stochastic"].astype(bool) & (base["solver"] == solver))
    groups = base.iloc[where].groupby(INSTANCE, dropna=False).indices.values()
    return [(describe_instance(base.iloc[where[rows[0]]]), where[rows]) for rows in groups]


def _rank_test(base, cur, instances, column, rtol, min_effect, check):
    """The stratified rank test of `column` over seeds on values rounded to `rtol` of each instance's baseline
    median (closer values tie), and the mean over seeds' relative shift per instance, one-sided on average."""
    strata, shifts = [], {}
    all_before, all_after = base[column].to_numpy(float), cur[column].to_numpy(float)
    for name, rows in instances:
        before, after = all_before[rows], all_after[rows]
        before, after = before[~np.isnan(before)], after[~np.isnan(after)]
        if len(before) and len(after) and before.mean() != 0:
            step = rtol * abs(float(np.median(before)))
            strata.append((rounded(before, step), rounded(after, step)))
            shifts[name] = mean_shift(before, after)
    if not strata:
        return None
    most = ", ".join(f"{name} {shift:+.2%}" for name, shift in
                     sorted(shifts.items(), key=lambda item: -abs(item[1]))[:3])
    name = column.replace("_", " ")
    return SeedTest(name, check, stratified_rank_test(strata), one_sided_effects(list(shifts.values())),
                    min_effect, len(strata), f"per instance, mean over seeds: {most}")


def success_targets(base, cur, tau):
    """Per matched cell, the mission time a run must reach to succeed: the report's Moré–Wild target
    f_L + tau (f0 - f_L) (results/anchors.py), one target for both stores: f_L the least best-known value or
    usable final time of either store on the cell's instance, f0 the straight line's time where that line is
    feasible, else the largest first feasible value of either store's runs there."""
    both = pd.concat([base, cur], ignore_index=True)
    start = anchors.start_values(both, INSTANCE)
    target = anchors.targets(start["f0"], anchors.best_values(both, INSTANCE), tau)
    return target[:len(base)]


def _success_test(base, cur, instances, targets, tau, min_drop):
    """The exact stratified test of the success rate (runs reaching `success_targets`), rates before/after;
    its effect is the change of the rate, which must exceed `min_drop` (a tiny shift of every run moves a few
    runs across the tolerance: that is not a cliff)."""
    before, after = ((~runs["status"].isin(FAILED) & (runs["mission_time"] <= targets)).to_numpy()
                     for runs in (base, cur))
    strata = [(int(before[rows].sum()), len(rows), int(after[rows].sum()), len(rows)) for _, rows in instances]
    runs = sum(len(rows) for _, rows in instances)
    rate_before, rate_after = sum(s[0] for s in strata) / runs, sum(s[2] for s in strata) / runs
    return SeedTest("success rate", "quality", stratified_exact_test(strata),
                    (max(rate_before - rate_after, 0.0), max(rate_after - rate_before, 0.0)), min_drop, len(strata),
                    f"{rate_before:.0%} -> {rate_after:.0%} of runs within tau {tau:g} of f_L", rate_before,
                    rate_after)


def describe_terrain(row):
    """A short readable name of a cell's terrain, e.g. `craters t=0`, `gaussian t=3 zoned`."""
    terrain = "" if pd.isna(row["terrain_seed"]) else f" t={int(row['terrain_seed'])}"
    zoned = " zoned" if '"zones"' in str(row["problem_params"]) else ""
    return f"{row['problem']}{terrain}{zoned}"


def _scopes(base, instances):
    """(scope suffix, instances) a stochastic solver is tested over: all its instances (suffix ""), then each
    terrain's (" on TERRAIN"), so a regression on one terrain is not diluted by the others."""
    terrains = {}
    for name, rows in instances:
        row = base.iloc[rows[0]]
        key = tuple(str(row[column]) for column in TERRAIN)
        terrains.setdefault(key, (describe_terrain(row), []))[1].append((name, rows))
    return [("", instances)] + ([(f" on {label}", members) for label, members in terrains.values()]
                                if len(terrains) > 1 else [])


def seed_tests(base, cur, thresholds):
    """Per stochastic solver, its tests over seeds (mission time, success rate, nfev, ngev) by name, with
    p-values Holm-adjusted over every test of every stochastic solver (one family per direction)."""
    targets = success_targets(base, cur, thresholds.success_tau)
    completed = (base["status"].isin(COMPLETED) & cur["status"].isin(COMPLETED)).to_numpy()
    results = {}
    for solver in sorted(base.loc[base["stochastic"].astype(bool), "solver"].unique()):
        instances = _instances(base, solver)
        counted = [(name, rows[completed[rows]]) for name, rows in instances]
        tests = [*(_rank_test(base, cur, counted, counter, 0.0, thresholds.rtol_evals, "cost")
                   for counter in ("nfev", "ngev"))]
        for suffix, scope in _scopes(base, instances):
            scoped = [_rank_test(base, cur, scope, "mission_time", thresholds.rtol_time, thresholds.min_effect,
                                 "quality"),
                      _success_test(base, cur, scope, targets, thresholds.success_tau, thresholds.min_success_drop)]
            tests += [dataclasses.replace(test, name=test.name + suffix) for test in scoped if test is not None]
        results[solver] = {test.name: test for test in tests if test is not None}
    family = [test for tests in results.values() for test in tests.values()]
    for side in (0, 1):
        for test, p in zip(family, holm([None if test.p is None else test.p[side] for test in family])):
            test.adjusted[side] = p
    return results


def check_stochastic(seeds, thresholds):
    """Stochastic solvers whose seeds moved (`seed_tests`): a Holm-adjusted p below alpha and the one-sided
    effect beyond the test's minimum (a mission time or success rate is quality, a count is cost)."""
    findings = []
    family = sum(test.p is not None for tests in seeds.values() for test in tests.values())
    for solver, tests in seeds.items():
        for test in tests.values():
            for side, regression in ((0, True), (1, False)):
                p, effect = test.adjusted[side], test.effects[side]
                if p is None or p >= thresholds.alpha or effect <= test.min_effect:
                    continue
                detail = (f"{'worse' if regression else 'better'} by {effect:.2%} on average over the instances; "
                          f"{test.describe} (p={p:.2g} after Holm over {family} tests, alpha {thresholds.alpha:g}, "
                          f"min effect {test.min_effect:g})")
                findings.append(Finding(test.check, solver, regression, f"{test.name}, {test.instances} instances",
                                        [], test.before, test.after, effect if regression else -effect, detail))
    return findings


def ab_ratios(timings):
    """Per timed cell of a same-machine A/B (ab.time_sides), candidate / baseline solve time: the geometric
    median over repetitions of the ratio of one repetition's pair, timed moments apart."""
    pairs = timings.pivot_table(index=["key", "repetition"], columns="side", values="seconds")
    return np.exp(np.log(pairs["candidate"] / pairs["baseline"]).groupby(level="key").median())


def check_speed_ab(base, ratios, thresholds):
    """Per solver, the paired t-test of its timed cells' log ratios (`ab_ratios`), Holm-adjusted over solvers
    (one family per direction): slower when the adjusted p < alpha and the geometric mean ratio exceeds
    max_slowdown, faster likewise below its inverse. A solver with one timed cell tests its repetitions."""
    solver_of = base.loc[ratios.index, "solver"]
    groups = [(solver, np.log(group.to_numpy(float))) for solver, group in ratios.groupby(solver_of)]
    tests = [paired_log_ratio_test(logs) for _, logs in groups]
    adjusted = [holm([None if t is None else t[side] for t in tests]) for side in (0, 1)]
    findings = []
    for i, (solver, logs) in enumerate(groups):
        effect = float(np.exp(logs.mean()))
        for side, regression, beyond in ((0, True, effect > thresholds.max_slowdown),
                                         (1, False, effect < 1 / thresholds.max_slowdown)):
            p = adjusted[side][i]
            if p is not None and p < thresholds.alpha and beyond:
                detail = (f"{effect:.2f}x the baseline revision's solve time, timed in this run over {len(logs)} "
                          f"cells (paired t-test p={p:.2g} after Holm over {len(groups)} solvers, alpha "
                          f"{thresholds.alpha:g}, limit {thresholds.max_slowdown:g}x)")
                findings.append(Finding("speed", solver, regression, f"{len(logs)} cells", [], 1.0, effect,
                                        effect - 1, detail))
    return findings


def run_checks(base, cur, thresholds, timings=None):
    """Every check's findings (status, quality, stochastic, cost, speed), and the speed ratios and seed
    statistics they were computed from (computed once, also for the summary). With `timings` (a same-machine
    A/B) speed comes from it, else from the two stores' calibrated times."""
    seeds = seed_tests(base, cur, thresholds)
    if timings is None:
        ratios = speed_ratios(base, cur)
        speed = check_speed(base, ratios, thresholds)
    else:
        ratios = ab_ratios(timings)
        speed = check_speed_ab(base, ratios, thresholds)
    findings = [*check_status(base, cur, thresholds), *check_quality(base, cur, thresholds),
                *check_stochastic(seeds, thresholds), *check_cost(base, cur, thresholds), *speed]
    return findings, ratios, seeds
