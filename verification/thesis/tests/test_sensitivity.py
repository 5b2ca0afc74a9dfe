"""sensitivity.seeds_needed: the number of pairs it returns gives the stated power (80 %) for a 5 %
change, measured by simulating paired studies of that size (and half as many pairs fall well short)."""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
import sensitivity as sens  # noqa: E402
import thesis_stats as ts  # noqa: E402


def _power(r, sd, delta, k, rng):
    return sum(ts.paired(rng.normal(delta, sd, r)).p < ts.ALPHA for _ in range(k)) / k


def test_seeds_needed_by_hand():
    # Normal approximation: R ≈ ((z_0.975 + z_0.80)·sd/δ)² = ((1.95996 + 0.84162)·0.2/0.05)² = 125.6;
    # Student's t adds about one to two pairs at this size.
    r = sens.seeds_needed(0.2, 1.0)
    assert 126 <= r <= 129, r
    assert math.isnan(sens.seeds_needed(float("nan"), 1.0))
    assert sens.seeds_needed(0.001, 1.0) == 2


def test_seeds_needed_gives_the_power():
    # sd/δ = 1.6: R is about 23. Power from K = 3000 simulated studies has a binomial sd of
    # √(0.8·0.2/3000) = 0.0073; the t-based R is the smallest with power ≥ 0.80 up to the small
    # error of the (t + t) approximation of the noncentral t (< 0.01 at this R), so the band is
    # 0.80 − 0.035 … 0.80 + 0.06 (R rounds up, so the power at R may exceed 0.80 by one pair's gain).
    rng = np.random.default_rng(11)
    sd, q = 0.08, 1.0
    r = sens.seeds_needed(sd, q)
    p_r = _power(r, sd, sens.RESOLVE * q, 3000, rng)
    assert 0.765 < p_r < 0.86, (r, p_r)
    p_small = _power(max(2, r // 2), sd, sens.RESOLVE * q, 3000, rng)
    assert p_small < 0.70, (r, p_small)


def _study(rng, slope, seeds=8, x=(1.0, 1.4, 1.9, 2.2, 2.5)):
    # Each packing its own level (sd 0.7, removed by the seed means) plus noise sd 0.5 per run.
    qs = [dict() for _ in x]
    for s in range(seeds):
        level = 4.0 + rng.normal(0, 0.7)
        for k, xk in enumerate(x):
            qs[k][s] = level + slope * xk + rng.normal(0, 0.5)
    return qs, list(x)


def test_trend_false_positive_rate_is_alpha():
    rng = np.random.default_rng(5)
    K = 3000
    hits = sum(sens.trend(*_study(rng, 0.0))[3] < ts.ALPHA for _ in range(K))
    sd = math.sqrt(K * ts.ALPHA * (1 - ts.ALPHA))
    assert ts.ALPHA * K - 4 * sd < hits < ts.ALPHA * K + 4 * sd, hits


def test_trend_recovers_a_slope():
    # The 95 % interval covers the true slope in 95 % of studies (binomial 4-sd band), and a slope of
    # 1 1/s per unit x (se ≈ 0.5/√(8·Σ(x−x̄)²) = 0.08) is found in nearly every study.
    rng = np.random.default_rng(6)
    K = 2000
    cover = found = 0
    for _ in range(K):
        b, lo, hi, p, n = sens.trend(*_study(rng, 1.0))
        assert n == 8
        cover += lo < 1.0 < hi
        found += p < ts.ALPHA
    sd = math.sqrt(K * 0.95 * 0.05)
    assert 0.95 * K - 4 * sd < cover < 0.95 * K + 4 * sd, cover
    assert found > 0.99 * K, found
