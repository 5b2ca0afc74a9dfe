"""Hand-worked checks of near_stats (the values below are worked on paper from the formulas and the
printed t tables, not taken from the code's output)."""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import near_stats as ns  # noqa: E402


def test_summary_by_hand():
    # [1, 2, 3]: mean 2, sd 1, se 1/sqrt(3); t_{0.975, 2} = 4.302653 (table), half-width 4.302653/sqrt(3).
    s = ns.summary([1.0, 2.0, 3.0])
    assert s["n"] == 3 and s["mean"] == 2.0
    assert abs(s["sd"] - 1.0) < 1e-15
    assert abs(s["se"] - 1.0 / math.sqrt(3.0)) < 1e-15
    half = 4.302653 / math.sqrt(3.0)  # table value to 7 digits: 1e-6 relative
    assert abs(s["hi"] - (2.0 + half)) < 1e-5 and abs(s["lo"] - (2.0 - half)) < 1e-5


def test_summary_refuses_one_replica():
    try:
        ns.summary([1.0])
    except ValueError:
        return
    raise AssertionError("one replica accepted")


def test_welch_by_hand():
    # a = [1,2,3]: var 1, va = 1/3; b = [2,4,6,8]: var 20/3, vb = 5/3; t = (2 - 5)/sqrt(2) = -2.121320;
    # dof = 2² / ((1/3)²/2 + (5/3)²/3) = 4 / (1/18 + 25/27) = 4.075472. Two-sided p at t = 2.1213 with
    # ~4.08 dof: t_{0.95, 4} = 2.132 (p = 0.10) and t_{0.95, 5} = 2.015 (p = 0.10 at 2.015), so 0.09 < p < 0.11.
    w = ns.welch([1.0, 2.0, 3.0], [2.0, 4.0, 6.0, 8.0])
    assert abs(w["diff"] + 3.0) < 1e-15
    assert abs(w["t"] + 3.0 / math.sqrt(2.0)) < 1e-12
    assert abs(w["dof"] - 4.0 / (1.0 / 18.0 + 25.0 / 27.0)) < 1e-12
    assert 0.09 < w["p"] < 0.11
    assert ns.mix_verdict(w) == "unresolved"


def test_verdicts_hindered_and_helped():
    # Means 1 and 5, sd 0.1 each, n = 3: t = -4/sqrt(2 × 0.01/3) = -49, far past any table value.
    lo, hi = [0.9, 1.0, 1.1], [4.9, 5.0, 5.1]
    assert ns.mix_verdict(ns.welch(lo, hi)) == "hindered"
    assert ns.mix_verdict(ns.welch(hi, lo)) == "helped"
    assert ns.mix_verdict(ns.welch([0.0, 0.0], [0.0, 0.0])).startswith("unresolved")


def test_one_sided_by_hand():
    # diffs [1,2,3]: t = 2/(1/sqrt 3) = 3.4641 on 2 dof; t_{0.95,2} = 2.920 < t < t_{0.975,2} = 4.303,
    # so 0.025 < p < 0.05: "falls". The opposite sign: p > 0.95.
    r = ns.one_sided_greater([1.0, 2.0, 3.0])
    assert abs(r["t"] - 2.0 * math.sqrt(3.0)) < 1e-12 and r["dof"] == 2
    assert 0.025 < r["p"] < 0.05 and ns.trend_verdict(r) == "falls"
    r = ns.one_sided_greater([-1.0, -2.0, -3.0])
    assert r["p"] > 0.95 and ns.trend_verdict(r) == "unresolved"
    # Welch one-sided of the hand case above, reversed: t = +2.1213, p half the two-sided one.
    r = ns.welch_greater([2.0, 4.0, 6.0, 8.0], [1.0, 2.0, 3.0])
    assert 0.045 < r["p"] < 0.055
