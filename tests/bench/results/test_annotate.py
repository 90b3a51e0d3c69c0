"""With `reference = true` every row gets t_ref and gap; a reference is computed once per terrain and reused."""
import io
import textwrap

import numpy as np

from roverbench.bench.run import run
from support.harness import runs

CONFIG = textwrap.dedent("""\
    n = [3, 5]
    solvers = ["sqp", "active-set"]
    reference = true
    [[problems]]
    source = "gaussian"
    seed = 0
    size_x = 1000.0
    size_y = 500.0
    """)


def test_reference_columns_are_filled_and_reused(tmp_path, monkeypatch):
    monkeypatch.setenv("ROVERBENCH_CACHE", str(tmp_path / "cache"))
    config = tmp_path / "ref.toml"
    config.write_text(CONFIG)
    progress = io.StringIO()
    run(config, out=tmp_path / "store", stream=progress, out_stream=io.StringIO())
    assert "references 1/1" in progress.getvalue()          # one terrain: one reference for its 4 cells
    rows = runs(tmp_path / "store")
    assert len(rows) == 4 and rows.t_ref.nunique() == 1 and rows.t_ref.notna().all()
    assert np.allclose(rows.gap, (rows.mission_time - rows.t_ref) / rows.t_ref)
    # the continuous optimum is no slower than any N-waypoint path (to its error estimate)
    assert (rows.gap > -1e-3).all()
    # best known per N: the best cell or the reference-seeded optimum, whichever is less
    best = rows.groupby("n").mission_time.min()
    assert (rows.best_known_n <= rows.n.map(best) + 1e-9).all() and (rows.gap_best >= -1e-12).all()
    assert rows.groupby("n").best_known_n.nunique().eq(1).all()

    again = io.StringIO()
    run(config, out=tmp_path / "other", stream=again, out_stream=io.StringIO())
    assert "references" not in again.getvalue()             # taken from the cache
    assert np.allclose(runs(tmp_path / "other").t_ref, rows.t_ref.iloc[0])
