"""Local workers are forked from one preloaded forkserver: they take the client's sys.path and environment as
they are when the run starts, share the forkserver's single calibration timing (replacements too), and die
with the client."""
import importlib.util
import multiprocessing.forkserver
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest

from roverbench import solvers
from roverbench.bench import run as run_lib
from roverbench.bench.execution import local as executors
from support.harness import install_plugin_package, python, write_config
from support.hostile import grid_config
from support.processes import alive, descendants

PROBE = textwrap.dedent('''
    """A plugin that reports its process and one environment variable."""
    import os
    import time

    from roverbench.solvers import Plugin, SolverResult


    def _probe(objective, options, seed):
        time.sleep(0.3)                 # long enough for both workers to take a cell
        y = objective.x0
        return SolverResult(y=y, mission_time=objective.f(y), success=True, nit=1,
                            message=f"{os.environ.get('ROVERBENCH_TEST_PROBE')} {os.getpid()}")


    def _crash(objective, options, seed):
        if objective.max_evals != 30:   # not in its warm-up solve
            os._exit(9)
        y = objective.x0
        return SolverResult(y=y, mission_time=objective.f(y), success=True, nit=1)


    PLUGINS = [Plugin("t-probe", "test", _probe, uses_gradient=False, handles_bounds=True, stochastic=True,
                      options={}),
               Plugin("t-die", "test", _crash, uses_gradient=False, handles_bounds=True, stochastic=False,
                      options={})]
''')


@pytest.fixture
def probe(tmp_path, monkeypatch):
    """The probe plugins, installed after the forkserver started (as `roverbench run` starts it first), and
    forgotten after the test."""
    executors.start_forkserver()
    install_plugin_package(tmp_path / "probe", monkeypatch, "rbprobe", PROBE, "probe")
    monkeypatch.setenv("ROVERBENCH_TEST_PROBE", "adopted")
    yield
    monkeypatch.undo()
    sys.modules.pop("rbprobe", None)
    solvers.refresh()


def test_workers_take_the_clients_path_and_environment_and_share_one_calibration(tmp_path, probe):
    config = write_config(tmp_path / "grid.toml", ["t-probe", "t-die"], repetitions=4)
    run_lib.run(config, out=tmp_path / "store", workers=2)
    rows = pd.read_parquet(tmp_path / "store" / "runs")
    probes = rows[rows.solver == "t-probe"]
    assert len(probes) == 4 and (probes.status == "converged").all()
    words = probes.message.str.split()
    assert set(words.str[0]) == {"adopted"} and words.str[1].nunique() == 2      # both workers ran cells
    died = rows[rows.solver == "t-die"]
    assert len(died) == 1 and died.status.iloc[0] == "error" and "exit code 9" in died.message.iloc[0]
    assert rows.calibration.nunique() == 1 and rows.calibration.iloc[0] > 0      # replacements included


def test_a_killed_client_takes_its_forkserver_and_a_busy_worker_with_it(tmp_path, hostile):
    config = grid_config(tmp_path / "stall.toml", ["t-stall"], timeout=60.0)
    mark = tmp_path / "stalled"
    parent = subprocess.Popen([python(), "-m", "roverbench.bench.cli.main", "run", str(config), "--out",
                               str(tmp_path / "store"), "--workers", "1"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, env={**os.environ, "ROVERBENCH_TEST_STALL_MARK": str(mark)})
    deadline, family = time.monotonic() + 60, set()
    while time.monotonic() < deadline and (len(family) < 2 or not mark.exists()):  # forkserver, worker, its cell
        family |= descendants(parent.pid)
        time.sleep(0.1)
    family |= descendants(parent.pid)
    os.kill(parent.pid, signal.SIGKILL)
    parent.wait(10)
    deadline = time.monotonic() + 10
    while alive(family) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert len(family) >= 2 and not alive(family)


def test_a_failing_forkserver_falls_back_to_spawned_workers(tmp_path, monkeypatch, capsys):
    def broken(fds):
        raise EOFError("the forkserver is gone")
    monkeypatch.setattr(multiprocessing.forkserver, "connect_to_new_process", broken)
    config = write_config(tmp_path / "grid.toml", ["active-set", "sqp"])
    run_lib.run(config, out=tmp_path / "store", workers=2)
    rows = pd.read_parquet(tmp_path / "store" / "runs")
    assert len(rows) == 2 and rows.status.isin(["converged", "budget"]).all()
    expected = "the forkserver failed (EOFError: the forkserver is gone); spawning workers instead"
    assert expected in capsys.readouterr().err


def test_the_preload_reads_the_variable_the_client_sets():
    source = Path(importlib.util.find_spec("roverbench.bench.execution.preload").origin).read_text()
    assert f'PRELOAD_PATH = "{executors.PRELOAD_PATH}"' in source


CHILD = """import math
from roverbench.bench.execution import calibration
from roverbench.bench.execution import worker
{patch}
value = worker._calibrate_in_child()()
print(value if math.isnan(value) else value / calibration.measure())
"""


def test_the_preload_times_the_calibration_in_a_child_and_gets_nan_when_the_child_fails():
    """The child times the same kernel as the parent (to this shared machine's noise: least CPU times of one
    process came out 26-56 ms within minutes here); a child that fails gives NaN, so the preload measures in
    its own process instead."""
    ratio, failed = (float(subprocess.run([sys.executable, "-c", CHILD.format(patch=patch)], capture_output=True,
                                          text=True, check=True, timeout=120).stdout.split()[-1])
                     for patch in ("", "calibration.measure = lambda: 1 / 0"))
    assert 0.5 < ratio < 2.0 and failed != failed
