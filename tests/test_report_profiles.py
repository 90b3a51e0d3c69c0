"""Performance profiles: the Moré–Wild test, deterministic runs standing for every seed, the ρ values."""
import numpy as np
import pandas as pd
import pytest
from test_report_store import MULTISTART, make_store

from roverbench.reports import Options, load_store
from roverbench.reports.profiles import converged, cost_table, ratios, rho, summary


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return load_store(make_store(tmp_path_factory.mktemp("p") / "s", traces=False, iterates=False))


def test_more_wild_test_uses_tau_of_the_possible_decrease(store):
    runs = store.runs.assign(passed=converged(store.runs, 1e-3))
    sa = runs[(runs["solver"] == "sa") & (runs["n"] == 3)].sort_values(["terrain_seed", "seed"])
    # terrain 0: 1e-5 * 520 s = 0.005 s above f_L, allowed tau * (540 - 520) = 0.02 s: passes;
    # terrain 1 (2 % trap): fails; terrain 2: seed 0 exact passes, seed 1 0.4 % = 2.2 s above fails
    assert sa["passed"].tolist() == [True, True, False, False, True, False]
    passed = runs["passed"]
    # tau = 0.2 (allowed 0.2 * (580 - 558) = 4.4 s on terrain 2 at N = 3) lets the 0.004 * 558 = 2.2 s miss through
    loose = converged(runs, 0.2)
    row = runs.index[(runs["solver"] == "sa") & (runs["terrain_seed"] == 2) & (runs["seed"] == 1) & (runs["n"] == 3)]
    assert loose[row].all() and not passed[row].any()


def test_deterministic_solver_stands_for_every_seed(store):
    costs = cost_table(store.runs, "wall_time", 1e-3, store.labels)
    # problems: 3 terrains x 3 N x the 2 seeds SA ran = 18
    assert len(costs) == 18
    per_seed = costs["quasi-newton"].unstack("seed")
    assert (per_seed[0] == per_seed[1]).all()            # seed 1 reuses the seed-0 run
    assert np.isinf(costs["sa"]).sum() == 9              # terrain 1 (6) and terrain 2 seed 1 (3)


def test_rho_values_on_wall_time_and_evaluations(store):
    table = summary(store, 1e-3).set_index(["solver", "measure"])
    # quasi-newton is cheapest wherever it converges (terrains 0 and 2: 12 of 18 problems)
    assert table.loc[("quasi-newton", "wall_time"), "rho(1)"] == pytest.approx(12 / 18)
    # on terrain 1 only multistart converges: it is best there, and solves everything within 8x
    assert table.loc[(MULTISTART, "wall_time"), "rho(1)"] == pytest.approx(6 / 18)
    assert table.loc[(MULTISTART, "wall_time"), "rho(10)"] == 1.0
    # active-set costs 2x quasi-newton in wall time (0.2 vs 0.1 s per N/6), 1.25x in evaluations (25 vs 20)
    assert table.loc[("active-set", "wall_time"), ["rho(1)", "rho(2)"]].tolist() == [0.0, pytest.approx(12 / 18)]
    assert table.loc[("active-set", "nfev"), "rho(2)"] == pytest.approx(12 / 18)
    assert table.loc[("sa", "nfev"), "solved"] == 0.5


def test_ratios_and_rho_edge_cases():
    costs = pd.DataFrame({"a": [1.0, np.inf, 4.0], "b": [2.0, np.inf, 2.0]})
    r = ratios(costs)
    assert r["a"].tolist() == [1.0, np.inf, 2.0] and r["b"].tolist() == [2.0, np.inf, 1.0]
    assert rho(r["a"], [1.0, 2.0, 100.0]).tolist() == [pytest.approx(1 / 3), pytest.approx(2 / 3), pytest.approx(2 / 3)]


def test_profiles_figure_with_one_solver_and_one_n(tmp_path):
    from roverbench.reports.profiles import figure
    # without best_known_n, f_L is sqp's own result, so it solves all 3 terrains and is always the best
    store = load_store(make_store(tmp_path / "s", solvers=["sqp"], ns=[6], reference=False, traces=False,
                                  iterates=False))
    art = figure(store, Options(), {"sqp": "C1"}, tmp_path)
    assert art.files == ["profiles.png", "profiles.svg", "profiles.csv"]
    table = pd.read_csv(tmp_path / "profiles.csv")
    assert table["rho(1)"].tolist() == [1.0, 1.0] and table["problems"].tolist() == [3, 3]
