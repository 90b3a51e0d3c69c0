"""Same-machine timing of two revisions (asv's `continuous`): the baseline revision's code and the candidate's
time the same cells in one run, interleaved in random order, so load that comes and goes hits both alike.

Each side is an interpreter running ab_timer.py against one tree: the candidate is the installed checkout (its
numba cache warm from the run), the baseline a tree made from `git archive` of its revision, arranged as the
package installs (problems/ as roverbench/problems, ...). Both warm up every cell's kernels before any clock.
"""
import json
import os
import random
import shutil
import subprocess
import sys
import tarfile
import tempfile
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from roverbench.bench.results.contract import StoreError

SUBPACKAGES = ("problems", "solvers", "bench", "reports")   # top-level folders installed as roverbench.<name>
CELL_FIELDS = ("key", "problem", "problem_params", "m", "n", "solver", "seed", "budget", "gradient")
REPETITIONS = 5
TIMER = Path(__file__).with_name("ab_timer.py")
THREADS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")


class ABError(StoreError):
    """An A/B that cannot run: no clean baseline revision, no git, or a side whose code fails."""


def repository():
    """The root of the git checkout this code runs from, or None."""
    root = Path(__file__).resolve().parents[2]
    return root if (root / ".git").exists() else None


def resolve(revision):
    """The full commit hash of a revision name (HEAD, a tag, a short hash); ABError when git does not know it."""
    root = repository()
    done = subprocess.run(["git", "-C", str(root), "rev-parse", "--verify", f"{revision}^{{commit}}"],
                          capture_output=True, text=True) if root else None
    if done is None or done.returncode:
        raise ABError(f"no such revision in this checkout: {revision}")
    return done.stdout.strip()


def baseline_revision(meta):
    """The clean commit a baseline store names (meta.json's git), else ABError saying why none can be used."""
    git = meta.get("git") or {}
    if not git.get("commit"):
        raise ABError("the baseline's meta.json names no commit")
    if git.get("dirty"):
        raise ABError(f"the baseline was made from a dirty checkout of {git['commit'][:10]}: regenerate it from "
                      "a clean commit (make baseline)")
    return git["commit"]


def tree_of_revision(revision, into):
    """A directory holding `revision`'s roverbench package as it installs (a `git archive` arranged)."""
    root = repository()
    if root is None:
        raise ABError("not a git checkout: the baseline revision cannot be checked out")
    archive = Path(into) / "source.tar"
    done = subprocess.run(["git", "-C", str(root), "archive", "--format=tar", "-o", str(archive), revision],
                          capture_output=True, text=True)
    if done.returncode:
        raise ABError(f"git archive {revision[:10]} failed: {done.stderr.strip().splitlines()[-1:]}")
    source = Path(into) / "source"
    with tarfile.open(archive) as tar:
        tar.extractall(source, filter="data")
    return arrange(source, Path(into) / "tree")


def arrange(source, tree):
    """Copy a checkout's package folders to tree/roverbench/... the way setuptools' package-dir installs them."""
    package = Path(tree) / "roverbench"
    shutil.copytree(Path(source) / "roverbench", package, ignore=shutil.ignore_patterns("__pycache__"))
    for name in SUBPACKAGES:
        shutil.copytree(Path(source) / name, package / name, ignore=shutil.ignore_patterns("__pycache__", "*.nb?"))
    return Path(tree)


@dataclass
class Side:
    """One revision under timing: its name and the tree its interpreter imports (None: the installed code)."""
    name: str
    tree: Path | None = None


class Timer:
    """A running ab_timer.py for one side: send a cell, read its timing."""

    def __init__(self, side, warmup):
        env = {**os.environ, **dict.fromkeys(THREADS, "1")}
        env.pop("PYTHONPATH", None)
        self.side = side
        self._process = subprocess.Popen([sys.executable, str(TIMER), str(side.tree or "")], stdin=subprocess.PIPE,
                                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                                         cwd=tempfile.gettempdir())
        self._send(warmup)
        self.origin = self._read()["ready"]

    def time(self, cell):
        self._send(cell)
        return self._read()

    def close(self):
        if self._process.poll() is None:
            self._process.stdin.close()
            self._process.wait(30)

    def _send(self, message):
        self._process.stdin.write(json.dumps(message) + "\n")
        self._process.stdin.flush()

    def _read(self):
        line = self._process.stdout.readline()
        if not line:
            error = self._process.stderr.read().strip().splitlines()
            raise ABError(f"the {self.side.name} side's timer failed: {error[-1] if error else 'no output'}")
        return json.loads(line)


def timing_cells(runs):
    """The cells an A/B times: every matched deterministic cell, and the first seed of each stochastic instance
    (seeded, so both sides do the same work), as plain dicts."""
    stochastic = runs["stochastic"].astype(bool)
    first = runs[stochastic].sort_values("seed").drop_duplicates(["solver", "problem_key", "n", "budget",
                                                                  "gradient"])
    chosen = pd.concat([runs[~stochastic], first]).reset_index(drop=True)
    return [{field: _plain(row[field]) for field in CELL_FIELDS} for _, row in chosen.sort_values("key").iterrows()]


def _plain(value):
    return value.item() if hasattr(value, "item") else value


def time_sides(cells, sides, repetitions=REPETITIONS, seed=0):
    """Every cell timed `repetitions` times on each side, the sides in random order per cell and the cells in a
    new random order per repetition: a DataFrame of key, side, repetition, seconds, nfev, mission_time."""
    warmup = list({(c["problem"], c["problem_params"], c["m"], c["n"], c["solver"], c["gradient"]): c
                   for c in cells}.values())
    timers = []
    try:
        timers = [Timer(side, warmup) for side in sides]
        rng, rows = random.Random(seed), []
        for repetition in range(repetitions):
            for cell in rng.sample(cells, len(cells)):
                for timer in rng.sample(timers, len(timers)):
                    rows.append({"key": cell["key"], "side": timer.side.name, "repetition": repetition,
                                 **timer.time(cell)})
        return pd.DataFrame(rows)
    finally:
        for timer in timers:
            timer.close()


def ab_timings(base_runs, meta, repetitions=REPETITIONS, candidate=None, revision=None):
    """Time the matched cells of `base_runs` under the baseline's revision (meta.json's clean commit, or
    `revision`) and the candidate (the installed code, or a tree): the time_sides table."""
    revision = resolve(revision or baseline_revision(meta))
    cells = timing_cells(base_runs)
    with tempfile.TemporaryDirectory(prefix="roverbench-ab-") as tmp:
        baseline = Side("baseline", tree_of_revision(revision, tmp))
        return time_sides(cells, [baseline, candidate or Side("candidate")], repetitions)
