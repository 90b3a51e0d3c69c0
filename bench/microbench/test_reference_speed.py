"""CPU seconds of one continuous reference per map, uncached: 5 x 2.5 km at 25 m cells, <= 10 s on one core for
a smooth map and <= 30 s for a rugged one under any vehicle model (a trailing 1: the crater field at full relief)."""
import time

import pytest

from roverbench import problems
from roverbench.problems.reference.compute import compute_reference

SMOOTH, RUGGED = 10.0, 30.0     # s of CPU per map
CASES = {"gaussian-0 seed": ("gaussian", {"seed": 0}, None, SMOOTH),
         "gaussian-0 slope-limited": ("gaussian", {"seed": 0}, {"model": "slope-limited"}, SMOOTH),
         "gaussian-0 exact": ("gaussian", {"seed": 0}, {"model": "exact"}, SMOOTH),
         "craters-3 seed": ("craters", {"seed": 3}, None, RUGGED),
         "craters-3 slope-limited 1": ("craters", {"seed": 3, "vscale": 1.0}, {"model": "slope-limited"}, RUGGED),
         "craters-8 slope-limited 1": ("craters", {"seed": 8, "vscale": 1.0}, {"model": "slope-limited"}, RUGGED),
         "craters-0 exact 1": ("craters", {"seed": 0, "vscale": 1.0}, {"model": "exact"}, RUGGED)}


@pytest.mark.parametrize("name", CASES)
def test_reference_cpu_time(benchmark, name):
    source, params, vehicle, target = CASES[name]
    problem = problems.make(source, n=6, vehicle=vehicle, **params)
    problem.value_and_grad(problem.straight_line())        # compiled before any clock
    cpu = []

    def run():
        start = time.process_time()
        compute_reference(problem)
        cpu.append(time.process_time() - start)

    benchmark.pedantic(run, rounds=1, iterations=1)
    print(f"\nreference {name}: {cpu[0]:.2f} s CPU (target <= {target:g} s)")
