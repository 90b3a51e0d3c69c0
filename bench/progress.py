"""The progress line on stderr (counts, failures, cells/s, an ETA learnt from the job times seen so far) and the
per-solver summary table."""
import math
import sys
import time

import numpy as np

from roverbench.bench.results.contract import FAILED


class Progress:
    """Redrawn in place on a terminal, one line every `every` seconds otherwise. The ETA is the pending jobs'
    cost estimates (grid.expand's, which include the budget) times each solver's measured seconds per unit of
    estimate so far (every solver's together until its own first cell ends), over the worker slots. On a cluster
    the line ends with its workers by state (`workers`: a callable returning that text)."""

    def __init__(self, cells, skipped=0, references=(), stream=None, every=None, slots=1, workers=None):
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.every = every if every is not None else (0.25 if self.tty else 10.0)
        self.total, self.skipped, self.references = len(cells), skipped, len(references)
        self.pending = {job.key: job for job in [*cells, *references]}
        self.slots = max(1, slots)
        self.workers = workers          # a callable saying which workers are alive (a cluster's), or None
        self.rates = {}                 # solver (or "reference") -> [seconds, cost estimate] of its finished jobs
        self.done = self.failures = self.references_done = 0
        self.start = self._last = time.monotonic()

    def update(self, job, status=None, seconds=None):
        """Count a finished cell (with its status) or reference job (status None), and its own time."""
        self.pending.pop(job.key, None)
        if seconds is not None and math.isfinite(seconds):
            measured = self.rates.setdefault(_kind(job), [0.0, 0.0])
            measured[0] += seconds
            measured[1] += job.cost
        if status is None:
            self.references_done += 1
            return
        self.done += 1
        self.failures += status in FAILED

    def eta(self):
        """Seconds left: each pending job's estimate at its solver's measured rate, over the slots (NaN before
        any job time is known)."""
        seconds, cost = (sum(part) for part in zip(*self.rates.values())) if self.rates else (0.0, 0.0)
        if cost <= 0:
            return math.nan
        overall = seconds / cost

        def rate(job):
            own = self.rates.get(_kind(job))
            return own[0] / own[1] if own and own[1] > 0 else overall
        return sum(job.cost * rate(job) for job in self.pending.values()) / self.slots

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
        pct = 100.0 * self.done / self.total if self.total else 100.0
        skipped = f", {self.skipped} stored" if self.skipped else ""
        refs = f", references {self.references_done}/{self.references}" if self.references else ""
        speed = f"{self.done / elapsed:.1f} cells/s  " if self.done and elapsed > 0 else "starting workers  "
        alive = f"  {self.workers()}" if self.workers else ""
        return (f"[{self.done}/{self.total} cells {pct:3.0f}%{skipped}{refs}] failures {self.failures}  "
                f"{speed}elapsed {_clock(elapsed)}  ETA {_clock(self.eta())}{alive}")

    def finish(self):
        self.draw(force=True)
        if self.tty:
            self.stream.write("\n")


def _kind(job):
    """Whose rate a job's time teaches: its solver, or the harness's job kind (reference, grad-cost)."""
    return getattr(job, "solver", None) or job.kind


def summary_table(rows, only=None):
    """Per solver of a runs table (pyarrow; `only`: the rows of these keys): cells, failures (error, timeout,
    infeasible), median improvement [s and %] over the cells with a feasible point, median wall time [s]. Read
    through Python lists: building a pyarrow array from them would import pandas (0.5 s of a rerun)."""
    kept = np.array([only is None or key in only for key in rows.column("key").to_pylist()], dtype=bool)
    solvers = np.array(rows.column("solver").to_pylist(), dtype=object)
    failed = np.isin(np.array(rows.column("status").to_pylist(), dtype=object), list(FAILED))
    improvement, percent, wall = (_floats(rows, name) for name in ("improvement", "improvement_pct", "wall_time"))
    header = f"{'solver':<28} {'cells':>6} {'failures':>8} {'improvement [s]':>16} {'[%]':>7} {'wall [s]':>9}"
    lines = ["medians per solver over its cells (failures: error, timeout or infeasible)", header, "-" * len(header)]
    for solver in sorted(set(solvers[kept])):
        group = kept & (solvers == solver)
        ok = group & ~failed
        lines.append(f"{solver:<28} {group.sum():>6} {group.sum() - ok.sum():>8} {_median(improvement[ok]):>16.3f} "
                     f"{_median(percent[ok]):>7.3f} {_median(wall[group]):>9.4f}")
    return "\n".join(lines)


def _floats(rows, name):
    """A column as floats, nulls as NaN."""
    return np.array([math.nan if v is None else v for v in rows.column(name).to_pylist()], dtype=float)


def _median(values):
    """The median of the values that are not NaN (NaN when none is)."""
    values = values[~np.isnan(values)]
    return float(np.median(values)) if values.size else math.nan


def _clock(seconds):
    if not math.isfinite(seconds):
        return "--:--"
    minutes, secs = divmod(int(round(seconds)), 60)
    return f"{minutes:d}:{secs:02d}"
