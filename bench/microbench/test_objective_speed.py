"""Mission time and exact gradient at M = 1000 against a plain numpy + RectBivariateSpline.ev evaluation, and the
`exact` vehicle model's value and gradient against the seed kernel's, timed in the same run."""
import numpy as np
import pytest
from scipy.interpolate import RectBivariateSpline

from roverbench import problems

MEDIANS = {}


@pytest.fixture(scope="module")
def case():
    problem = problems.make("gaussian", n=6, seed=0)
    y = problem.straight_line() + np.random.default_rng(0).uniform(-300, 300, problem.n)
    problem.value_and_grad(y)            # compiled (or loaded from numba's cache) before any clock
    return problem, y


@pytest.fixture(scope="module")
def exact_case(case):
    problem, y = case
    exact = problems.make("gaussian", n=6, seed=0, vehicle={"model": "exact"})
    exact.value_and_grad(y)
    return exact, y


def plain_numpy_mission_time(spline, vehicle, x_nodes, y_nodes, m=1000):
    """The spec's recipe, vectorized numpy with scipy's spline evaluation: the reference speed."""
    xk = np.linspace(x_nodes[0], x_nodes[-1], m)
    yk = np.interp(xk, x_nodes, y_nodes)
    hk = spline.ev(xk, np.clip(yk, 0.0, 2500.0))
    ds = np.sqrt(np.diff(xk) ** 2 + np.diff(yk) ** 2 + np.diff(hk) ** 2)
    v = np.maximum(vehicle.speed(np.r_[0.0, np.cumsum(ds)], hk - hk[0]), vehicle.v_min)
    return np.sum(ds * (1 / v[:-1] + 1 / v[1:]) / 2)


def record(benchmark, name):
    if benchmark.stats is not None:
        MEDIANS[name] = benchmark.stats.stats.median


def test_value_and_exact_gradient(benchmark, case):
    problem, y = case
    benchmark(problem.value_and_grad, y)
    record(benchmark, "value_and_grad")


def test_exact_model_value_and_gradient(benchmark, exact_case):
    problem, y = exact_case
    benchmark(problem.value_and_grad, y)
    record(benchmark, "exact_value_and_grad")


def test_value_only(benchmark, case):
    problem, y = case
    benchmark(problem.mission_time, y)
    record(benchmark, "value")


def test_plain_numpy_reference_value(benchmark, case):
    problem, y = case
    t = problem.terrain
    spline = RectBivariateSpline(t.x, t.y, t.z, kx=3, ky=3, s=0)
    x_nodes = np.r_[problem.start[0], problem.x_nodes, problem.goal[0]]
    y_nodes = np.r_[problem.start[1], y, problem.goal[1]]
    value = benchmark(plain_numpy_mission_time, spline, problem.vehicle, x_nodes, y_nodes)
    assert value == pytest.approx(problem.mission_time(y), rel=1e-9)
    record(benchmark, "numpy_reference")


def test_report_speed_ratio():
    """Print value+gradient vs the numpy reference's value alone, and the exact model's value+gradient vs the
    seed's, measured in this same run."""
    if len(MEDIANS) < 4:
        pytest.skip("benchmarks disabled")
    ratio = MEDIANS["numpy_reference"] / MEDIANS["value_and_grad"]
    print(f"\nvalue+grad median {MEDIANS['value_and_grad'] * 1e6:.1f} us, value {MEDIANS['value'] * 1e6:.1f} us, "
          f"numpy+RectBivariateSpline value {MEDIANS['numpy_reference'] * 1e6:.1f} us: ratio {ratio:.1f}x")
    exact = MEDIANS["exact_value_and_grad"] / MEDIANS["value_and_grad"]
    print(f"exact model value+grad median {MEDIANS['exact_value_and_grad'] * 1e6:.1f} us: {exact:.2f}x the seed's")
