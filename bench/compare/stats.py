"""Statistics for compare: a stratified rank-sum test, an exact stratified test of success rates, Holm's step-down."""
import numpy as np
from scipy import stats


def rounded(values, step):
    """`values` on a grid of `step` (grid indices), so that values closer than the tolerance tie; step 0 keeps them."""
    values = np.asarray(values, dtype=float)
    return np.round(values / step) if step > 0 else values


def stratified_rank_test(strata):
    """Van Elteren's stratified Wilcoxon rank-sum test over (baseline, current) samples per stratum.

    Returns one-sided p-values (p_worse, p_better): current stochastically larger / smaller than baseline,
    or None when no stratum has two distinct values (no ordering could be evidence). Each stratum is one
    problem instance; its seeds are the sample. Normal approximation, ties corrected.
    """
    score = variance = 0.0
    for baseline, current in strata:
        baseline = np.asarray(baseline, dtype=float)
        current = np.asarray(current, dtype=float)
        n_cur, n_base = len(current), len(baseline)
        if n_cur == 0 or n_base == 0:
            continue
        pooled = np.concatenate([current, baseline])
        total = n_cur + n_base
        u_current = stats.rankdata(pooled)[:n_cur].sum() - n_cur * (n_cur + 1) / 2
        _, tie_sizes = np.unique(pooled, return_counts=True)
        tie_term = float((tie_sizes ** 3 - tie_sizes).sum()) / (total * (total - 1))
        weight = 1.0 / (total + 1)
        score += weight * (u_current - n_cur * n_base / 2)
        variance += weight ** 2 * n_cur * n_base / 12 * ((total + 1) - tie_term)
    if variance <= 1e-12:
        return None
    z = score / np.sqrt(variance)
    return float(stats.norm.sf(z)), float(stats.norm.cdf(z))


def stratified_exact_test(strata):
    """Exact conditional test of equal success odds over 2x2 tables (the exact form of the CMH test).

    `strata`: (baseline successes, baseline runs, current successes, current runs) per instance. Given each
    table's margins the current successes are hypergeometric; their total is the convolution over strata.
    Returns one-sided p-values (p_worse, p_better): P(total <= observed), P(total >= observed); None when
    every table's margins fix it (all runs succeeded, or none).
    """
    pmf, observed, low = np.ones(1), 0, 0
    for base_hits, base_runs, cur_hits, cur_runs in strata:
        total, hits = base_runs + cur_runs, base_hits + cur_hits
        support = np.arange(max(0, cur_runs - (total - hits)), min(cur_runs, hits) + 1)
        pmf = np.convolve(pmf, stats.hypergeom.pmf(support, total, hits, cur_runs))
        observed, low = observed + cur_hits, low + support[0]
    if len(pmf) == 1:
        return None
    at = observed - low
    return float(min(1.0, pmf[:at + 1].sum())), float(min(1.0, pmf[at:].sum()))


def holm(p_values):
    """Holm's step-down adjusted p-values (family-wise error at most alpha when rejecting adjusted p < alpha);
    None entries (tests that cannot reject) are left out of the family and stay None."""
    tested = [i for i, p in enumerate(p_values) if p is not None]
    adjusted, running = list(p_values), 0.0
    for rank, i in enumerate(sorted(tested, key=lambda i: p_values[i])):
        running = max(running, min(1.0, (len(tested) - rank) * p_values[i]))
        adjusted[i] = running
    return adjusted


def paired_log_ratio_test(log_ratios):
    """One-sample t-test of paired log time ratios (current / baseline) against 0: one-sided (p_slower,
    p_faster), or None with fewer than two values or none that differ."""
    values = np.asarray(log_ratios, dtype=float)
    values = values[np.isfinite(values)]
    if len(values) < 2 or np.ptp(values) == 0:
        return None
    result = stats.ttest_1samp(values, 0.0)
    half = float(stats.t.sf(abs(result.statistic), len(values) - 1))
    return (half, 1.0 - half) if result.statistic > 0 else (1.0 - half, half)


def mean_shift(baseline, current):
    """Relative change of the mean, current over baseline (+0.02 = current mean 2 % larger)."""
    return float(np.mean(current)) / float(np.mean(baseline)) - 1.0


def one_sided_effects(shifts):
    """(mean worsening, mean improvement) over instances: each instance's shift counts only in its own
    direction, so opposite shifts on two instances do not cancel."""
    shifts = np.asarray(shifts, dtype=float)
    return float(np.maximum(shifts, 0).mean()), float(np.maximum(-shifts, 0).mean())
