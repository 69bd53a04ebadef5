"""A two-sample test for counts: do two count dictionaries come from the same distribution?

Pearson's chi-square test of homogeneity on the 2 x K table of counts (scipy's ``chi2_contingency``),
outcomes seen fewer than ``MIN_EXPECTED`` times in both samples together pooled into one bin so that
the chi-square approximation holds. The statistic's null distribution depends on the shot counts
(expected cell counts ``n_i * pooled frequency``), so the tolerance follows from the shots rather than
from a fixed distance; a test fails when the p-value is below ``alpha``.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import chi2_contingency

MIN_EXPECTED = 10


def homogeneity_pvalue(a: dict, b: dict) -> float:
    keys = sorted(set(a) | set(b))
    table = np.array([[a.get(k, 0) for k in keys], [b.get(k, 0) for k in keys]], dtype=float)
    big = table.sum(axis=0) >= MIN_EXPECTED
    cols = [table[:, big]] + ([table[:, ~big].sum(axis=1, keepdims=True)] if (~big).any() else [])
    table = np.concatenate(cols, axis=1)
    table = table[:, table.sum(axis=0) > 0]
    if table.shape[1] < 2:
        return 1.0  # one outcome only, in both samples
    return float(chi2_contingency(table, correction=False)[1])


def assert_same_distribution(a: dict, b: dict, alpha: float = 1e-4, what: str = "") -> None:
    p = homogeneity_pvalue(a, b)
    assert p >= alpha, f"{what}: counts differ (chi-square homogeneity p = {p:.2e} < {alpha}): {a} vs {b}"
