"""Tests that decide the thesis study's verdicts (issue 16): each conclusion of the thesis is a
hypothesis, tested against a no-effect model over the matched cases, with an effect size and its 95 %
confidence interval; the verdict is agrees / disagrees / unresolved at a stated significance, and an
unresolved verdict says how many replicas per cell would resolve the observed effect.

Units: the cell means of q (1/s) or whatever the caller passes; nothing here knows the physics.
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy import stats as _st

ALPHA = 0.05  # two-sided significance of every verdict


@dataclass
class Test:
    name: str            # what was tested, e.g. "paired t over 24 (μ, α, Vn²) groups"
    effect: float        # the effect in the thesis's direction (> 0: as the thesis says)
    ci_low: float        # its 95 % confidence interval
    ci_high: float
    p: float             # two-sided p-value against no effect
    n: int               # independent units (groups) the test used
    verdict: str = ""    # agrees | disagrees | unresolved
    replicas_needed: str = ""  # for unresolved: what would resolve it

    def line(self, unit=""):
        u = f" {unit}" if unit else ""
        s = (f"{self.name}: effect {self.effect:+.3g}{u} (95 % CI {self.ci_low:+.3g} … {self.ci_high:+.3g}{u}), "
             f"p = {self.p:.2g}, n = {self.n} → **{self.verdict}** at α = {ALPHA}")
        return s + (f"; {self.replicas_needed}" if self.replicas_needed else "")


def decide(t: Test) -> Test:
    """agrees: p < α with the effect in the thesis's direction; disagrees: p < α against it; else
    unresolved."""
    if not math.isfinite(t.p) or t.p >= ALPHA:
        t.verdict = "unresolved"
    else:
        t.verdict = "agrees" if t.effect > 0 else "disagrees"
    return t


def paired(diffs, name="paired t"):
    """Paired t-test of matched differences d_g = q_thesis-larger − q_thesis-smaller over groups g
    (the unit is the group: within a group the two cases share everything but the factor tested).
    Effect: the mean difference, CI from Student's t with n − 1 degrees of freedom."""
    d = np.asarray([x for x in diffs if math.isfinite(x)], dtype=float)
    n = len(d)
    if n < 2:
        return decide(Test(name, float(d.mean()) if n else math.nan, math.nan, math.nan, math.nan, n))
    m, sd = float(d.mean()), float(d.std(ddof=1))
    se = sd / math.sqrt(n)
    if se == 0:
        p = 0.0 if m != 0 else 1.0
        return decide(Test(name, m, m, m, p, n))
    tq = _st.t.ppf(0.975, n - 1)
    p = float(2 * _st.t.sf(abs(m / se), n - 1))
    return decide(Test(f"{name} over {n} groups", m, m - tq * se, m + tq * se, p, n))


def sign_test(diffs):
    """Exact two-sided sign test (binomial, p = 1/2 under no effect): no assumption on the shape of
    the differences' distribution. Returns (positive count, n, p)."""
    d = [x for x in diffs if math.isfinite(x) and x != 0]
    k = sum(x > 0 for x in d)
    return k, len(d), float(_st.binomtest(k, len(d), 0.5).pvalue) if d else math.nan


def replicas_to_resolve(diff_sd, n_groups, effect, within_sd, replicas):
    """How many replicas per cell would make the paired test of the observed mean effect significant
    (at α, with the t quantile of n_groups − 1 degrees of freedom, i.e. |t| = |effect|·√n/sd_d reaching
    t_crit). The variance of a group's difference is σ_b² + 2σ_r²/R (σ_b: the true between-group spread
    of the effect, σ_r: one run's spread about its cell mean, R replicas per cell), so
    σ_b² = max(0, sd_d² − 2σ_r²/R) and the target sd_d'² = n·effect²/t_crit² needs
    R' = 2σ_r² / (target − σ_b²). Returns a sentence."""
    if not (math.isfinite(diff_sd) and math.isfinite(effect) and n_groups >= 2):
        return "too few groups to say"
    if not math.isfinite(within_sd):
        return "the replicas' spread is unknown (one replica per cell): run replicas to say"
    tcrit = _st.t.ppf(1 - ALPHA / 2, n_groups - 1)
    target = n_groups * effect ** 2 / tcrit ** 2
    sb2 = max(0.0, diff_sd ** 2 - 2 * within_sd ** 2 / replicas)
    if target <= sb2 or effect == 0:
        return ("more replicas cannot resolve it: the effect varies between groups more than its mean "
                f"(between-group sd of the difference ≈ {math.sqrt(sb2):.2g})")
    r = 2 * within_sd ** 2 / (target - sb2)
    return f"≈ {max(replicas + 1, math.ceil(r))} replicas per cell would resolve an effect of this size"


def _curvature_weights(x):
    """w with w·q = the x² coefficient c of the least-squares parabola through (x, q), x scaled to
    [0, 1] (c is linear in q: the last row of the Vandermonde matrix's pseudo-inverse)."""
    x = np.asarray(x, float)
    xs = (x - x.min()) / (x.max() - x.min())
    return np.linalg.pinv(np.vander(xs, 3))[0]


def _usable(curves):
    return [(np.asarray(x, float), np.asarray(q, float)) for x, q in curves
            if len(x) >= 3 and np.all(np.isfinite(np.asarray(q, float)))]


def peak_statistic(curves):
    """Mean over groups of the normalised curvature −c/|q̄| of a least-squares parabola
    q ≈ a + b·x + c·x² through each group's curve (x: the levels, scaled to [0, 1]): > 0 when the
    curves bend down, as a maximum inside the range does."""
    s = [-(_curvature_weights(x) @ q) / max(abs(q.mean()), 1e-300) for x, q in _usable(curves)]
    return float(np.mean(s)) if s else math.nan


def permutation_peak(curves, n_perm=2000, seed=1, n_boot=1000, name="permutation test of a peak inside the range"):
    """A maximum inside the range of levels against no effect of the level: under no effect the
    levels' labels are exchangeable within each group, so the levels are permuted within every group
    at once and the statistic (peak_statistic) recomputed; p = (1 + #{perm ≥ observed}) / (1 + N)
    for each tail, the smaller doubled for the two-sided verdict. The CI is the percentile interval
    of the statistic over bootstrap resamples of the groups."""
    rng = np.random.default_rng(seed)
    curves = _usable(curves)
    obs = peak_statistic(curves)
    if not math.isfinite(obs):
        return decide(Test(name, math.nan, math.nan, math.nan, math.nan, 0))
    per_group = []  # each group's statistic: for the observed order, then for n_perm permutations
    null = np.zeros(n_perm)
    for x, q in curves:
        w = _curvature_weights(x) / max(abs(q.mean()), 1e-300)
        per_group.append(-(w @ q))
        perms = rng.permuted(np.tile(q, (n_perm, 1)), axis=1)
        null += -(perms @ w)
    null /= len(curves)
    hi = (1 + np.sum(null >= obs)) / (1 + n_perm)
    lo = (1 + np.sum(null <= obs)) / (1 + n_perm)
    p = min(1.0, 2 * min(hi, lo))
    per_group = np.asarray(per_group)
    boot = per_group[rng.integers(0, len(curves), (n_boot, len(curves)))].mean(axis=1) if n_boot else []
    ci = np.percentile(boot, [2.5, 97.5]) if n_boot else (math.nan, math.nan)
    return decide(Test(f"{name} ({len(curves)} groups, {n_perm} permutations)", obs, float(ci[0]), float(ci[1]),
                       float(p), len(curves)))


def _rank_corr_rows(rx, ry):
    """Pearson correlation of rx with every row of ry (ranks: Spearman's ρ)."""
    a = rx - rx.mean()
    b = ry - ry.mean(axis=-1, keepdims=True)
    return (b @ a) / np.sqrt((a @ a) * np.sum(b * b, axis=-1))


def permutation_correlation(x, y, n_perm=2000, seed=1, n_boot=1000, name="Spearman ρ"):
    """Spearman's ρ(x, y) with a permutation p-value (y permuted against x, two-sided on |ρ|) and a
    bootstrap percentile CI."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    rng = np.random.default_rng(seed)
    rx, ry = _st.rankdata(x), _st.rankdata(y)
    rho = float(_rank_corr_rows(rx, ry[None, :])[0])
    null = _rank_corr_rows(rx, rng.permuted(np.tile(ry, (n_perm, 1)), axis=1))
    p = (1 + np.sum(np.abs(null) >= abs(rho) - 1e-12)) / (1 + n_perm)
    ci = (math.nan, math.nan)
    if n_boot:
        i = rng.integers(0, len(x), (n_boot, len(x)))
        bx, by = _st.rankdata(x[i], axis=1), _st.rankdata(y[i], axis=1)
        keep = (np.ptp(bx, axis=1) > 0) & (np.ptp(by, axis=1) > 0)  # resamples with a defined ρ
        a = bx[keep] - bx[keep].mean(axis=1, keepdims=True)
        b = by[keep] - by[keep].mean(axis=1, keepdims=True)
        boot = np.sum(a * b, axis=1) / np.sqrt(np.sum(a * a, axis=1) * np.sum(b * b, axis=1))
        if len(boot):
            ci = np.percentile(boot, [2.5, 97.5])
    return decide(Test(f"{name} over {len(x)} cases", rho, float(ci[0]), float(ci[1]), float(p), len(x)))
