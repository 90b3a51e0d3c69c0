"""A plugin that hangs, one that raises, one that returns NaN: the grid finishes with timeout/error/error rows."""
import io
import time

import pandas as pd

from roverbench.bench.run import run
from support.harness import runs, write_config


def test_faulty_plugins_become_rows_and_leave_other_cells_alone(tmp_path, plugins):
    timeout = 1.0
    config = write_config(tmp_path / "faults.toml", ["t-hang", "t-boom", "t-nan", "sqp", "t-nap"],
                          n=[3, 4], repetitions=2, timeout=timeout)
    clean = write_config(tmp_path / "clean.toml", ["sqp"], n=[3, 4])
    start = time.monotonic()
    report = run(config, out=tmp_path / "store", stream=io.StringIO(), out_stream=io.StringIO())
    elapsed = time.monotonic() - start
    rows = runs(tmp_path / "store")

    # 2 N x (hang, boom, nan, sqp, 2 seeds of nap) = 12 cells, each once
    assert report.cells == 12 and len(rows) == 12 and rows.key.is_unique
    status = rows.groupby("solver").status.agg(lambda s: sorted(set(s))).to_dict()
    assert status == {"t-hang": ["timeout"], "t-boom": ["error"], "t-nan": ["error"],
                      "sqp": ["converged"], "t-nap": ["converged"]}
    assert rows[rows.solver == "t-hang"].wall_time.min() >= timeout
    assert rows[rows.solver == "t-hang"].message.str.contains("timeout").all()
    assert rows[rows.solver == "t-boom"].message.str.contains("planted failure").all()
    assert rows[rows.solver != "sqp"].query("status in ['error', 'timeout']").mission_time.isna().all()
    # the timeouts were enforced: 2 hanging cells cost about 2 x timeout, not forever
    assert elapsed < 60

    # the sqp cells are exactly those of a clean run (same keys, same mission times and counts)
    run(clean, out=tmp_path / "clean", stream=io.StringIO(), out_stream=io.StringIO())
    columns = ["key", "mission_time", "nfev", "ngev", "nit"]
    faulty = rows[rows.solver == "sqp"][columns].sort_values("key").reset_index(drop=True)
    alone = runs(tmp_path / "clean")[columns].sort_values("key").reset_index(drop=True)
    pd.testing.assert_frame_equal(faulty, alone, check_dtype=False)


def test_a_plugin_that_kills_its_process_is_an_error_row_even_in_warm_up(tmp_path, plugins, capsys):
    """The warm-up solve kills the worker too: workers then start cold and the cell records the crash."""
    config = write_config(tmp_path / "crash.toml", ["t-crash", "sqp"], n=[3], timeout=20.0)
    report = run(config, out=tmp_path / "store", stream=io.StringIO(), out_stream=io.StringIO())
    rows = runs(tmp_path / "store").set_index("solver")
    assert report.cells == 2 and len(rows) == 2
    assert rows.status["t-crash"] == "error" and "died" in rows.message["t-crash"]
    assert rows.status["sqp"] == "converged"
    assert "without warm-up" in capsys.readouterr().err
