"""`roverbench solvers` and `roverbench solve`."""
import json

from roverbench.bench.cli.main import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_solvers_lists_every_plugin_with_metadata(capsys):
    code, out, _ = run(capsys, "solvers", "--json")
    rows = {row["name"]: row for row in json.loads(out)}
    assert code == 0
    assert rows["sa"]["budget"] == "3000*N" and rows["sa"]["stochastic"] is True
    assert rows["nlopt"]["selector"] == "algorithm" and rows["quasi-newton"]["handles_bounds"] is False
    code, text, _ = run(capsys, "solvers")
    assert code == 0 and "interior-point" in text and "scp" in text


def test_solve_prints_the_result_as_json(capsys):
    code, out, _ = run(capsys, "solve", "--problem", "gaussian", "--seed", "1", "--solver", "nlopt:LD_MMA",
                       "--n", "6", "--json")
    result = json.loads(out)
    assert code == 0 and result["status"] == "converged" and result["solver"] == "nlopt:LD_MMA"
    assert abs(result["mission_time"] - 513.8868) < 1e-3 and abs(result["straight_time"] - 567.6906) < 1e-3
    assert len(result["y"]) == 6 and 0 < result["nfev"] <= 3000 and result["wall_time"] > 0


def test_solve_on_a_terrain_file_with_fd_gradients(capsys, terrain_file):
    code, out, _ = run(capsys, "solve", "--terrain", str(terrain_file), "--solver", "sqp", "--n", "3",
                       "--gradient", "fd")
    assert code == 0
    lines = dict(line.split(None, 1) for line in out.strip().splitlines())
    assert lines["status"].strip() == "converged" and float(lines["improvement"]) >= 0
    assert int(lines["nfev"]) >= 4 * int(lines["ngev"]) // 2


def test_bad_solver_names_exit_2(capsys):
    code, _, err = run(capsys, "solve", "--problem", "gaussian", "--solver", "sa[t0=hot]", "--n", "3")
    assert code == 2 and "must be a float" in err


def test_output_into_a_closed_pipe_ends_quietly():
    """`roverbench solvers | head -1` once head has gone: no BrokenPipeError traceback, exit 0."""
    import os
    import subprocess
    import sys

    read, write = os.pipe()
    os.close(read)                      # the reader is gone before the first write: every write is EPIPE
    done = subprocess.run([sys.executable, "-m", "roverbench.bench.cli.main", "solvers"], stdout=write,
                          stderr=subprocess.PIPE, text=True)
    os.close(write)
    assert done.returncode == 0 and done.stderr == ""


def test_version(capsys):
    import pytest

    from roverbench import __version__
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0 and capsys.readouterr().out.strip() == f"roverbench {__version__}"


def test_every_subcommand_has_a_description_and_shows_defaults(capsys):
    import pytest

    from roverbench.bench.cli.main import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for name, parser in sub.choices.items():
        assert parser.description, name
    with pytest.raises(SystemExit):
        main(["solve", "--help"])
    out = capsys.readouterr().out
    assert "(default: exact)" in out and "(default: None)" not in out and "(default: False)" not in out
