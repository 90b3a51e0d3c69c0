"""Render a Comparison as a readable report or as JSON."""
import json
from dataclasses import asdict

from roverbench.bench.cli.common import to_jsonable
from roverbench.bench.compare.checks import SOLVER_SPEED_CELLS

LIST_LIMIT = 50  # cells listed per section in the text report; --json lists them all
COUNTED = ("quality", "status", "cost")  # shown as worse/better counts; speed is shown as its median ratio


def _pair(row, check):
    return f"{row[f'{check}_worse']}/{row[f'{check}_better']}"


def _solver_line(row, width, ab):
    kind = {True: "stoch", False: "det", None: ""}[row["stochastic"]]
    ungated = row["stochastic"] is not None and row["speed_cells"] < SOLVER_SPEED_CELLS and not ab
    ratio = "-" if row["speed_ratio"] is None else f"{row['speed_ratio']:.2f}x"
    speed = f"{ratio:>7}{'*' if ungated else ' '}"
    seeds = _seeds(row["seeds"]) if "seeds" in row else "-"
    verdict = "REGRESSED" if row["regressed"] else "ok"
    cells = " ".join(f"{_pair(row, check):>8}" for check in COUNTED)
    return (f"{row['solver']:<{width}} {kind:<5} {row['matched']:>5} {cells} {speed} {seeds:>34}  {verdict}")


def _p(value):
    return "-" if value is None else f"{value:.2g}"


def _seeds(tests):
    """Mission-time shift (the larger one-sided effect, signed) and success rates, each with Holm's p (worse)."""
    parts = []
    if "mission time" in tests:
        time = tests["mission time"]
        shift = time["worse"] if time["worse"] >= time["better"] else -time["better"]
        parts.append(f"{shift:+.2%} p={_p(time['p_worse'])}")
    if "success rate" in tests:
        success = tests["success rate"]
        parts.append(f"{success['before']:.0%}->{success['after']:.0%} p={_p(success['p_worse'])}")
    return " | ".join(parts) or "-"


def _section(title, entries, line):
    if not entries:
        return []
    shown = [f"  {line(entry)}" for entry in entries[:LIST_LIMIT]]
    more = [f"  ... and {len(entries) - LIST_LIMIT} more (see --json)"] if len(entries) > LIST_LIMIT else []
    return [f"{title} ({len(entries)}):"] + shown + more + [""]


def _finding_line(finding):
    keys = f" [key {', '.join(finding.keys)}]" if finding.keys else ""
    return f"{finding.check:<8} {finding.solver}  {finding.cell}{keys}: {finding.detail}"


def _cell_line(entry):
    return f"{entry['key']}  {entry['solver']}  {entry['cell']}"


def render_text(comparison):
    """A table per solver (worse/better counts per check, speed ratio, seed shift) and the named cells."""
    c, t = comparison.counts, comparison.thresholds
    width = max(len(row["solver"]) for row in comparison.solvers + [comparison.overall])
    lines = [f"roverbench compare: baseline {comparison.baseline_dir} ({c['baseline']} cells) vs current "
             f"{comparison.current_dir} ({c['current']} cells): {c['matched']} matched",
             f"thresholds: rtol-time {t.rtol_time:g}, rtol-evals {t.rtol_evals:g}, max-slowdown "
             f"{t.max_slowdown:g}x; stochastic: alpha {t.alpha:g} after Holm, min effect {t.min_effect:g}, "
             f"success within tau {t.success_tau:g} of f_L"
             + "; missing baseline cells fail" * comparison.fail_on_missing,
             "", f"{'solver':<{width}} {'kind':<5} {'cells':>5} "
             + " ".join(f"{name:>8}" for name in COUNTED) + f" {'speed':>7}  {'seeds: time shift, p | success, p':>34}"
             + "  verdict",
             f"{'':<{width}} {'':<5} {'':>5} {'(cells worse/better)':>26} {'(ratio)':>7}"]
    ab = comparison.timing.startswith("A/B")
    lines += [_solver_line(row, width, ab) for row in comparison.solvers]
    lines += [_solver_line(comparison.overall, width, ab)]
    if not ab and any(row["speed_cells"] < SOLVER_SPEED_CELLS for row in comparison.solvers):
        lines.append(f"* speed over fewer than {SOLVER_SPEED_CELLS} timed cells")
    lines.append(f"speed: {comparison.timing}")
    lines.append("")
    lines += _section("REGRESSIONS", comparison.regressions, _finding_line)
    lines += _section("improvements", comparison.improvements, _finding_line)
    if not ab:
        lines += _section("speed, reported (not gated)", comparison.speed, _finding_line)
    lines += _section("missing in current (baseline only)", comparison.missing_in_current, _cell_line)
    lines += _section("new in current (not in baseline)", comparison.new_in_current, _cell_line)
    lines.append(_verdict(comparison))
    return "\n".join(lines)


def _verdict(comparison):
    n, missing = len(comparison.regressions), len(comparison.missing_in_current)
    reasons = [f"{n} regression{'s' * (n != 1)}"] * bool(n)
    reasons += [f"nothing compared for {solver} (its cells have new keys: another version? --across-versions pairs "
                "them)" for solver in comparison.uncompared]
    reasons += [f"{missing} baseline cell{'s' * (missing != 1)} missing"] * bool(comparison.fail_on_missing and missing)
    return f"verdict: REGRESSED ({', '.join(reasons)})" if reasons else "verdict: clean"


def render_json(comparison):
    """The whole comparison as JSON, with `verdict` and `exit_code` on top."""
    document = {"verdict": "regressed" if comparison.exit_code else "clean", "exit_code": comparison.exit_code,
                **asdict(comparison)}
    return json.dumps(to_jsonable(document), indent=2, allow_nan=False)


