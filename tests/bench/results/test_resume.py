"""k cells give k rows, each exactly once, across a run SIGKILLed mid-grid (a worker, then the parent) and resumed."""
import io
import os
import signal
import subprocess
import time
from pathlib import Path

import pandas as pd
import pytest

from roverbench.bench import run as run_lib
from roverbench.bench.grid import config as config_lib
from roverbench.bench.grid import expand as grid_lib
from support.harness import install_plugin_package, python, runs, write_config

CELLS = 30


def _children(pid):
    """Child processes of pid, by /proc."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            if int(stat.read_text().rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(stat.parent.name))
        except (OSError, ValueError):
            continue
    return found


def _workers(pid):
    """Worker processes of a run: the children of the forkserver its parent started."""
    return [worker for child in _children(pid) for worker in _children(child)]


def _run(config, store, *extra):
    return [python(), "-m", "roverbench.bench.cli.main", "run", str(config), "--out", str(store), *extra]


@pytest.mark.slow   # subprocesses killed mid-run; test_store's forced rerun killed at any moment is the fast check
def test_killed_run_resumes_to_every_cell_exactly_once(tmp_path, plugins):
    # 30 cells of 0.2 s on 2 workers: about 3 s of work, killed after the first committed batch (~2 s)
    config = write_config(tmp_path / "naps.toml", ["t-nap[seconds=0.2]"], repetitions=CELLS)
    store = tmp_path / "store"
    expected = {c.key for c in grid_lib.expand(config_lib.load(config)).cells}
    assert len(expected) == CELLS

    parent = subprocess.Popen(_run(config, store), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              env=os.environ.copy())
    deadline = time.monotonic() + 60
    while not list((store / "runs").glob("part-*.parquet")) and time.monotonic() < deadline:
        time.sleep(0.05)
    workers = _workers(parent.pid)
    assert workers, "no worker processes found"
    os.kill(workers[0], signal.SIGKILL)
    time.sleep(0.3)
    os.kill(parent.pid, signal.SIGKILL)
    parent.wait(10)
    partial = runs(store)
    assert 0 < len(partial) < CELLS and partial.key.is_unique

    done = subprocess.run(_run(config, store), capture_output=True, text=True, timeout=120, env=os.environ.copy())
    assert done.returncode == 0, done.stderr
    rows = runs(store)
    assert len(rows) == CELLS and set(rows.key) == expected
    assert rows.status.isin(["converged", "budget"]).all()
    traces = pd.read_parquet(store / "traces")
    assert len(traces) == CELLS and set(traces.key) == expected      # one trace point (the start) per cell

    forced = subprocess.run(_run(config, store, "--force"), capture_output=True, text=True, timeout=120,
                            env=os.environ.copy())
    assert forced.returncode == 0, forced.stderr
    rows = runs(store)
    assert len(rows) == CELLS and set(rows.key) == expected
    assert len(pd.read_parquet(store / "traces")) == CELLS
    assert "ran 30 of 30 cells" in forced.stdout


STEPPER = """
import numpy as np
from roverbench.solvers import Plugin, SolverResult

STEP = {step}


def _solve(objective, options, seed):
    y = objective.x0 + STEP
    return SolverResult(y, objective.f(y), True, "one step", 1)


PLUGINS = [Plugin("t-stepper", "test", _solve, uses_gradient=False, handles_bounds=True, version="1")]
"""


def test_stored_cells_of_another_plugin_source_are_stale_and_older_rows_kept():
    grid = grid_lib.expand(config_lib.parse('n = [3, 4]\nsolvers = ["sqp"]\nreference = false\n'
                                            '[[problems]]\nsource = "gaussian"\n'))
    first, second = grid.cells
    stored = {first.key: "0" * 16, second.key: None}        # key -> the source hash its row records
    stream = io.StringIO()
    assert run_lib._stale(stored, grid, False, stream) == {first.key}
    assert stream.getvalue().splitlines() == [
        "roverbench: 1 stored cells of sqp ran another source of its module under the same version: running "
        "them again (--keep-stale keeps them)",
        "roverbench: warning: 1 stored cells predate source hashes: kept (--force reruns them)"]
    assert run_lib._stale({first.key: first.solver_source}, grid, False, stream) == set()


@pytest.mark.slow   # three CLI runs; the fast test above pins the rule
def test_a_plugin_edited_without_a_version_bump_is_rerun_unless_kept(tmp_path, monkeypatch):
    install_plugin_package(tmp_path / "pkg", monkeypatch, "rbstepper", STEPPER.format(step=1.0), "stepper")
    config = write_config(tmp_path / "grid.toml", ["t-stepper", "sqp"])
    store = tmp_path / "store"

    def rerun(*extra):
        done = subprocess.run(_run(config, store, *extra), capture_output=True, text=True, timeout=120,
                              env=os.environ.copy())
        assert done.returncode == 0, done.stderr
        return done.stderr, runs(store).set_index("solver")
    _, first = rerun()
    (tmp_path / "pkg" / "rbstepper.py").write_text(STEPPER.format(step=-1.0))     # same version, new code
    err, kept = rerun("--keep-stale")
    assert "1 stored cells of t-stepper ran another source of its module under the same version: kept" in err
    assert kept.loc["t-stepper", "mission_time"] == first.loc["t-stepper", "mission_time"]
    err, again = rerun()
    assert "running them again (--keep-stale keeps them)" in err and len(again) == 2
    assert again.loc["t-stepper", "mission_time"] != first.loc["t-stepper", "mission_time"]
    assert again.loc["t-stepper", "solver_source"] != first.loc["t-stepper", "solver_source"]
    assert again.loc["sqp", "started_at"] == first.loc["sqp", "started_at"]      # its cell did not run again
