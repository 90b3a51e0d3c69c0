"""A local worker's start, from its fork to its "ready" message (every timeout or crash replaces one), against a
fresh interpreter importing what a worker needs, timed in the same run: the saving the preloaded forkserver
(bench/execution/preload.py) buys per worker."""
import subprocess
import sys

import pytest

from roverbench.bench.execution import fingerprint
from roverbench.bench.execution import local as executors

MEDIANS = {}
WORKER_IMPORTS = "import roverbench.bench.cell.solve; from roverbench import solvers; solvers.available()"


@pytest.fixture(scope="module")
def executor():
    pool = executors.LocalExecutor(1, 30.0)
    pool.start()
    pool._hello = pool.hello(fingerprint.compute(), [])
    return pool


def start_to_ready(pool):
    slot = pool._spawn()
    try:
        message = slot.conn.recv()
        assert message[0] == "ready", message
    finally:
        slot.kill()


def fresh_interpreter():
    subprocess.run([sys.executable, "-c", WORKER_IMPORTS], check=True)


def record(benchmark, name):
    if benchmark.stats is not None:
        MEDIANS[name] = benchmark.stats.stats.median


def test_forked_worker_start_to_ready(benchmark, executor):
    start_to_ready(executor)            # the forkserver has finished its preload before any clock
    benchmark.pedantic(start_to_ready, args=(executor,), rounds=5, iterations=1)
    record(benchmark, "forked")


def test_fresh_interpreter_importing_a_workers_libraries(benchmark):
    benchmark.pedantic(fresh_interpreter, rounds=3, iterations=1)
    record(benchmark, "fresh")


def test_report_worker_start_ratio():
    if len(MEDIANS) < 2:
        pytest.skip("benchmarks disabled")
    print(f"\nworker start to ready {MEDIANS['forked'] * 1e3:.1f} ms forked, a fresh interpreter's imports alone "
          f"{MEDIANS['fresh'] * 1e3:.0f} ms: {MEDIANS['fresh'] / MEDIANS['forked']:.0f}x")
