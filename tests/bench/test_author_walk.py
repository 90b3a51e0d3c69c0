"""A plugin author's loop end to end, as a new user runs it: write a plugin, run it, edit it without a version bump,
rerun, bump the version and compare the two versions, change the config and rerun an interrupted store, and find
why a raising plugin failed."""
import json
import os
import subprocess

import pytest

from support.harness import install_plugin_package, python, runs

PLUGIN = """
import numpy as np
from roverbench.solvers import Plugin, SolverResult


def _solve(objective, options, seed):
    if options["explode"]:
        raise ValueError("only 0-dimensional arrays can be converted to Python scalars")
    y = objective.x0 + {step}
    return SolverResult(y, objective.f(y), True, "one step", 1)


PLUGINS = [Plugin("t-walker", "test", _solve, uses_gradient=False, handles_bounds=True, version="{version}",
                  options={{"explode": False}})]
"""


def roverbench(*argv):
    done = subprocess.run([python(), "-m", "roverbench.bench.cli.main", *map(str, argv)], capture_output=True,
                          text=True, timeout=300, env=os.environ.copy())
    return done.returncode, done.stdout, done.stderr


@pytest.mark.slow
def test_the_plugin_authors_loop(tmp_path, monkeypatch):
    package = tmp_path / "pkg"
    install_plugin_package(package, monkeypatch, "rbwalker", PLUGIN.format(step=1.0, version="1"), "walker")
    config = tmp_path / "grid.toml"
    config.write_text('n = [3, 4]\nsolvers = ["t-walker", "sqp"]\nreference = false\n'
                      '[[problems]]\nsource = "gaussian"\nseed = [0, 1]\n')
    store, v2 = tmp_path / "v1", tmp_path / "v2"
    assert roverbench("run", config, "--out", store)[0] == 0

    (package / "rbwalker.py").write_text(PLUGIN.format(step=-1.0, version="1"))     # edited, version kept
    code, _, err = roverbench("run", config, "--out", store)
    assert code == 0 and "4 stored cells of t-walker ran another source of its module" in err

    (package / "rbwalker.py").write_text(PLUGIN.format(step=-2.0, version="2"))     # bumped
    assert roverbench("run", config, "--out", v2)[0] == 0
    code, out, _ = roverbench("compare", store, v2)
    assert code == 1 and "nothing compared for t-walker" in out
    code, out, _ = roverbench("compare", store, v2, "--across-versions", "--json")
    document = json.loads(out)
    assert {f["solver"] for f in document["regressions"] + document["improvements"]} == {"t-walker"}
    assert document["counts"]["matched"] == 8

    config.write_text(config.read_text().replace('"t-walker", "sqp"', '"t-walker[explode=true]", "sqp"'))
    code, _, _ = roverbench("run", config, "--out", v2)
    assert code == 0 and set(runs(v2).status) == {"converged", "error"}
    code, out, _ = roverbench("show", v2, "--failed")
    assert code == 0 and out.count("solver: t-walker[explode=True]") == 4
    assert "ValueError: only 0-dimensional arrays" in out and "rbwalker.py" in out
