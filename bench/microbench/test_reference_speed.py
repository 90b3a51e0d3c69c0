"""CPU seconds of one continuous reference per 5 x 2.5 km map at 25 m cells (target: <= 10 s on one core),
for the seed model on a smooth and a rugged map and for the slope-limited and exact models, uncached."""
import time

import pytest

from roverbench import problems
from roverbench.problems.reference.compute import compute_reference

TARGET = 10.0       # s of CPU per smooth map
CASES = {"gaussian-0 seed": ("gaussian", {"seed": 0}, None),
         "craters-3 seed": ("craters", {"seed": 3}, None),
         "gaussian-0 slope-limited": ("gaussian", {"seed": 0}, {"model": "slope-limited"}),
         "gaussian-0 exact": ("gaussian", {"seed": 0}, {"model": "exact"})}


@pytest.mark.parametrize("name", CASES)
def test_reference_cpu_time(benchmark, name):
    source, params, vehicle = CASES[name]
    problem = problems.make(source, n=6, vehicle=vehicle, **params)
    problem.value_and_grad(problem.straight_line())        # compiled before any clock
    cpu = []

    def run():
        start = time.process_time()
        compute_reference(problem)
        cpu.append(time.process_time() - start)

    benchmark.pedantic(run, rounds=1, iterations=1)
    print(f"\nreference {name}: {cpu[0]:.2f} s CPU (target <= {TARGET:g} s)")
