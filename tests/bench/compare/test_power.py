"""The gate's power simulation (`bench/compare/power.py`) on a synthetic pool: resampling, planting, rates."""
import numpy as np
import pandas as pd
import pytest

from roverbench.bench.compare import power as gate_power
from roverbench.bench.compare.checks import ab_ratios
from roverbench.bench.compare.speed_power import resampled
from support.compare_runs import STOCHASTIC, make_runs


@pytest.fixture(scope="module")
def pool():
    """A synthetic pool: 6 instances, 2 deterministic solvers, sa with 20 seeds per instance."""
    return gate_power.with_terrains(make_runs(seeds=range(20)).set_index("key", drop=False))


def test_a_draw_pairs_disjoint_seeds_under_common_keys(pool):
    base, cur = gate_power.draw(pool, 8, np.random.default_rng(0))
    assert list(base.index) == list(cur.index) and len(base) == 12 + 6 * 8
    sa = base["solver"] == STOCHASTIC
    assert set(base.loc[sa, "seed"]) == set(range(8))
    # Deterministic cells are the same on both sides; no sa outcome is drawn for both.
    assert base.loc[~sa, "mission_time"].equals(cur.loc[~sa, "mission_time"])
    assert not set(base.loc[sa, "y"].map(tuple)) & set(cur.loc[sa, "y"].map(tuple))
    # best_known_n is recomputed per side: the least mission time of the side's cells on the problem.
    assert (base["best_known_n"] == base.groupby("problem_key")["mission_time"].transform("min")).all()


def test_planting_hits_the_given_share_of_runs(pool):
    base, cur = gate_power.draw(pool, 10, np.random.default_rng(1))
    planted = gate_power.worse(STOCHASTIC, 1.05, 0.5)(cur.copy(), np.random.default_rng(2))
    ratio = planted["mission_time"] / cur["mission_time"]
    sa = cur["solver"] == STOCHASTIC
    assert set(ratio[sa].round(12)) == {1.0, 1.05} and (ratio[~sa] == 1).all()
    assert 0.3 < (ratio[sa] > 1).mean() < 0.7
    doubled = gate_power.doubled_evaluations(STOCHASTIC)(cur.copy(), None)
    assert (doubled.loc[sa, "nfev"] == 2 * cur.loc[sa, "nfev"]).all()
    assert doubled.loc[~sa, ["nfev", "wall_time"]].equals(cur.loc[~sa, ["nfev", "wall_time"]])


def test_localized_and_basin_switch_plants_touch_one_terrain_only(pool):
    base, cur = gate_power.draw(pool, 10, np.random.default_rng(3))
    sa, here = cur["solver"] == STOCHASTIC, cur["terrain"] == "gaussian t=1"
    local = gate_power.localized(STOCHASTIC, "gaussian t=1", 1.03, 0.5)(cur.copy(), np.random.default_rng(4))
    ratio = local["mission_time"] / cur["mission_time"]
    assert (ratio[~(sa & here)] == 1).all() and set(ratio[sa & here].round(12)) == {1.0, 1.03}
    switch = gate_power.basin_switch(STOCHASTIC, "gaussian t=1", 1.0, "scipy:SLSQP")
    switched = switch(cur.copy(), np.random.default_rng(5))
    slsqp = cur[cur["solver"] == "scipy:SLSQP"].set_index("problem_key")["mission_time"]
    expected = np.fmax(cur.loc[sa & here, "mission_time"], cur.loc[sa & here, "problem_key"].map(slsqp))
    assert np.allclose(switched.loc[sa & here, "mission_time"], expected)
    assert switched.loc[~(sa & here), "mission_time"].equals(cur.loc[~(sa & here), "mission_time"])


def test_detection_rates_of_clear_cases(pool):
    names = ["unchanged code, fresh seeds (false alarms)", f"{STOCHASTIC} 10% worse on every run",
             f"{STOCHASTIC} evaluations doubled", "scipy:SLSQP evaluations doubled"]
    chosen = [scenario for scenario in gate_power.scenarios(pool) if scenario[0] in names]
    rows = gate_power.detection_rates(pool, chosen, 8, trials=3, seed=0)
    assert [(name, rate) for name, rate, _ in rows] == list(zip(names, [0.0, 1.0, 1.0, 1.0]))
    assert rows[1][2][f"quality {STOCHASTIC} [mission time, 6 instances]"] == 1.0
    assert rows[3][2] == {"cost scipy:SLSQP": 1.0}


def test_the_wilson_interval_of_a_proportion():
    # p = 0.5 of 100: 0.5 +- 1.96 / 1.0384 * sqrt(0.0025 + 0.000096) = [0.4038, 0.5962]; clipped at 0 and 1.
    assert gate_power.wilson(0.5, 100) == pytest.approx((0.4038, 0.5962), abs=1e-4)
    assert gate_power.wilson(0.0, 100)[0] == 0.0 and gate_power.wilson(1.0, 100)[1] == pytest.approx(1.0)


def test_the_speed_resampling_keeps_each_repetitions_pair():
    """Candidate = 2 x baseline in every repetition while the repetitions themselves vary 10-fold (load that comes
    and goes): every replicate's per-cell ratio is exactly 2, as the A/B's pairing makes the real one."""
    rows = [{"key": key, "repetition": r, "side": side, "seconds": (1.0 + 9.0 * (r % 2)) * (2.0 if side ==
                                                                                           "candidate" else 1.0)}
            for key in ("a", "b") for r in range(5) for side in ("baseline", "candidate")]
    timings = pd.DataFrame(rows)
    rng = np.random.default_rng(0)
    for _ in range(20):
        replicate = resampled(timings, rng)
        assert len(replicate) == len(timings)
        assert np.allclose(ab_ratios(replicate).to_numpy(), 2.0)
