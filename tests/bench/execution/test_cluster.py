"""A Dask scheduler that cannot be reached, and a real cluster whose workers do not all run the client's code."""
import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from roverbench import solvers
from roverbench.bench.cli import main as cli
from support.harness import runs
from support.hostile import grid_config, install_hostile_plugins


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_unreachable_scheduler_is_one_line_and_exit_2_within_the_connect_timeout(tmp_path, capsys):
    config = grid_config(tmp_path / "grid.toml", ["sqp"])
    address = f"tcp://127.0.0.1:{_free_port()}"
    start = time.monotonic()
    code = cli.main(["run", str(config), "--out", str(tmp_path / "store"), "--executor", "dask",
                     "--scheduler", address, "--connect-timeout", "1.5"])
    elapsed = time.monotonic() - start
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith(f"roverbench: error: cannot reach the Dask scheduler {address} within 1.5 s")
    assert 1.5 <= elapsed < 6.0
    assert not (tmp_path / "store").exists()
    assert cli.main(["run", str(config), "--executor", "dask", "--connect-timeout", "0"]) == 2


def _start(args, env, log):
    return subprocess.Popen([str(Path(sys.executable).parent / "dask"), *args], env=env, stdout=log,
                            stderr=subprocess.STDOUT, start_new_session=True)


@pytest.mark.slow
def test_a_worker_started_before_a_plugin_existed_is_refused_and_the_grid_runs_on_the_other(tmp_path, monkeypatch,
                                                                                         capsys):
    """A real `dask scheduler` and two `dask worker`s on loopback; the plugin is installed after one started."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    scheduler_file = tmp_path / "scheduler.json"
    logs = open(tmp_path / "cluster.log", "w")
    common = ["--host", "127.0.0.1", "--dashboard-address", "127.0.0.1:0"]
    processes = [_start(["scheduler", "--scheduler-file", str(scheduler_file), "--port", "0", *common], env, logs)]
    try:
        while not scheduler_file.exists():
            time.sleep(0.1)
        worker = ["worker", "--scheduler-file", str(scheduler_file), "--nworkers", "1", "--nthreads", "1", *common]
        processes.append(_start(worker, env, logs))                            # without the plugin
        install_hostile_plugins(tmp_path / "hostile", monkeypatch)
        processes.append(_start(worker, os.environ.copy(), logs))              # with it
        address = json.loads(scheduler_file.read_text())["address"]
        config = grid_config(tmp_path / "grid.toml", ["t-slowstart[seconds=0.0]", "sqp"], n=[3, 4])
        code = cli.main(["run", str(config), "--out", str(tmp_path / "store"), "--executor", "dask",
                         "--scheduler", address])
        err = capsys.readouterr().err
        assert code == 0, err
        refused = [line for line in err.splitlines() if line.startswith("roverbench: refused Dask worker")]
        missing = "; ".join(f"plugin {name} missing on the worker" for name in ("t-slowstart", "t-chaos", "t-hog",
                                                                                  "t-import"))
        hostile = [name for name in solvers.available() if name.startswith("t-")]    # what the second one has
        others = len(hostile) - 4                   # the grid's plugin first, then three more, then a count
        assert len(refused) == 1 and refused[0].endswith(f": {missing}; and {others} more")
        rows = runs(tmp_path / "store")
        assert len(rows) == 4 and (rows.status == "converged").all()
        assert rows[rows.solver != "sqp"].message.nunique() == 1                 # one worker (pid) ran them all
    finally:
        for process in reversed(processes):
            process.terminate()
            process.wait(20)
        logs.close()
