"""Compare two results stores cell by cell (matched by content key): regressions, improvements, gaps."""
from dataclasses import dataclass, field

import numpy as np

from roverbench.bench.compare.checks import describe_cell, run_checks
from roverbench.bench.compare.store import load_runs
from roverbench.bench.compare.thresholds import Thresholds
from roverbench.bench.results.contract import StoreError

CHECK_NAMES = ("quality", "status", "cost", "speed")
# Speed is gated only from a same-machine A/B (ab.py: both revisions timed in this run, interleaved); the
# baseline store's own times were taken in another run, on another day, and the noise between two such runs on
# a shared machine is wider than any useful limit, so without an A/B they are reported, never failed.
GATED = ("quality", "status", "cost")
DEFAULTS = Thresholds()


@dataclass
class Comparison:
    """Everything compare found; `exit_code` is 1 when a gated check regressed (or, with `fail_on_missing`, a
    baseline cell is missing in current), else 0. `speed` holds the speed findings; `timing` says where they
    come from (an A/B, gated, or the stores' own times, reported only)."""
    baseline_dir: str
    current_dir: str
    thresholds: Thresholds
    counts: dict
    solvers: list
    overall: dict
    regressions: list = field(default_factory=list)
    improvements: list = field(default_factory=list)
    missing_in_current: list = field(default_factory=list)
    new_in_current: list = field(default_factory=list)
    speed: list = field(default_factory=list)
    timing: str = ""
    fail_on_missing: bool = False

    @property
    def uncompared(self):
        """Solvers both stores ran of which no cell matched (new keys: another version, other options)."""
        matched = {row["solver"] for row in self.solvers}
        missing = {entry["solver"] for entry in self.missing_in_current}
        return sorted(missing & {entry["solver"] for entry in self.new_in_current} - matched)

    @property
    def failures(self):
        """Regressions, solvers of which nothing was compared, and the baseline cells missing in current when
        `fail_on_missing`."""
        return (len(self.regressions) + len(self.uncompared)
                + self.fail_on_missing * len(self.missing_in_current))

    @property
    def exit_code(self):
        return 1 if self.failures else 0


def _cells(runs, keys):
    """Readable entries (key, solver, cell) for the given keys of a runs table, sorted by solver and key."""
    rows = runs.loc[sorted(keys)]
    return sorted(({"key": key, "solver": row["solver"], "cell": describe_cell(row)}
                   for key, row in rows.iterrows()), key=lambda entry: (entry["solver"], entry["key"]))


def _summary(name, stochastic, matched, findings, ratios, seed_tests, speed_gated=False):
    """One summary row: matched cells, regressions/improvements per check, speed ratio (the geometric mean of
    an A/B's cells, else the median calibrated ratio), seed statistics (per test of a stochastic solver: the
    one-sided effects, Holm-adjusted p-values, success rates)."""
    row = {"solver": name, "stochastic": stochastic, "matched": matched}
    for check in CHECK_NAMES:
        row[f"{check}_worse"] = sum(f.regression and f.check == check for f in findings)
        row[f"{check}_better"] = sum(not f.regression and f.check == check for f in findings)
    row["regressed"] = any(f.regression and (f.check in GATED or speed_gated) for f in findings)
    if not len(ratios):
        row["speed_ratio"] = None
    else:
        row["speed_ratio"] = float(np.exp(np.log(ratios).mean())) if speed_gated else float(ratios.median())
    row["speed_cells"] = len(ratios)
    if seed_tests is not None:
        row["seeds"] = {test.name: {"worse": test.effects[0], "better": test.effects[1], "p_worse": test.adjusted[0],
                                    "p_better": test.adjusted[1], "before": test.before, "after": test.after}
                        for test in seed_tests.values()}
    return row


def compare_runs(base_runs, cur_runs, thresholds=DEFAULTS, baseline_dir="", current_dir="",
                 fail_on_missing=False, timings=None, timing=""):
    """Match two runs tables on `key` and run every check on the matched cells; `timings` (ab.time_sides of
    the matched cells) gate speed, `timing` says how speed was measured."""
    common = base_runs.index.intersection(cur_runs.index).sort_values()
    if common.empty:
        raise StoreError(f"{baseline_dir or 'baseline'} and {current_dir or 'current'} have no cell in common")
    base, cur = base_runs.loc[common], cur_runs.loc[common]
    findings, ratios, seeds = run_checks(base, cur, thresholds, timings)
    gated = [f for f in findings if f.check in GATED or (f.check == "speed" and timings is not None)]
    solvers = []
    for name in sorted(base["solver"].unique()):
        mask = base["solver"] == name
        solvers.append(_summary(name, bool(base.loc[mask, "stochastic"].iloc[0]), int(mask.sum()),
                                [f for f in findings if f.solver == name],
                                ratios[mask.reindex(ratios.index)], seeds.get(name), timings is not None))
    overall = _summary("overall", None, len(common), findings, ratios, None, timings is not None)
    return Comparison(
        baseline_dir, current_dir, thresholds,
        counts={"baseline": len(base_runs), "current": len(cur_runs), "matched": len(common)},
        solvers=solvers, overall=overall,
        regressions=[f for f in gated if f.regression],
        improvements=[f for f in gated if not f.regression],
        missing_in_current=_cells(base_runs, base_runs.index.difference(cur_runs.index)),
        new_in_current=_cells(cur_runs, cur_runs.index.difference(base_runs.index)),
        speed=[f for f in findings if f.check == "speed"], timing=timing or _REPORTED, fail_on_missing=fail_on_missing)


_REPORTED = "reported, never gated: the baseline was timed in another run, not beside this one"


ACROSS_VERSIONS = ["problem_key", "solver", "budget", "seed", "gradient"]    # a cell but for the plugin version


def across_versions(runs):
    """The runs keyed by what a cell is apart from its plugin's version (and the charges version), so that two
    versions of one solver pair cell by cell; a store holding several versions keeps each pair's latest row."""
    runs = runs.assign(key=runs[ACROSS_VERSIONS].astype(str).agg("|".join, axis=1))
    ordered = runs.sort_values("started_at", kind="stable") if "started_at" in runs else runs
    latest = ordered.drop_duplicates("key", keep="last")
    return latest.set_index("key", drop=False)


def compare_dirs(baseline_dir, current_dir, thresholds=DEFAULTS, fail_on_missing=False, ab=None, versions=False):
    """Load both stores (StoreError on bad input) and compare them; `ab` (a dict of ab.ab_timings keywords, or
    None) times the baseline's revision and the candidate in this run, so that speed is gated. An A/B that
    cannot run says why, and speed is reported only. `versions` pairs cells across plugin versions."""
    base_runs, cur_runs = load_runs(baseline_dir), load_runs(current_dir)
    if versions:
        base_runs, cur_runs = across_versions(base_runs), across_versions(cur_runs)
    timings, timing = None, ""
    if ab is not None:
        from roverbench.bench.compare import ab as ab_lib
        from roverbench.bench.results.contract import read_meta

        matched = base_runs.loc[base_runs.index.intersection(cur_runs.index)]
        try:
            meta = read_meta(baseline_dir)
            revision = ab_lib.resolve(ab.get("revision") or ab_lib.baseline_revision(meta))
            timings = ab_lib.ab_timings(matched, meta, **{**ab, "revision": revision})
            timing = (f"A/B, gated: the baseline revision {revision[:10]} and this checkout timed in this run on "
                      f"{timings['key'].nunique()} cells x {timings['repetition'].nunique()} repetitions, interleaved")
        except ab_lib.ABError as exc:
            timing = f"reported, never gated: no A/B ({exc})"
    return compare_runs(base_runs, cur_runs, thresholds, str(baseline_dir), str(current_dir), fail_on_missing,
                        timings, timing)
