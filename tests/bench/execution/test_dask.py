"""Local and Dask executors give identical deterministic columns; Dask timeouts, warm-ups and memory limits."""
import io

import numpy as np
import pytest

from roverbench.bench.run import run
from support.harness import runs, write_config
from support.hostile import grid_config

DETERMINISTIC = ["key", "status", "mission_time", "improvement", "nfev", "ngev", "nit", "min_speed",
                 "bound_violation", "solver", "seed", "n"]


@pytest.mark.slow
def test_local_and_dask_agree(tmp_path):
    config = write_config(tmp_path / "grid.toml", ["sqp", "quasi-newton", "active-set", "sa"], n=[3, 5],
                          repetitions=2, timeout=120.0)     # agreement, not timeouts: room for a loaded machine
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
def test_dask_timeouts_are_recorded_on_time_warm_ups_do_not_count_and_memory_is_capped(tmp_path, hostile):
    """Two cells hang at once: each is recorded at its deadline while both workers restart in the background;
    a 1.5 s warm-up does not count against a 1.5 s timeout (the deadline runs from the task's start event);
    a cell past its memory limit is an error row and the grid goes on."""
    timeout = 1.5
    config = grid_config(tmp_path / "hang.toml", ["t-stall", "t-stall[tag=1]", "t-slowstart", "t-hog", "sqp"],
                         timeout=timeout, memory="256MiB")
    run(config, out=tmp_path / "store", executor="dask", workers=2, stream=io.StringIO(), out_stream=io.StringIO())
    rows = runs(tmp_path / "store").set_index("solver")
    assert rows.status.to_dict() == {"t-stall": "timeout", "t-stall[tag=1]": "timeout", "t-slowstart": "converged",
                                     "t-hog": "error", "sqp": "converged"}
    late = rows.wall_time[rows.status == "timeout"] - timeout
    assert ((late >= 0) & (late < 0.5)).all(), late
    assert rows.message["t-hog"].startswith("memory limit: the cell exceeded its 256 MiB memory limit")
