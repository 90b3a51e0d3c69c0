"""The checks of `compare`: each reads matched baseline/current rows and names what got worse or better."""
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from roverbench.bench.compare_stats import median_shift, stratified_rank_test
from roverbench.bench.status import COMPLETED

# Status severity: moving right is a regression, moving left an improvement.
STATUS_RANK = {"converged": 0, "budget": 1, "infeasible": 2, "timeout": 3, "error": 3}
SOLVER_SPEED_CELLS = 8  # a solver's own speed is gated from this many timed cells; the overall median always
INSTANCE = ["problem", "problem_params", "terrain_seed", "n", "m", "gradient", "budget"]


class ThresholdError(ValueError):
    """A compare tolerance out of its range."""


@dataclass(frozen=True)
class Thresholds:
    """What counts as a change: relative mission time, evaluation counts, speed, and the stochastic test."""
    rtol_time: float = 1e-6
    rtol_evals: float = 0.05
    max_slowdown: float = 1.5
    alpha: float = 0.01
    min_effect: float = 0.01

    def __post_init__(self):
        if min(self.rtol_time, self.rtol_evals, self.min_effect) < 0:
            raise ThresholdError("rtol-time, rtol-evals and min-effect must be >= 0")
        if self.max_slowdown < 1:
            raise ThresholdError(f"max-slowdown must be >= 1, got {self.max_slowdown:g}")
        if not 0 < self.alpha < 1:
            raise ThresholdError(f"alpha must be in (0, 1), got {self.alpha:g}")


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


def stochastic_quality(base, cur):
    """Per stochastic solver: (p_worse, p_better, mean instance median shift, {instance: shift})."""
    stochastic = base["stochastic"].astype(bool)
    results = {}
    for solver in sorted(base.loc[stochastic, "solver"].unique()):
        rows = base.index[stochastic & (base["solver"] == solver)]
        strata, shifts = [], {}
        for _, keys in base.loc[rows].groupby(INSTANCE, dropna=False).groups.items():
            before = base.loc[keys, "mission_time"].dropna().to_numpy()
            after = cur.loc[keys, "mission_time"].dropna().to_numpy()
            if len(before) and len(after):
                strata.append((before, after))
                shifts[describe_instance(base.loc[keys[0]])] = median_shift(before, after)
        if strata:
            p_worse, p_better = stratified_rank_test(strata)
            results[solver] = (p_worse, p_better, float(np.mean(list(shifts.values()))), shifts)
    return results


def check_stochastic(seeds, thresholds):
    """Stochastic solvers whose mission-time distribution over seeds (`stochastic_quality`) moved:
    significant and large enough."""
    findings = []
    for solver, (p_worse, p_better, shift, shifts) in seeds.items():
        worse = p_worse < thresholds.alpha and shift > thresholds.min_effect
        better = p_better < thresholds.alpha and shift < -thresholds.min_effect
        if worse or better:
            ranked = sorted(shifts.items(), key=lambda item: item[1], reverse=worse)[:3]
            named = ", ".join(f"{name} {value:+.2%}" for name, value in ranked)
            p_value = p_worse if worse else p_better
            detail = (f"median mission time over seeds {shift:+.2%} on average over {len(shifts)} instances "
                      f"(stratified rank test p={p_value:.2g}, alpha {thresholds.alpha:g}, "
                      f"min effect {thresholds.min_effect:.0%}); most: {named}")
            findings.append(Finding("quality", solver, worse, f"{len(shifts)} instances", [], None, None,
                                    shift, detail))
    return findings


def run_checks(base, cur, thresholds):
    """Every check's findings (status, quality, stochastic, cost, speed), and the speed ratios and seed
    statistics they were computed from (computed once, also for the summary)."""
    ratios, seeds = speed_ratios(base, cur), stochastic_quality(base, cur)
    findings = [*check_status(base, cur, thresholds), *check_quality(base, cur, thresholds),
                *check_stochastic(seeds, thresholds), *check_cost(base, cur, thresholds),
                *check_speed(base, ratios, thresholds)]
    return findings, ratios, seeds
