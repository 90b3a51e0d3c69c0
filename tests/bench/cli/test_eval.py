"""`roverbench eval` and `roverbench problems`: results as JSON, bad input as exit 2 with one line."""
import json
import subprocess
import sys

import numpy as np
import pytest

from roverbench import problems
from support.cli import run_cli


def test_eval_json_on_a_file(capsys, terrain_file):
    code, out, _ = run_cli(capsys, "eval", "--terrain", str(terrain_file), "--y", "1000,1500,900", "--grad", "--json")
    result = json.loads(out)
    p = problems.from_file(terrain_file, n=3)
    y = np.array([1000.0, 1500.0, 900.0])
    assert code == 0
    assert result["mission_time"] == pytest.approx(p.mission_time(y), rel=1e-12)
    assert result["gradient"] == pytest.approx(p.value_and_grad(y)[1].tolist(), rel=1e-12)
    assert {"straight_time", "improvement", "min_speed", "stalled"} <= set(result)


def test_eval_on_a_registered_problem(capsys):
    code, out, _ = run_cli(capsys, "eval", "--problem", "gaussian", "--seed", "2", "--param", "relief=0",
                           "--y", "1250,1250", "--json")
    assert code == 0 and json.loads(out)["mission_time"] == pytest.approx(500.0, rel=1e-12)


def test_problems_lists_sources_with_parameters(capsys):
    code, out, _ = run_cli(capsys, "problems")
    assert code == 0 and "gaussian:" in out and "smoothing = 400.0" in out and "jacksboro:" in out


def bad_npz(tmp_path, name, **arrays):
    path = tmp_path / f"{name}.npz"
    np.savez(path, **arrays)
    return str(path)


@pytest.mark.parametrize("make_args, message", [
    (lambda d: ["--terrain", bad_npz(d, "nan", x=np.arange(4.0), y=np.arange(4.0), z=np.full((4, 4), np.nan)),
                "--y", "1"], "NaN or inf"),
    (lambda d: ["--terrain", bad_npz(d, "dec", x=np.arange(4.0)[::-1], y=np.arange(4.0), z=np.zeros((4, 4))),
                "--y", "1"], "strictly increasing"),
    (lambda d: ["--terrain", bad_npz(d, "short", x=np.arange(3.0), y=np.arange(4.0), z=np.zeros((3, 4))),
                "--y", "1"], "at least 4"),
    (lambda d: ["--terrain", bad_npz(d, "shape", x=np.arange(4.0), y=np.arange(5.0), z=np.zeros((4, 4))),
                "--y", "1"], "shape"),
    (lambda d: ["--terrain", bad_npz(d, "pickle", x=np.arange(4.0), y=np.arange(4.0),
                                     z=np.array([None], dtype=object)), "--y", "1"], "not a plain npz"),
    (lambda d: ["--problem", "gaussian", "--y", "1,nan"], "NaN"),
    (lambda d: ["--problem", "gaussian", "--y", "1,x"], "comma-separated numbers"),
    (lambda d: ["--problem", "nowhere", "--y", "1"], "unknown terrain source"),
    (lambda d: ["--problem", "gaussian", "--param", "relief", "--y", "1"], "KEY=VALUE"),
    (lambda d: ["--problem", "gaussian", "--n", "0", "--y", "1"], "n (number of waypoints) must be an integer >= 1"),
    (lambda d: ["--problem", "gaussian", "--n", "3", "--y", "1,2"], "expected (3,)"),
    (lambda d: ["--problem", "gaussian", "--start-y", "-5", "--y", "1"], "start y = -5.0 is off the map"),
    (lambda d: ["--problem", "gaussian", "--goal-y", "9999", "--y", "1"], "goal y = 9999.0 is off the map"),
    (lambda d: ["--problem", "jacksboro", "--param", "vscale=abc", "--y", "1"], "vscale"),
    (lambda d: ["--problem", "gaussian", "--param", "size_x=[1]", "--y", "1"], "size_x"),
])
def test_bad_input_exits_2_with_one_line(capsys, tmp_path, make_args, message):
    code, out, err = run_cli(capsys, "eval", *make_args(tmp_path))
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("roverbench: error:") and message in err


def test_console_script_exit_code():
    command = [sys.executable, "-m", "roverbench.bench.cli.main", "eval", "--problem", "gaussian", "--y", "nan"]
    done = subprocess.run(command, capture_output=True, text=True)
    assert done.returncode == 2 and "NaN" in done.stderr
