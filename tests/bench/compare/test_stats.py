"""The stochastic-solver statistics of compare: rank and exact success tests, Holm, rounding and shifts."""
import itertools

import numpy as np
import pytest
from scipy import stats

from roverbench.bench.compare.stats import (
    holm,
    mean_shift,
    one_sided_effects,
    rounded,
    stratified_exact_test,
    stratified_rank_test,
)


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
    assert stratified_rank_test([([5.0, 5.0, 5.0], [5.0, 5.0, 5.0])]) is None
    p_worse, p_better = stratified_rank_test([([1.0, 2, 3], [1.0, 2, 3])])
    assert p_worse == p_better == pytest.approx(0.5)


def test_empty_strata_are_skipped():
    assert stratified_rank_test([([], [1.0]), ([1.0], [])]) is None


def test_rounding_to_the_tolerance_makes_float_noise_a_tie():
    values = 600.0 * (1 + np.array([0.0, 1e-9, -2e-9, 3e-6]))
    assert list(rounded(values, 1e-6 * 600.0)) == [1e6, 1e6, 1e6, 1e6 + 3]
    assert list(rounded(values, 0.0)) == list(values)
    # Raw, 1e-9 above on every seed is a full separation; rounded, it is no evidence at all.
    base, cur = 600.0 * (1 + 1e-10 * np.arange(5)), 600.0 * (1 + 1e-10 * np.arange(5) + 1e-9)
    assert stratified_rank_test([(base, cur)])[0] < 0.01
    assert stratified_rank_test([(rounded(base, 6e-4), rounded(cur, 6e-4))]) is None


def test_one_table_of_the_exact_test_is_fishers_exact_test():
    # Baseline 9 of 10 runs reach f_L, current 3 of 10.
    p_worse, p_better = stratified_exact_test([(9, 10, 3, 10)])
    assert p_worse == pytest.approx(stats.fisher_exact([[3, 7], [9, 1]], alternative="less").pvalue, rel=1e-12)
    assert p_better == pytest.approx(stats.fisher_exact([[3, 7], [9, 1]], alternative="greater").pvalue, rel=1e-12)


def test_two_tables_convolve_their_hypergeometric_laws():
    # Each table 2 vs 2 runs with 2 successes: current successes 0, 1, 2 with probability 1/6, 4/6, 1/6.
    # Current 0 of 4 over both: P = (1/6)^2 = 1/36; at least 0: 1.
    assert stratified_exact_test([(2, 2, 0, 2), (2, 2, 0, 2)]) == (pytest.approx(1 / 36), pytest.approx(1.0))
    # Current 1 of 4: P(total <= 1) = 1/36 + 2 * (1/6)(4/6) = 9/36; at least 1: 1 - 1/36.
    assert stratified_exact_test([(1, 2, 1, 2), (2, 2, 0, 2)]) == (pytest.approx(9 / 36), pytest.approx(35 / 36))


def test_tables_with_fixed_margins_cannot_be_tested():
    assert stratified_exact_test([(5, 5, 5, 5), (0, 5, 0, 5)]) is None
    assert stratified_exact_test([(5, 5, 5, 5), (2, 5, 0, 5)]) == pytest.approx(stratified_exact_test([(2, 5, 0, 5)]))


@pytest.mark.parametrize("rate", [0.2, 0.5, 0.9])
def test_the_exact_test_never_exceeds_its_level_under_the_null(rate):
    # Two instances, 4 runs per side, every run succeeding with the same probability: summing the binomial
    # probabilities of all 5^4 outcomes, P(p_worse <= alpha) stays at or below alpha.
    law = stats.binom.pmf(np.arange(5), 4, rate)
    outcomes = [(law[b1] * law[c1] * law[b2] * law[c2], stratified_exact_test([(b1, 4, c1, 4), (b2, 4, c2, 4)]))
                for b1, c1, b2, c2 in itertools.product(range(5), repeat=4)]
    for alpha in (0.01, 0.05, 0.2):
        assert sum(prob for prob, result in outcomes if result is not None and result[0] <= alpha) <= alpha


def test_holm_adjusts_step_down_and_leaves_untestable_out():
    # Sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1: 0.02, 0.03, 0.06, max(0.06, 0.04).
    assert holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert holm([None, 0.01, 0.02]) == [None, pytest.approx(0.02), pytest.approx(0.02)]
    assert holm([0.6, 0.9]) == [1.0, 1.0]


def test_holm_keeps_the_family_wise_error_of_independent_uniform_p_values():
    # Rejecting any of m true nulls means min p < alpha / m: probability 1 - (1 - alpha/m)^m <= alpha.
    rng = np.random.default_rng(0)
    p_values = rng.random((20000, 4))
    rejected = np.mean([min(holm(list(row))) < 0.05 for row in p_values])
    assert rejected == pytest.approx(1 - (1 - 0.05 / 4) ** 4, abs=3 * np.sqrt(0.05 / 20000))


def test_mean_shift_is_relative_to_the_baseline_mean():
    assert mean_shift([100.0, 102.0, 98.0], [103.0, 101.0, 102.0]) == pytest.approx(0.02)


def test_one_sided_effects_do_not_let_opposite_shifts_cancel():
    assert one_sided_effects([0.04, -0.04, 0.0, 0.0]) == (pytest.approx(0.01), pytest.approx(0.01))
    assert one_sided_effects([0.02, 0.02]) == (pytest.approx(0.02), 0.0)
