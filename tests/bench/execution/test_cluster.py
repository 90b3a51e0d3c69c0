"""A Dask scheduler that cannot be reached, and a real cluster whose workers do not all run the client's code or
die mid-cell."""
import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from roverbench import solvers
from roverbench.bench.cli import main as cli
from support.harness import runs
from support.hostile import grid_config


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


@contextlib.contextmanager
def cluster(tmp_path):
    """A real `dask scheduler` on loopback; yields (add_worker(env, nthreads), the scheduler's address)."""
    scheduler_file = tmp_path / "scheduler.json"
    logs = open(tmp_path / "cluster.log", "w")
    common = ["--host", "127.0.0.1", "--dashboard-address", "127.0.0.1:0"]
    processes = [_start(["scheduler", "--scheduler-file", str(scheduler_file), "--port", "0", *common], os.environ,
                        logs)]

    def add_worker(env, nthreads=1):
        processes.append(_start(["worker", "--scheduler-file", str(scheduler_file), "--nworkers", "1", "--nthreads",
                                 str(nthreads), *common], env, logs))
    try:
        while not scheduler_file.exists():
            time.sleep(0.1)
        yield add_worker, json.loads(scheduler_file.read_text())["address"]
    finally:
        for process in reversed(processes):
            process.terminate()
            process.wait(20)
        logs.close()


@pytest.mark.slow
def test_a_worker_without_a_plugin_is_refused_and_the_grid_runs_on_the_other(tmp_path, hostile, capsys):
    """Two `dask worker`s on loopback; one cannot import the test plugins (no PYTHONPATH)."""
    with cluster(tmp_path) as (add_worker, address):
        add_worker({k: v for k, v in os.environ.items() if k != "PYTHONPATH"})        # without the plugin
        add_worker(os.environ.copy())                                                  # with it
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


@pytest.mark.slow
def test_a_worker_with_several_threads_runs_one_cell_at_a_time(tmp_path, capsys):
    """One `dask worker --nthreads 3`: told once on stderr, and no two of its cells overlap in time."""
    with cluster(tmp_path) as (add_worker, address):
        add_worker(os.environ.copy(), nthreads=3)
        config = grid_config(tmp_path / "grid.toml", ["sqp", "active-set", "quasi-newton"], n=[3, 4])
        code = cli.main(["run", str(config), "--out", str(tmp_path / "store"), "--executor", "dask",
                         "--scheduler", address])
        err = capsys.readouterr().err
    assert code == 0, err
    told = [line for line in err.splitlines() if "has 3 threads: it runs one cell at a time" in line]
    assert len(told) == 1
    rows = runs(tmp_path / "store").sort_values("started_at")
    assert len(rows) == 6 and (rows.status == "converged").all()
    starts = rows.started_at.astype("int64").to_numpy() / 1e6          # started_at is in microseconds
    ends = starts + rows.wall_time.to_numpy()
    assert (starts[1:] >= ends[:-1] - 1e-3).all(), list(zip(starts, ends))


@pytest.mark.slow
def test_a_worker_killed_mid_cell_loses_no_cell(tmp_path, capsys):
    """Two `dask worker`s; once a cell runs, its worker process is SIGKILLed (its nanny starts a fresh one): the
    cell is sent again, and the store holds every cell with the values of a local run of the same grid."""
    from distributed import Client

    config = grid_config(tmp_path / "grid.toml", ["sa", "sqp"], n=[5, 6], repetitions=4)
    with cluster(tmp_path) as (add_worker, address):
        add_worker(os.environ.copy())
        add_worker(os.environ.copy())
        killed = []

        def kill_one_mid_cell():
            with Client(address, timeout=20) as client:
                deadline = time.monotonic() + 60
                while not killed and time.monotonic() < deadline:
                    busy = [w for w, keys in client.processing().items() if any(str(k).startswith("cell-")
                                                                                 for k in keys)]
                    if busy:
                        pids = client.run(os.getpid, workers=busy[:1])
                        os.kill(pids[busy[0]], signal.SIGKILL)
                        killed.append(busy[0])
                    time.sleep(0.02)
        killer = threading.Thread(target=kill_one_mid_cell)
        killer.start()
        code = cli.main(["run", str(config), "--out", str(tmp_path / "dask"), "--executor", "dask",
                         "--scheduler", address])
        killer.join()
        err = capsys.readouterr().err
    assert code == 0 and len(killed) == 1, err
    assert cli.main(["run", str(config), "--out", str(tmp_path / "local")]) == 0
    dask, local = (runs(tmp_path / name).sort_values("key").reset_index(drop=True) for name in ("dask", "local"))
    assert len(dask) == 2 * (4 + 1) and dask.status.isin(["converged", "budget"]).all()
    assert dask[["key", "status", "mission_time", "nfev"]].equals(local[["key", "status", "mission_time", "nfev"]])
