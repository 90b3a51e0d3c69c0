"""Soak: hanging, crashing, NaN-returning and memory-hungry cells mixed with real ones, the parent SIGKILLed at a
random moment and the run resumed, on both executors: every cell exactly once, the real ones as in a clean run."""
import io
import os
import random
import signal
import subprocess
import time

import numpy as np
import pandas as pd
import pytest

from roverbench.bench.grid import config as config_lib
from roverbench.bench.grid import expand as grid_lib
from roverbench.bench.results.store import Store
from roverbench.bench.run import run
from support.harness import python, runs
from support.hostile import grid_config
from support.processes import alive, descendants

REAL = ["sqp", "quasi-newton", "sa"]
COLUMNS = ["key", "status", "mission_time", "nfev", "ngev", "nit", "min_speed", "seed", "n"]
EXPECTED = {"ok": {"converged", "budget"}, "hang": {"timeout"}, "crash": {"error"}, "nan": {"error"},
            "hog": {"error"}}
MESSAGE = {"crash": "died", "nan": "non-finite", "hog": "memory limit"}


def _run_and_kill(command, at):
    """Start the run, SIGKILL it `at` s later (unless it ended), check that no process it started survives it."""
    parent = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    start, family = time.monotonic(), set()
    while time.monotonic() - start < at and parent.poll() is None:
        family |= descendants(parent.pid)
        time.sleep(0.05)
    if parent.poll() is None:
        os.kill(parent.pid, signal.SIGKILL)
    parent.wait(10)
    deadline = time.monotonic() + 20
    while alive(family) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not alive(family), "worker processes outlived the killed parent"


@pytest.mark.slow
@pytest.mark.parametrize("executor", ["local", "dask"])
def test_soak_every_cell_once_and_real_cells_as_in_a_clean_run(tmp_path, hostile, executor):
    import rbhostile

    seed = int(os.environ.get("ROVERBENCH_SOAK_SEED", random.SystemRandom().randrange(2**31)))
    rng = random.Random(seed)
    config = grid_config(tmp_path / "soak.toml", [*REAL, "t-chaos"], n=[3, 4], repetitions=8, timeout=6.0,
                         memory="256MiB")
    clean = grid_config(tmp_path / "clean.toml", REAL, n=[3, 4], repetitions=8)
    cells = grid_lib.expand(config_lib.load(config)).cells
    store = tmp_path / "store"
    command = [python(), "-m", "roverbench.bench.cli.main", "run", str(config), "--out", str(store),
               "--executor", executor]

    start = time.monotonic()
    kills = []
    for window in (30.0, 20.0):                  # kill the run, then its resumption, at random moments
        at = rng.uniform(3.0, window)
        _run_and_kill(command, at)
        opened = Store(store).open()                # a killed rerun may leave a replaced row: open() keeps the newest
        partial = opened.read("runs", columns=["key"]).column("key").to_pylist()
        opened.close()
        assert len(set(partial)) == len(partial)
        kills.append((at, len(partial)))
    resumes = []
    for _ in range(3):
        done = subprocess.run(command, capture_output=True, text=True, timeout=600)
        resumes.append((done.returncode, done.stderr.strip().splitlines()[-1:] if done.returncode else ""))
        if done.returncode == 0:
            break
    elapsed = time.monotonic() - start
    assert done.returncode == 0, done.stderr[-2000:]
    print(f"soak {executor}: seed {seed}; " + "; ".join(f"killed at {at:.1f} s with {n} of {len(cells)} cells stored"
                                                        for at, n in kills)
          + f"; resumed to the end in {len(resumes)} run(s) {resumes}; {elapsed:.1f} s in all")

    rows = runs(store)
    assert rows.key.is_unique and set(rows.key) == {c.key for c in cells}          # every cell exactly once
    traces = pd.read_parquet(store / "traces")
    assert set(traces.key) <= set(rows.key)

    chaos = rows[rows.solver == "t-chaos"]
    for row in chaos.itertuples():
        behaviour = rbhostile.chaos_behaviour(row.seed, row.n)
        assert row.status in EXPECTED[behaviour], (behaviour, row.status, row.message)
        assert MESSAGE.get(behaviour, "") in row.message, (behaviour, row.message)
    assert set(chaos.status) == {"converged", "timeout", "error"}

    run(clean, out=tmp_path / "clean", stream=io.StringIO(), out_stream=io.StringIO())
    real = rows[rows.solver.isin(REAL)].sort_values("key").reset_index(drop=True)
    alone = runs(tmp_path / "clean").sort_values("key").reset_index(drop=True)
    pd.testing.assert_frame_equal(real[COLUMNS], alone[COLUMNS], check_dtype=False)
    assert all(np.array_equal(a, b) for a, b in zip(real.y, alone.y))
    real_traces = traces[traces.key.isin(real.key)].sort_values(["key", "nfev"]).reset_index(drop=True)
    clean_traces = pd.read_parquet(tmp_path / "clean" / "traces").sort_values(["key", "nfev"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(real_traces[["key", "nfev", "ngev", "best_mission_time"]],
                                  clean_traces[["key", "nfev", "ngev", "best_mission_time"]], check_dtype=False)
