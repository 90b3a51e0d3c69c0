"""Statistics for compare: a stratified rank-sum test over seeds and a relative median shift."""
import numpy as np
from scipy import stats


def stratified_rank_test(strata):
    """Van Elteren's stratified Wilcoxon rank-sum test over (baseline, current) samples per stratum.

    Returns one-sided p-values (p_worse, p_better): current stochastically larger / smaller than baseline.
    Each stratum is one problem instance; its seeds are the sample. Normal approximation, ties corrected.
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
    if variance <= 0:
        return 1.0, 1.0
    z = score / np.sqrt(variance)
    return float(stats.norm.sf(z)), float(stats.norm.cdf(z))


def median_shift(baseline, current):
    """Relative change of the median, current over baseline (+0.02 = current median 2 % larger)."""
    base = float(np.median(baseline))
    return float(np.median(current)) / base - 1.0
