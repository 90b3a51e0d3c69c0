"""The local and the Dask executor (a LocalCluster) give identical deterministic columns for one config."""
import io

import numpy as np
import pytest
from test_harness_support import plugins, runs, write_config  # noqa: F401 - plugins is a fixture

from roverbench.bench.run import run

DETERMINISTIC = ["key", "status", "mission_time", "improvement", "nfev", "ngev", "nit", "min_speed",
                 "bound_violation", "solver", "seed", "n"]


def test_local_and_dask_agree(tmp_path):
    config = write_config(tmp_path / "grid.toml", ["sqp", "quasi-newton", "active-set", "sa"], n=[3, 5],
                          repetitions=2)
    run(config, out=tmp_path / "local", stream=io.StringIO(), out_stream=io.StringIO())
    report = run(config, out=tmp_path / "dask", executor="dask", workers=2, stream=io.StringIO(),
                 out_stream=io.StringIO())
    assert report.slots == 2
    local = runs(tmp_path / "local").sort_values("key").reset_index(drop=True)
    dask = runs(tmp_path / "dask").sort_values("key").reset_index(drop=True)
    assert len(local) == 10 and local.status.isin(["converged", "budget"]).all()          # 2 N x (3 + 2 sa seeds)
    assert local[DETERMINISTIC].equals(dask[DETERMINISTIC])
    assert all(np.array_equal(a, b) for a, b in zip(local.y, dask.y))
    assert (dask.calibration > 0).all()


@pytest.mark.slow
def test_dask_timeouts_are_best_effort_but_recorded(tmp_path, plugins):
    # a hanging cell becomes a timeout row, its worker is restarted, and the sqp cells still run
    config = write_config(tmp_path / "hang.toml", ["t-hang", "sqp"], n=[3, 4], timeout=2.0)
    run(config, out=tmp_path / "store", executor="dask", workers=2, stream=io.StringIO(), out_stream=io.StringIO())
    rows = runs(tmp_path / "store")
    assert rows.groupby("solver").status.agg(lambda s: sorted(set(s))).to_dict() == {
        "t-hang": ["timeout"], "sqp": ["converged"]}
    assert (rows[rows.solver == "t-hang"].wall_time >= 2.0).all()
