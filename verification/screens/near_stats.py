"""Statistics of the near-mesh study (issue 18 item 4): a class's replica summary with its Student-t
95 % interval, Welch's two-sample test (mixture against monosized), the one-sided paired test of
"k falls as d -> S2" and the verdicts at alpha = 0.05. Pure functions, checked by hand in
tests/test_near_stats.py."""
import math

from scipy import stats

ALPHA = 0.05


def summary(xs):
    """mean, sample sd, standard error sd/sqrt(n), and the Student-t 95 % interval mean +- t_{0.975,n-1} se
    of the replicas xs (nan entries are an error of the caller: a class without a fit is reported, not
    averaged)."""
    n = len(xs)
    if n < 2:
        raise ValueError(f"a summary needs at least 2 replicas, got {n}")
    mean = sum(xs) / n
    sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (n - 1))
    se = sd / math.sqrt(n)
    half = stats.t.ppf(0.975, n - 1) * se
    return {"n": n, "mean": mean, "sd": sd, "se": se, "lo": mean - half, "hi": mean + half}


def welch(a, b):
    """Welch's t-test of mean(a) - mean(b): t = d / sqrt(sa²/na + sb²/nb), Welch–Satterthwaite degrees of
    freedom, two-sided p. None when both samples have no spread (t undefined)."""
    sa, sb = summary(a), summary(b)
    va, vb = sa["sd"] ** 2 / sa["n"], sb["sd"] ** 2 / sb["n"]
    d = sa["mean"] - sb["mean"]
    if va + vb == 0.0:
        return {"diff": d, "t": math.nan, "dof": math.nan, "p": math.nan}
    t = d / math.sqrt(va + vb)
    dof = (va + vb) ** 2 / (va ** 2 / (sa["n"] - 1) + vb ** 2 / (sb["n"] - 1))
    p = 2.0 * stats.t.sf(abs(t), dof)
    return {"diff": d, "t": t, "dof": dof, "p": p}


def mix_verdict(w):
    """hindered (the mixture's k below the monosized one's), helped (above), or unresolved (p >= alpha, or
    no spread in either sample so no test)."""
    if not math.isfinite(w["p"]):
        return "unresolved (no spread in either sample)"
    if w["p"] >= ALPHA:
        return "unresolved"
    return "hindered" if w["diff"] < 0 else "helped"


def one_sided_greater(diffs):
    """One-sided one-sample t-test of H1: mean(diffs) > 0 (paired replicas: diffs[i] = x_i - y_i of one
    replica). Returns mean, se, t, dof and p."""
    s = summary(diffs)
    if s["se"] == 0.0:
        p = 0.0 if s["mean"] > 0 else 1.0  # every replica's difference equal: no sampling spread
        return {"mean": s["mean"], "se": 0.0, "t": math.inf if s["mean"] > 0 else math.nan,
                "dof": s["n"] - 1, "p": p}
    t = s["mean"] / s["se"]
    return {"mean": s["mean"], "se": s["se"], "t": t, "dof": s["n"] - 1, "p": stats.t.sf(t, s["n"] - 1)}


def welch_greater(a, b):
    """One-sided Welch test of H1: mean(a) > mean(b) (independent runs, as the monosized feeds are)."""
    w = welch(a, b)
    if not math.isfinite(w["t"]):
        p = 0.0 if w["diff"] > 0 else 1.0
        return {"mean": w["diff"], "se": 0.0, "t": w["t"], "dof": w["dof"], "p": p}
    return {"mean": w["diff"], "se": abs(w["diff"] / w["t"]) if w["t"] else math.nan, "t": w["t"],
            "dof": w["dof"], "p": stats.t.sf(w["t"], w["dof"])}


def trend_verdict(r):
    return "falls" if r["p"] < ALPHA else "unresolved"
