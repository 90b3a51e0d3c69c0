"""Helpers for the harness tests: a throwaway plugin package (entry points) and small grid configs."""
import os
import sys
import textwrap

import pandas as pd
import pytest

from roverbench import solvers

PLUGINS = textwrap.dedent('''
    """Throwaway solver plugins for the harness tests."""
    import math
    import os
    import time

    import numpy as np

    from roverbench.solvers import Plugin, SolverResult


    def _nap(objective, options, seed):
        time.sleep(options["seconds"])
        y = objective.x0
        return SolverResult(y=y, mission_time=objective.f(y), success=True, message="napped", nit=1)


    def _hang(objective, options, seed):
        while True:
            time.sleep(1.0)


    def _boom(objective, options, seed):
        raise RuntimeError("planted failure")


    def _crash(objective, options, seed):
        os._exit(9)


    def _nan(objective, options, seed):
        return SolverResult(y=np.full(objective.n, np.nan), mission_time=math.nan, success=True,
                            message="nan", nit=1)


    PLUGINS = [Plugin(name, "test", solve, uses_gradient=False, handles_bounds=True, stochastic=stochastic,
                      options=options)
               for name, solve, stochastic, options in [("t-nap", _nap, True, {"seconds": 0.0}),
                                                        ("t-hang", _hang, False, {}),
                                                        ("t-boom", _boom, False, {}),
                                                        ("t-nan", _nan, False, {}),
                                                        ("t-crash", _crash, False, {})]]
''')


def install_plugin_package(root, monkeypatch, module, source, entry, group="roverbench.solvers", target="PLUGINS"):
    """Make a one-module plugin distribution importable here and in spawned or Dask workers (PYTHONPATH), and
    discovered through its entry point `entry` = module:target in `group`."""
    root.mkdir(parents=True, exist_ok=True)
    (root / f"{module}.py").write_text(source)
    info = root / f"{module}-0.1.dist-info"
    info.mkdir(exist_ok=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {module}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[{group}]\n{entry} = {module}:{target}\n")
    monkeypatch.syspath_prepend(str(root))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(root), os.environ.get("PYTHONPATH")])))
    solvers.refresh()


def install_plugins(root, monkeypatch):
    """The throwaway fault plugins, installed (install_plugin_package)."""
    install_plugin_package(root, monkeypatch, "rbtestplugins", PLUGINS, "faults")


@pytest.fixture
def plugins(tmp_path, monkeypatch):
    """The throwaway plugins, registered for one test and forgotten after it."""
    install_plugins(tmp_path / "plugins", monkeypatch)
    yield
    monkeypatch.undo()
    solvers.refresh()


def write_config(path, solvers_list, n=(3,), seeds=(0,), repetitions=1, timeout=30.0, extra=""):
    """A small grid config on the default gaussian terrain."""
    path.write_text(textwrap.dedent(f"""\
        n = {list(n)}
        solvers = {list(solvers_list)!r}
        repetitions = {repetitions}
        timeout = {timeout}
        reference = false
        [[problems]]
        source = "gaussian"
        seed = {list(seeds)}
        """).replace("'", '"') + extra)
    return path


def runs(store):
    return pd.read_parquet(store / "runs")


def python():
    return sys.executable
