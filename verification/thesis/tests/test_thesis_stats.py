"""thesis_stats: the tests' false-positive rate under no effect is the stated α (within the binomial
error of the number of simulated studies), real effects are found, and the numbers match hand-worked
cases."""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
import thesis_stats as ts  # noqa: E402

# For K simulated studies, the count of p < α is binomial(K, α): its 4-sd band around α·K is the
# tolerance (a correct test fails it with probability ~6e-5; the rng seeds are fixed, so the outcome
# is reproducible).


def _band(k, alpha=ts.ALPHA):
    sd = math.sqrt(k * alpha * (1 - alpha))
    return alpha * k - 4 * sd, alpha * k + 4 * sd


def test_paired_by_hand():
    # d = {1, 2, 3}: mean 2, sd 1, se 1/√3, t = 2√3 = 3.4641 with 2 dof; two-sided p = 0.07418
    # (Student's table: t(0.95, 2) = 2.920, t(0.975, 2) = 4.303); CI 2 ± 4.303/√3.
    t = ts.paired([1.0, 2.0, 3.0])
    assert abs(t.effect - 2) < 1e-15
    assert abs(t.ci_high - (2 + 4.302653 / math.sqrt(3))) < 1e-5
    assert 0.05 < t.p < 0.10 and abs(t.p - 0.07418) < 1e-4
    assert t.verdict == "unresolved"
    assert ts.paired([-5.0, -6.0, -5.5, -6.5]).verdict == "disagrees"
    assert ts.paired([5.0, 6.0, 5.5, 6.5]).verdict == "agrees"


def test_paired_false_positive_rate_is_alpha():
    rng = np.random.default_rng(7)
    K = 4000
    hits = sum(ts.paired(rng.normal(0, 1, 12)).p < ts.ALPHA for _ in range(K))
    lo, hi = _band(K)
    assert lo < hits < hi, hits


def test_sign_test_by_hand():
    # 24 of 24 positive: p = 2·2^-24.
    k, n, p = ts.sign_test([1.0] * 24)
    assert (k, n) == (24, 24) and abs(p - 2 * 2.0 ** -24) < 1e-20


def test_permutation_peak_null_and_effect():
    rng = np.random.default_rng(11)
    x = np.array([0.25, 0.5, 1, 2, 3])
    K = 400
    hits = 0
    for _ in range(K):
        curves = [(x, 5 + rng.normal(0, 1, len(x))) for _ in range(6)]
        hits += ts.permutation_peak(curves, n_perm=199, seed=int(rng.integers(1 << 30)), n_boot=0).p < ts.ALPHA
    lo, hi = _band(K)
    assert lo < hits < hi, hits
    # A real interior maximum (q = 5 + 2·x(3 − x)/2.25, peak 2 above the ends) under the same noise.
    curves = [(x, 5 + 2 * x * (3 - x) / 2.25 + rng.normal(0, 1, len(x))) for _ in range(6)]
    t = ts.permutation_peak(curves, n_perm=999)
    assert t.verdict == "agrees" and t.p < 0.01 and t.ci_low > 0


def test_permutation_correlation():
    rng = np.random.default_rng(3)
    x = np.arange(12.0)
    assert ts.permutation_correlation(x, x + rng.normal(0, 0.5, 12)).verdict == "agrees"
    K = 300
    hits = sum(ts.permutation_correlation(x, rng.normal(0, 1, 12), n_perm=199,
                                          seed=int(rng.integers(1 << 30)), n_boot=0).p < ts.ALPHA for _ in range(K))
    lo, hi = _band(K)
    assert lo < hits < hi, hits


def test_replicas_to_resolve():
    # 12 groups, no between-group spread beyond replica noise: sd_d² = 2σ_r²/R with σ_r = 1, R = 1,
    # effect 0.3; target = 12·0.09/t² (t(0.975, 11) = 2.200985) = 0.22293; R' = 2/0.22293 = 8.97 → 9.
    s = ts.replicas_to_resolve(math.sqrt(2.0), 12, 0.3, 1.0, 1)
    assert "≈ 9 replicas" in s, s
    assert "cannot resolve" in ts.replicas_to_resolve(3.0, 12, 0.3, 0.1, 5)
    assert "unknown" in ts.replicas_to_resolve(1.0, 12, 0.3, math.nan, 1)
