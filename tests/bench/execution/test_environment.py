"""Workers run the client's code or no cell at all, and failures of the environment never become results."""
import dataclasses
import io
import subprocess
import sys

import pytest

from roverbench.bench.cli import main as cli
from roverbench.bench.execution import fingerprint
from roverbench.bench.execution.worker import WorkerState
from roverbench.bench.grid import config as config_lib
from roverbench.bench.grid import expand as grid_lib
from roverbench.bench.run import run
from support.harness import runs
from support.hostile import grid_config


def _altered(**changes):
    """compute() with some entries changed: what the client claims, while workers compute the real one."""
    real = fingerprint.compute

    def fake():
        return {**real(), **changes}
    return fake


def test_a_fingerprint_names_what_differs_with_the_grid_plugins_first():
    client = fingerprint.compute()
    plugins = dict(client["plugins"])
    plugins.pop("sqp")
    plugins["sa"] = ["99", plugins["sa"][1]]
    plugins["COBYLA"] = [plugins["COBYLA"][0], "0" * 16]
    worker = {**client, "numpy": "1.0", "plugins": {**plugins, "extra": ["1", "x"]}}
    line = fingerprint.Environment(client, plugins=("sa", "sqp")).mismatch(worker)
    assert line.split("; ") == [
        f"plugin sa version: {client['plugins']['sa'][0]} on the client, 99 on the worker",
        "plugin sqp missing on the worker",
        f"numpy: {client['numpy']} on the client, 1.0 on the worker",
        f"plugin COBYLA module: {client['plugins']['COBYLA'][1]} on the client, 0000000000000000 on the worker",
        "and 1 more"]
    assert fingerprint.Environment(client).mismatch(dict(client)) == ""


def test_the_fingerprint_covers_sources_plugins_and_libraries(hostile, tmp_path):
    import rbhostile

    before = fingerprint.compute()
    assert {"roverbench", "roverbench source", "numpy", "scipy", "numba"} <= set(before)
    assert before["plugins"]["t-hog"][0] == "1" and before["plugins"]["sqp"] == fingerprint.compute()["plugins"]["sqp"]
    path = tmp_path / "hostile" / "rbhostile.py"
    assert rbhostile.__file__ == str(path)
    path.write_text(path.read_text() + "\n# changed\n")
    after = fingerprint.compute()["plugins"]
    assert after["t-hog"][1] != before["plugins"]["t-hog"][1] and after["sqp"] == before["plugins"]["sqp"]


def test_the_modules_left_out_of_the_source_hash_are_never_imported_by_a_worker():
    """What a worker imports (its loop, the plugins, cells, references, the Dask tasks) is all hashed."""
    code = ("import fnmatch, pathlib, sys\n"
            "from roverbench import bench\n"
            "from roverbench.bench import references\n"
            "from roverbench.bench.execution import calibration, fingerprint, local, worker\n"
            "from roverbench.bench.grid import expand\n"
            "worker.WorkerState().import_all()\n"
            "root = pathlib.Path(bench.__file__).parent\n"
            "files = ['roverbench.bench/' + pathlib.Path(m.__file__).relative_to(root).as_posix()\n"
            "         for m in list(sys.modules.values()) if str(getattr(m, '__file__', '')).startswith(str(root))]\n"
            "print(len(files), [f for f in files if any(fnmatch.fnmatch(f, p) for p in fingerprint.CLIENT_ONLY)])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    loaded, left_out = out.split(" ", 1)
    assert int(loaded) >= 10 and left_out.strip() == "[]"


def test_failures_of_the_environment_are_marked_and_failures_of_the_solver_are_not(hostile):
    cells = grid_lib.expand(config_lib.parse('n = [3]\nsolvers = ["sqp", "t-import", "t-library"]\nreference = false\n'
                                             '[[problems]]\nsource = "gaussian"\n')).cells
    sqp, missing, library = cells
    state = WorkerState()
    broken = {"unknown solver": dataclasses.replace(sqp, solver="no-such-solver"),
              "other version": dataclasses.replace(sqp, solver_version="0"),
              "other problem": dataclasses.replace(sqp, problem_key="0" * 16),
              "failed import": missing, "an ImportError subclass (told by its class)": library}
    for what, cell in broken.items():
        result = state.run(cell)
        assert result.status == "error" and result.environment, what
    assert "ModuleNotFoundError" in state.run(missing).message
    solved = state.run(sqp)
    assert solved.status == "converged" and not solved.environment and solved.raised is None


def test_a_failed_import_and_a_worker_killed_from_outside_are_not_stored_and_exit_1(tmp_path, hostile, capsys):
    config = grid_config(tmp_path / "env.toml", ["t-import", "t-selfkill", "sqp"])
    store = tmp_path / "store"
    assert cli.main(["run", str(config), "--out", str(store)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("roverbench: warning: 2 cells not stored: the environment failed them, not the solver")
    assert "rerunning retries them" in err[-1]
    rows = runs(store)
    assert list(rows.solver) == ["sqp"] and rows.status[0] == "converged"


def test_a_local_worker_whose_environment_differs_ends_the_run_before_any_cell(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(fingerprint, "compute", _altered(numpy="0.0"))
    config = grid_config(tmp_path / "grid.toml", ["sqp"])
    assert cli.main(["run", str(config), "--out", str(tmp_path / "store")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("roverbench: error: a worker's environment differs from this "
                                               "process's: numpy: 0.0 on the client, ")
    assert not list((tmp_path / "store" / "runs").glob("*.parquet"))


def test_dask_workers_whose_environment_differs_are_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(fingerprint, "compute", _altered(scipy="0.0"))
    config = grid_config(tmp_path / "grid.toml", ["sqp"])
    assert cli.main(["run", str(config), "--out", str(tmp_path / "store"), "--executor", "dask"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    refused = [line for line in err if line.startswith("roverbench: refused Dask worker tcp://127.0.0.1:")]
    assert refused and all(line.endswith(": scipy: 0.0 on the client, " + _real("scipy") + " on the worker")
                           for line in refused)
    assert err[-1].startswith("roverbench: error: every Dask worker was refused; tcp://127.0.0.1:")
    assert not list((tmp_path / "store" / "runs").glob("*.parquet"))


def _real(library):
    return str(__import__(library).__version__)


def test_a_run_reports_what_it_did_not_store_and_a_rerun_retries_it(tmp_path, hostile):
    config = grid_config(tmp_path / "env.toml", ["t-import", "sqp"])
    for ran in (2, 1):
        report = run(config, out=tmp_path / "store", workers=1, stream=io.StringIO(), out_stream=io.StringIO())
        assert [(cell.solver, message.split(":")[0]) for cell, message in report.not_stored] == [
            ("t-import", "ModuleNotFoundError")]
        assert report.ran == ran and len(runs(tmp_path / "store")) == 1


@pytest.mark.parametrize("flags, ran", [([], 1), (["--keep-errors"], 0), (["--retry-timeouts"], 2),
                                        (["--keep-errors", "--retry-timeouts"], 1), (["--force"], 3)])
def test_a_rerun_retries_errors_unless_kept_and_timeouts_when_asked(tmp_path, flags, ran):
    from roverbench.bench.results.store import Store
    from roverbench.bench.run import _cells_to_run

    args = cli.build_parser().parse_args(["run", "c.toml", *flags])
    grid = grid_lib.expand(config_lib.parse(
        'n = [3, 4, 5]\nsolvers = ["sqp"]\nreference = false\n[[problems]]\nsource = "gaussian"\n'))
    store = Store(tmp_path / "store").open()
    store.write([{"key": c.key, "status": s} for c, s in zip(grid.cells, ["converged", "error", "timeout"])])
    todo = _cells_to_run(store, grid, args.force, args.keep_errors, args.retry_timeouts)
    assert len(todo) == ran
    store.close()
