"""The reference on the paper's default map: converged to <= 0.05 %, within 10 s, below every N = 6 path."""
import pytest
from scipy.optimize import minimize

from roverbench import problems
from roverbench.problems.reference import cache as reference_cache
from roverbench.problems.reference.compute import reference, reference_seeded_optimum, sample_at_x


@pytest.fixture(scope="module")
def seed0(shared_reference_dir):
    """Default gaussian seed 0 (5 x 2.5 km, 25 m cells: 201 x 101 nodes) and its reference, through the session's
    shared cache (the global solvers' conformance tests on this map read the same one)."""
    problem = problems.make("gaussian", n=6, seed=0)
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("ROVERBENCH_CACHE", str(shared_reference_dir))
        reference_cache.forget()
        ref = reference(problem)
    reference_cache.forget()
    return problem, ref


def test_default_map_reference_converges_with_connectivity(seed0):
    problem, ref = seed0
    assert problem.terrain.z.shape == (201, 101)
    assert ref.error_estimate <= 5e-4
    graph = [level["time"] for level in ref.details["graph"]]
    assert graph == sorted(graph, reverse=True) and ref.details["graph_error"] <= 5e-4
    assert ref.t_ref < graph[-1]


def test_default_map_reference_lies_below_the_n6_optima(seed0):
    problem, ref = seed0
    y, best = reference_seeded_optimum(problem, ref, cache=False)
    assert ref.t_ref < best
    fine = problem.with_n(127)
    assert fine.mission_time(sample_at_x(ref.path_xy, fine.x_nodes)) == pytest.approx(ref.t_ref, rel=5e-4)
    # seed 0 is a trap: the straight-line basin is ~9 % slower than the best N = 6 path
    local = minimize(problem.value_and_grad, problem.straight_line(), jac=True, method="L-BFGS-B",
                     bounds=list(zip(*problem.bounds)))
    assert local.fun / best - 1 == pytest.approx(0.0922, abs=0.002)
    assert problem.mission_time(y) == best < 0.8 * problem.straight_time
