"""`roverbench show`: a failed cell's problem, solver and traceback from the store, found by key or by status."""
import io

from roverbench.bench.run import run
from support.cli import run_cli
from support.harness import runs, write_config


def test_a_raising_plugin_keeps_its_traceback_and_show_prints_it(tmp_path, plugins, capsys):
    config = write_config(tmp_path / "grid.toml", ["t-boom", "sqp"])
    run(config, out=tmp_path / "store", stream=io.StringIO(), out_stream=io.StringIO())
    rows = runs(tmp_path / "store").set_index("solver")
    assert "raise RuntimeError(\"planted failure\")" in rows.loc["t-boom", "traceback"]
    assert rows.loc["sqp", "traceback"] == ""
    code, out, _ = run_cli(capsys, "show", tmp_path / "store", "--failed")
    assert code == 0 and out.count("cell ") == 1 and "solver: t-boom" in out and "RuntimeError" in out
    assert out.strip().endswith("1 failed cell(s) of 2")
    code, out, _ = run_cli(capsys, "show", tmp_path / "store", "--cell", rows.loc["sqp", "key"][:8])
    assert code == 0 and "status: converged" in out and "traceback" not in out
    code, _, err = run_cli(capsys, "show", tmp_path / "store", "--cell", "zzzz")
    assert code == 2 and "no cell with a key starting 'zzzz'" in err
