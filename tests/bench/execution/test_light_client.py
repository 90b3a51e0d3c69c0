"""The run's client does not load what only a worker needs: it keys problems on their terrains, lists the plugins
without their libraries, and takes straight-line times and the gradient cost from its workers."""
import io
import json
import subprocess
import sys
import textwrap

import numpy as np

from roverbench.bench.run import run
from support.harness import runs, write_config

WORKER_ONLY = ("scipy.interpolate", "scipy.optimize", "numba", "nlopt", "cvxpy")
CLIENT = """import json, sys
from roverbench.bench import run
from roverbench.bench.grid import config
from roverbench.bench.execution import fingerprint
from roverbench.bench.grid import expand as grid
expanded = grid.expand(config.load(sys.argv[1]))
fingerprint.compute()
print(json.dumps([len(expanded.cells), sorted(m for m in sys.modules if m.startswith(tuple(sys.argv[2:])))]))
"""


def test_the_client_expands_and_fingerprints_a_grid_without_the_workers_libraries(tmp_path):
    """(Naming an NLopt algorithm or scp's QP solver imports that library: the name is checked against it.)"""
    config = write_config(tmp_path / "grid.toml", ["interior-point", "sqp", "active-set", "quasi-newton", "sa",
                                                   "dual_annealing", "COBYLA", "reference-polish"], n=(3, 5),
                          extra='zones = [{circle = [2500.0, 1000.0, 200.0]}]\n')
    done = subprocess.run([sys.executable, "-c", CLIENT, str(config), *WORKER_ONLY], capture_output=True,
                          text=True, check=True)
    cells, loaded = json.loads(done.stdout.splitlines()[-1])
    assert cells == 16 and loaded == []


def flat_config(tmp_path, solvers, timeout):
    """A grid on a flat 2 x 1 km terrain file, where every straight line takes length / v0 = 2000 / 10 s."""
    x, y = np.linspace(0.0, 2000.0, 21), np.linspace(0.0, 1000.0, 11)
    np.savez(tmp_path / "flat.npz", x=x, y=y, z=np.zeros((x.size, y.size)))
    path = tmp_path / "flat.toml"
    path.write_text(textwrap.dedent(f"""\
        n = [3, 4]
        solvers = {json.dumps(solvers)}
        timeout = {timeout}
        reference = false
        [[problems]]
        source = "file"
        path = "{tmp_path / 'flat.npz'}"
        """))
    return path


def test_rows_carry_the_straight_time_whether_the_worker_or_the_client_computed_it(tmp_path, plugins):
    config = flat_config(tmp_path, ["sqp", "t-hang"], timeout=1.0)
    run(config, out=tmp_path / "store", stream=io.StringIO(), out_stream=io.StringIO())
    rows = runs(tmp_path / "store")
    assert sorted(rows.status) == ["converged", "converged", "timeout", "timeout"]
    assert np.allclose(rows.straight_time, 2000.0 / 10.0, rtol=1e-12)     # the timeouts' from the client


RERUN = """import io, json, sys
from multiprocessing import forkserver
from roverbench.bench.run import run
report = run(sys.argv[1], out=sys.argv[2], stream=io.StringIO(), out_stream=io.StringIO())
print(json.dumps([report.ran, "pandas" in sys.modules, forkserver._forkserver._forkserver_pid is not None]))
"""


def test_the_gradient_cost_is_measured_by_the_last_job_and_kept_by_a_rerun_with_nothing_to_run(tmp_path):
    """A rerun with nothing to run also starts no worker and, its store intact, reads nothing to annotate it
    (pandas, which annotating imports, stays unloaded)."""
    config = write_config(tmp_path / "grid.toml", ["sqp"], n=(3, 4))
    report = run(config, out=tmp_path / "store", stream=io.StringIO(), out_stream=io.StringIO())
    meta = json.loads((tmp_path / "store" / "meta.json").read_text())
    assert report.ran == 2 and report.grad_cost == meta["grad_cost"] and 0.0 <= meta["grad_cost"] < 10.0
    again = run(config, out=tmp_path / "store", stream=io.StringIO(), out_stream=io.StringIO())
    kept = json.loads((tmp_path / "store" / "meta.json").read_text())
    assert again.ran == 0 and again.grad_cost is None and kept["grad_cost"] == meta["grad_cost"]
    before = runs(tmp_path / "store")
    done = subprocess.run([sys.executable, "-c", RERUN, str(config), str(tmp_path / "store")], capture_output=True,
                          text=True, check=True)
    assert json.loads(done.stdout.splitlines()[-1]) == [0, False, False]
    assert runs(tmp_path / "store").equals(before)

