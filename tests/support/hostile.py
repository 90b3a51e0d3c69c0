"""Helpers for the reliability tests: hostile throwaway plugins (entry points), seen by spawned and Dask workers."""
import sys
import textwrap

import pytest

from roverbench import solvers
from support.harness import install_plugin_package, write_config

WARMUP_BUDGET = 30      # bench.execution.worker.WARMUP_BUDGET: these plugins tell a warm-up solve by its budget

PLUGINS = textwrap.dedent('''
    """Hostile solver plugins for the reliability tests."""
    import math
    import os
    import signal
    import time

    import numpy as np

    from roverbench.solvers import Plugin, SolverResult

    WARMUP_BUDGET = %d
    _calls = []


    def _start(objective, message="start"):
        y = objective.x0
        return SolverResult(y=y, mission_time=objective.f(y), success=True, message=message, nit=1)


    def _hog(objective, options, seed):
        chunks = []
        while True:
            chunks.append(np.ones(2**23))          # 64 MiB, touched


    def _stall(objective, options, seed):
        mark = os.environ.get("ROVERBENCH_TEST_STALL_MARK")
        if mark and objective.max_evals != WARMUP_BUDGET:
            open(mark, "w").close()                 # tells a waiting test the cell (not the warm-up) has begun
        while objective.max_evals != WARMUP_BUDGET:  # hangs in a cell, not in its warm-up
            time.sleep(0.2)
        return _start(objective)


    def _slow_start(objective, options, seed):
        first = not _calls                         # the first solve in a process (its warm-up) is slow
        _calls.append(seed)
        if first:
            time.sleep(options["seconds"])
        return _start(objective, message=f"pid {os.getpid()}")


    def _import(objective, options, seed):
        import roverbench_missing_dependency  # noqa: F401
        return _start(objective)


    class LibraryMissing(ImportError):
        """A library's own ImportError subclass (its message does not start with "ImportError")."""


    def _library(objective, options, seed):
        raise LibraryMissing("libfoo.so.1: cannot open shared object file")


    def _self_kill(objective, options, seed):
        if objective.max_evals != WARMUP_BUDGET:
            os.kill(os.getpid(), signal.SIGKILL)    # as the OOM killer would
        return _start(objective)


    def chaos_behaviour(seed, n):
        """What t-chaos does in a cell: fixed by (seed, n), spread as if at random."""
        return str(np.random.default_rng([seed, n]).choice(["ok", "hang", "crash", "nan", "hog"],
                                                            p=[0.3, 0.15, 0.15, 0.2, 0.2]))


    def _chaos(objective, options, seed):
        behaviour = chaos_behaviour(seed, objective.n)
        if objective.max_evals == WARMUP_BUDGET and os.urandom(1)[0] < 86:
            behaviour = "hang"                      # a third of the warm-ups hang, truly at random
        if behaviour == "hang":
            while True:
                time.sleep(0.2)
        if behaviour == "crash":
            os._exit(7)
        if behaviour == "nan":
            return SolverResult(y=np.full(objective.n, np.nan), mission_time=math.nan, success=True,
                                message="nan", nit=1)
        if behaviour == "hog":
            _hog(objective, options, seed)
        return _start(objective)


    PLUGINS = [Plugin(name, "test", solve, uses_gradient=False, handles_bounds=True, stochastic=stochastic,
                      options=options)
               for name, solve, stochastic, options in [("t-hog", _hog, False, {}),
                                                        ("t-stall", _stall, False, {"tag": 0}),
                                                        ("t-slowstart", _slow_start, False, {"seconds": 1.5}),
                                                        ("t-import", _import, False, {}),
                                                        ("t-library", _library, False, {}),
                                                        ("t-selfkill", _self_kill, False, {}),
                                                        ("t-chaos", _chaos, True, {})]]
''' % WARMUP_BUDGET)


def install_hostile_plugins(root, monkeypatch):
    """The hostile plugins, installed (support.harness.install_plugin_package)."""
    install_plugin_package(root, monkeypatch, "rbhostile", PLUGINS, "hostile")


def grid_config(path, solvers_list, n=(3,), repetitions=1, timeout=30.0, memory=None):
    """A small grid config on the default gaussian terrain, with an optional memory limit."""
    config = write_config(path, solvers_list, n=n, repetitions=repetitions, timeout=timeout)
    if memory:
        config.write_text(f'memory = "{memory}"\n' + config.read_text())
    return config


@pytest.fixture
def hostile(tmp_path, monkeypatch):
    """The hostile plugins, registered for one test and forgotten after it (module included: its file is the
    test's, and the client's fingerprint hashes the file of the module it loaded)."""
    install_hostile_plugins(tmp_path / "hostile", monkeypatch)
    yield
    monkeypatch.undo()
    sys.modules.pop("rbhostile", None)
    solvers.refresh()
