"""Profiles on first-hit costs: the Moré–Wild test, seeds, ρ values, data profiles and the runtime ECDF."""
import numpy as np
import pandas as pd
import pytest

from roverbench.reports import Options, load_store
from roverbench.reports.data.aggregate import converged
from roverbench.reports.sections.ecdf import pairs, ranges_of, shares
from roverbench.reports.sections.profiles import cost_table, profile_hits, ratios, rho, simplex_gradients, summary
from support.first_hit import first_hit_store
from support.report_store import MULTISTART, make_store

LABELS = ["quasi-newton", "dual_annealing", "reference-polish"]


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return load_store(make_store(tmp_path_factory.mktemp("p") / "s", traces=False, iterates=False))


@pytest.fixture(scope="module")
def hand(tmp_path_factory):
    return load_store(first_hit_store(tmp_path_factory.mktemp("h") / "s"))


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
    costs = cost_table(profile_hits(store, Options()), "wall", store.labels)
    # problems: 3 terrains x 3 N x the 2 seeds SA ran = 18
    assert len(costs) == 18
    per_seed = costs["quasi-newton"].unstack("seed")
    assert (per_seed[0] == per_seed[1]).all()            # seed 1 reuses the seed-0 run
    assert np.isinf(costs["sa"]).sum() == 9              # terrain 1 (6) and terrain 2 seed 1 (3)


def test_rho_values_on_wall_time_and_evaluations(store):
    table = summary(store, Options()).set_index(["solver", "measure"])
    # no traces: the final points are the first hits; quasi-newton is cheapest wherever it converges (12 of 18)
    assert table.loc[("quasi-newton", "wall"), "rho(1)"] == pytest.approx(12 / 18)
    # on terrain 1 only multistart converges: it is best there, and solves everything within 8x
    assert table.loc[(MULTISTART, "wall"), "rho(1)"] == pytest.approx(6 / 18)
    assert table.loc[(MULTISTART, "wall"), "rho(10)"] == 1.0
    # active-set costs 2x quasi-newton in wall time (0.2 vs 0.1 s per N/6), 1.25x in evaluations (25 vs 20 per N,
    # half of them gradients at 1.5)
    assert table.loc[("active-set", "wall"), ["rho(1)", "rho(2)"]].tolist() == [0.0, pytest.approx(12 / 18)]
    assert table.loc[("active-set", "evals"), "rho(2)"] == pytest.approx(12 / 18)
    assert table.loc[("sa", "evals"), "solved"] == 0.5


def test_ratios_and_rho_edge_cases():
    costs = pd.DataFrame({"a": [1.0, np.inf, 4.0], "b": [2.0, np.inf, 2.0]})
    r = ratios(costs)
    assert r["a"].tolist() == [1.0, np.inf, 2.0] and r["b"].tolist() == [2.0, np.inf, 1.0]
    assert rho(r["a"], [1.0, 2.0, 100.0]).tolist() == [pytest.approx(1 / 3), pytest.approx(2 / 3), pytest.approx(2 / 3)]


def test_stochastic_solver_is_charged_its_first_hit_not_its_final_count(hand):
    costs = cost_table(profile_hits(hand, Options()), "evals", hand.labels)
    # problems (N, seed): (4, 0), (4, 1), (9, 0); deterministic runs stand for seed 1; g = 1.5 (meta.json)
    assert costs["dual_annealing"].tolist() == [300 + 1.5 * 20, 12000 + 1.5 * 300, np.inf]
    assert costs["quasi-newton"].tolist() == [40 + 1.5 * 40, 40 + 1.5 * 40, 60 + 1.5 * 50]
    assert costs["reference-polish"].tolist() == [17.5, 17.5, np.inf]
    override = cost_table(profile_hits(hand, Options(grad_cost=2.0)), "evals", hand.labels)
    assert override["dual_annealing"].iloc[0] == 340.0


def test_reference_users_pay_their_reference_time_and_are_ranked_apart(hand):
    assert hand.reference_labels == {"reference-polish"}
    table = summary(hand, Options()).set_index(["solver", "measure"])
    # reference-polish starts from the reference's answer: it is ranked in its own group, so its 17.5 evaluations
    # on the N = 4 problems do not set the best of the others; quasi-newton (100, 100, 135) is then cheapest on all 3
    assert table.loc[("quasi-newton", "evals"), ["rho(1)", "rho(10)"]].tolist() == [1.0, 1.0]
    # dual_annealing: 330 / 100 = 3.3 on seed 0, 12450 / 100 = 124.5 on seed 1, N = 9 never
    assert table.loc[("dual_annealing", "evals"), ["rho(2)", "rho(10)"]].tolist() == [0.0, pytest.approx(1 / 3)]
    # alone in its group it is the best wherever it solved (the N = 4 problems), in wall time too: 0.01 s + its 3 s
    # reference is no ratio against quasi-newton's 0.04 s
    assert table.loc[("reference-polish", "evals"), ["rho(1)", "solved"]].tolist() == pytest.approx([2 / 3, 2 / 3])
    assert table.loc[("reference-polish", "wall"), "rho(1)"] == pytest.approx(2 / 3)
    assert table.loc[("quasi-newton", "wall"), "rho(1)"] == 1.0
    # dual_annealing: 0.3 / 0.04 = 7.5 on seed 0, 12 / 0.04 = 300 on seed 1
    assert table.loc[("dual_annealing", "wall"), "rho(10)"] == pytest.approx(1 / 3)
    assert table["uses_reference"].groupby("solver").first().to_dict() == {
        "dual_annealing": False, "quasi-newton": False, "reference-polish": True}
    assert table["group"].groupby("solver").first().to_dict() == {
        "dual_annealing": "solvers working alone", "quasi-newton": "solvers working alone",
        "reference-polish": "solvers given the continuous reference (ranked among themselves)"}


def test_data_profile_is_in_simplex_gradients(hand, tmp_path):
    from roverbench.reports.sections.profiles import data_figure
    costs = cost_table(profile_hits(hand, Options()), "evals", hand.labels)
    x = simplex_gradients(costs)
    # cost / (N + 1): N = 4 divides by 5, N = 9 by 10
    assert x["dual_annealing"].tolist() == [66.0, 2490.0, np.inf]
    assert x["quasi-newton"].tolist() == [20.0, 20.0, 13.5]
    art = data_figure(hand, Options(), dict(zip(hand.labels, ["C0", "C1", "C2"])), tmp_path)
    assert art.files == ["data_profiles.png", "data_profiles.svg", "data_profiles.csv"]
    csv = pd.read_csv(tmp_path / "data_profiles.csv").set_index(["solver", "n", "seed"])
    assert csv.loc[("reference-polish", 4, 1), ["evals", "simplex_gradients"]].tolist() == [17.5, 3.5]
    assert rho(x["quasi-newton"], [13.5, 19.9, 20.0]).tolist() == [pytest.approx(1 / 3), pytest.approx(1 / 3), 1.0]


def test_runtime_ecdf_counts_run_target_pairs(hand, tmp_path):
    from roverbench.reports.sections.ecdf import figure
    table = pairs(hand, Options())
    assert table.groupby("label", observed=True).size().to_dict() == {
        "quasi-newton": 14, "dual_annealing": 14, "reference-polish": 7}     # runs x 7 targets
    evals = shares(table, "evals", [49, 50, 100, 134, 135, 1e9])
    # targets f_L + ε (f(x0) − f_L): 510, 501, 500.1, 500.01, ... s at N = 4, 490 + ε 110 at N = 9
    # quasi-newton: N = 4 first hits 50 (510 s), 100, 100 (500.02 s) and four never; N = 9: 135 for all 7
    assert evals["quasi-newton"].tolist() == pytest.approx([0, 1 / 14, 3 / 14, 3 / 14, 10 / 14, 10 / 14])
    # dual_annealing seed 0: 330 x 3 (500.04 s), 9600 x 4; seed 1: 4150 x 2 (501 s), then its final point 12450 x 5
    assert shares(table, "evals", [114, 115, 330, 4150, 9600, 12449, 12450])["dual_annealing"].tolist() == \
        pytest.approx([0, 0, 3 / 14, 5 / 14, 9 / 14, 9 / 14, 1])
    wall = shares(table, "wall", [0.3, 3.0, 3.02])
    assert wall["reference-polish"].tolist() == [0, 0, 1]          # 0.01 s + the 3 s reference
    assert wall["dual_annealing"][0] == pytest.approx(3 / 14)      # 0.3 s x 3 (seed 0)
    # evaluations per waypoint: quasi-newton's 135 at N = 9 is 15 per waypoint; N 4 and 9 share the range 1-10
    qn9 = table[(table["label"] == "quasi-newton") & (table["n"] == 9)]
    assert qn9["evals_per_n"].tolist() == [15.0] * 7 and set(table["n_range"]) == {"N 1-10"}
    assert ranges_of(pd.DataFrame({"n": [40, 3, 12, 10]})) == ["N 1-10", "N 11-30", "N 31+"]
    art = figure(hand, Options(), dict(zip(hand.labels, ["C0", "C1", "C2"])), tmp_path)
    assert art.files == ["runtime_ecdf.png", "runtime_ecdf.svg", "runtime_ecdf.csv"]
    assert len(pd.read_csv(tmp_path / "runtime_ecdf.csv")) == 35


def test_profiles_figure_with_one_solver_and_one_n(tmp_path):
    from roverbench.reports.sections.profiles import figure
    # without best_known_n, f_L is sqp's own result, so it solves all 3 terrains and is always the best
    store = load_store(make_store(tmp_path / "s", solvers=["sqp"], ns=[6], reference=False, traces=False,
                                  iterates=False))
    art = figure(store, Options(), {"sqp": "C1"}, tmp_path)
    assert art.files == ["profiles.png", "profiles.svg", "profiles.csv"]
    table = pd.read_csv(tmp_path / "profiles.csv")
    assert table["rho(1)"].tolist() == [1.0, 1.0] and table["problems"].tolist() == [3, 3]
