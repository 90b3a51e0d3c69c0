"""The progress line on stderr (counts, failures, cost-weighted ETA) and the per-solver summary table."""
import math
import statistics
import sys
import time

from roverbench.bench.results.contract import FAILED


class Progress:
    """Redrawn in place on a terminal, one line every `every` seconds otherwise."""

    def __init__(self, cells, skipped=0, references=(), stream=None, every=None):
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.every = every if every is not None else (0.25 if self.tty else 10.0)
        self.total, self.skipped, self.references = len(cells), skipped, len(references)
        self.total_cost = sum(j.cost for j in [*cells, *references]) or 1.0
        self.done = self.failures = self.references_done = 0
        self.done_cost = 0.0
        self.start = self._last = time.monotonic()

    def update(self, job, status=None):
        """Count a finished cell (with its status) or reference job (status None)."""
        self.done_cost += job.cost
        if status is None:
            self.references_done += 1
            return
        self.done += 1
        self.failures += status in FAILED

    def draw(self, force=False):
        now = time.monotonic()
        if not force and now - self._last < self.every:
            return
        self._last = now
        line = self.line(now)
        self.stream.write(("\r" + line + "\x1b[K") if self.tty else line + "\n")
        self.stream.flush()

    def line(self, now=None):
        elapsed = (now or time.monotonic()) - self.start
        share = self.done_cost / self.total_cost
        eta = elapsed * (1 - share) / share if share > 0 else math.nan
        pct = 100.0 * self.done / self.total if self.total else 100.0
        skipped = f", {self.skipped} stored" if self.skipped else ""
        refs = f", references {self.references_done}/{self.references}" if self.references else ""
        return (f"[{self.done}/{self.total} cells {pct:3.0f}%{skipped}{refs}] failures {self.failures}  "
                f"elapsed {_clock(elapsed)}  ETA {_clock(eta)}")

    def finish(self):
        self.draw(force=True)
        if self.tty:
            self.stream.write("\n")


def summary_table(rows):
    """Per solver: cells, failures (error, timeout, infeasible), median improvement [s and %] over the cells
    with a feasible point, median wall time [s]."""
    by_solver = {}
    for row in rows:
        by_solver.setdefault(row["solver"], []).append(row)
    header = f"{'solver':<28} {'cells':>6} {'failures':>8} {'improvement [s]':>16} {'[%]':>7} {'wall [s]':>9}"
    lines = ["medians per solver over its cells (failures: error, timeout or infeasible)", header, "-" * len(header)]
    for solver in sorted(by_solver):
        group = by_solver[solver]
        ok = [r for r in group if r["status"] not in FAILED]
        improvement, percent = _median(r["improvement"] for r in ok), _median(r["improvement_pct"] for r in ok)
        lines.append(f"{solver:<28} {len(group):>6} {len(group) - len(ok):>8} {improvement:>16.3f} {percent:>7.3f} "
                     f"{_median(r['wall_time'] for r in group):>9.4f}")
    return "\n".join(lines)


def _median(values):
    values = [v for v in values if v is not None and not math.isnan(v)]
    return statistics.median(values) if values else math.nan


def _clock(seconds):
    if not math.isfinite(seconds):
        return "--:--"
    minutes, secs = divmod(int(round(seconds)), 60)
    return f"{minutes:d}:{secs:02d}"
