"""The stochastic-solver statistics of compare: Van Elteren's stratified rank-sum test and median shifts."""
import numpy as np
import pytest
from scipy import stats

from roverbench.bench.compare_stats import median_shift, stratified_rank_test


def test_one_stratum_reduces_to_the_mann_whitney_normal_approximation():
    rng = np.random.default_rng(3)
    baseline, current = rng.normal(100, 1, 7), rng.normal(100.8, 1, 9)
    reference = stats.mannwhitneyu(current, baseline, alternative="greater", method="asymptotic",
                                   use_continuity=False).pvalue
    p_worse, p_better = stratified_rank_test([(baseline, current)])
    assert p_worse == pytest.approx(reference, rel=1e-12)
    assert p_worse + p_better == pytest.approx(1.0)


def test_four_instances_of_three_seeds_all_worse_are_significant():
    # Each stratum 3 vs 3 fully separated: U - E[U] = 4.5, Var U = 5.25, weight 1/7;
    # z = 4 * 4.5/7 / sqrt(4 * 5.25/49) = 3.928, p = 4.28e-5.
    strata = [(np.array([1.0, 2, 3]) + k, np.array([4.0, 5, 6]) + k) for k in range(4)]
    p_worse, _ = stratified_rank_test(strata)
    assert p_worse == pytest.approx(stats.norm.sf(18 / 7 / np.sqrt(21 / 49)))
    assert p_worse == pytest.approx(4.28e-5, rel=1e-2)


def test_a_single_instance_of_three_seeds_cannot_reach_alpha_one_percent():
    # z = 4.5 / sqrt(5.25) = 1.964: the most extreme 3-vs-3 outcome has p = 0.025 > 0.01.
    p_worse, _ = stratified_rank_test([([1.0, 2, 3], [4.0, 5, 6])])
    assert p_worse == pytest.approx(0.0248, abs=1e-4)


def test_identical_samples_give_no_evidence_either_way():
    assert stratified_rank_test([([5.0, 5.0, 5.0], [5.0, 5.0, 5.0])]) == (1.0, 1.0)
    p_worse, p_better = stratified_rank_test([([1.0, 2, 3], [1.0, 2, 3])])
    assert p_worse == p_better == pytest.approx(0.5)


def test_empty_strata_are_skipped():
    assert stratified_rank_test([([], [1.0]), ([1.0], [])]) == (1.0, 1.0)


def test_median_shift_is_relative_to_the_baseline_median():
    assert median_shift([100.0, 102.0, 98.0], [103.0, 101.0, 102.0]) == pytest.approx(0.02)
