"""sieving_rate.py's pure-Python parts: the q fit (hand-worked series, and the cases of the C++ fit's
own test, tests/study/flow_fit_test.cpp, whose definition it transcribes), the Welch and paired
tests (hand-worked values, scipy's), the LAMMPS hold-up counting, and the exit status on bad input."""
import math
import os
import sys


HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import sieving_rate as sr  # noqa: E402


# ---------------------------------------------------------------- the fit

def test_fit_by_hand_whole_series():
    # t = 0, 1, 2; m = 10, 9, 7 never reaches m(0)/2 = 5: the whole series. t mean 1, m mean 26/3;
    # slope = [(-1)(10 - 26/3) + 0 + (1)(7 - 26/3)] / 2 = (-4/3 - 5/3)/2 = -1.5 -> q = 1.5.
    q, t1, n = sr.flow_fit([0.0, 1.0, 2.0], [10.0, 9.0, 7.0])
    assert abs(q - 1.5) < 1e-15 and t1 == 2.0 and n == 3


def test_fit_by_hand_stops_at_the_first_half():
    # m = 10, 8, 5, 4: m(2) = 5 <= 5 is the first sample at half: window 0..2 (the 4 left out);
    # slope of (0,10), (1,8), (2,5): [(-1)(10 - 23/3) + (1)(5 - 23/3)]/2 = (-7/3 - 8/3)/2 = -2.5.
    q, t1, n = sr.flow_fit([0.0, 1.0, 2.0, 3.0], [10.0, 8.0, 5.0, 4.0])
    assert abs(q - 2.5) < 1e-15 and t1 == 2.0 and n == 3
    # Halved at the very first step after t0: the window keeps two samples.
    q, t1, n = sr.flow_fit([0.0, 1.0, 2.0], [10.0, 4.0, 3.0])
    assert abs(q - 6.0) < 1e-15 and n == 2


def test_fit_is_the_cpp_definition():
    # tests/study/flow_fit_test.cpp: m = 20 - 10 t until t = 1.5, then 5: q = 10 over t0 = 0 ... 1,
    # 101 samples; {20, 19, 18, 17} -> 1; no drop -> exactly 0 over all samples; one sample -> NaN.
    t = [0.01 * i for i in range(201)]
    m = [20 - 10 * x if x < 1.5 else 5.0 for x in t]
    q, t1, n = sr.flow_fit(t, m)
    assert abs(q - 10.0) < 1e-9 and abs(t1 - 1.0) < 1e-12 and n == 101
    assert abs(sr.flow_fit([0, 1, 2, 3], [20, 19, 18, 17])[0] - 1.0) < 1e-12
    z = sr.flow_fit([0, 1, 2], [5, 5, 5])
    assert z[0] == 0.0 and z[2] == 3
    assert math.isnan(sr.flow_fit([0], [5])[0])
    # time_to_fraction: m reaches 10 at t = 1 exactly, interpolated between samples.
    assert abs(sr.time_to_fraction(t, m, 0.5) - 1.0) < 1e-9
    assert abs(sr.time_to_fraction([0, 1], [10, 0], 0.5) - 0.5) < 1e-15
    assert math.isnan(sr.time_to_fraction([0, 1], [10, 9], 0.5))


def test_fit_sees_a_wrong_slope():
    # A fit that could not fail would pass this too: a series with q = 2 must not give 1.9 or 2.1.
    t = [0.01 * i for i in range(101)]
    q = sr.flow_fit(t, [20 - 2 * x for x in t])[0]
    assert abs(q - 2.0) < 1e-12 and abs(q - 2.1) > 0.05


# ---------------------------------------------------------------- the tests

def test_welch_by_hand():
    # a = 1, 2, 3, 4: mean 2.5, var 5/3; b = 2, 4, 6, 8: mean 5, var 20/3; se^2 = 5/12 + 5/3 = 25/12,
    # t = -2.5/sqrt(25/12) = -sqrt(3) = -1.7320508; nu = (25/12)^2 / ((5/12)^2/3 + (5/3)^2/3)
    # = (625/144) / (425/432) = 75/17 = 4.4117647. p: scipy's ttest_ind(equal_var=False) = 0.15165.
    w = sr.welch_test([1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 8.0])
    assert abs(w["t"] + math.sqrt(3)) < 1e-12
    assert abs(w["nu"] - 75 / 17) < 1e-12
    from scipy import stats
    ref = stats.ttest_ind([1, 2, 3, 4], [2, 4, 6, 8], equal_var=False)
    assert abs(w["p"] - ref.pvalue) < 1e-12
    assert 0.10 < w["p"] < 0.20 and not w["significant"]
    # the level is the test's: p = 0.1517 is significant at 0.2, not at 0.15 (p < level, two-sided)
    assert sr.welch_test([1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 8.0], level=0.2)["significant"]
    assert not sr.welch_test([1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 8.0], level=0.15)["significant"]
    half = stats.t.ppf(0.975, 75 / 17) * math.sqrt(25 / 12)
    assert abs(w["ci_hi"] - (-2.5 + half)) < 1e-12 and abs(w["ci_lo"] - (-2.5 - half)) < 1e-12
    # resolution: (t_{0.975} + t_{0.8}) se at nu = 75/17
    assert abs(w["resolution"] - (stats.t.ppf(0.975, 75 / 17) + stats.t.ppf(0.8, 75 / 17)) * math.sqrt(25 / 12)) < 1e-12


def test_welch_finds_a_real_difference():
    w = sr.welch_test([10.0, 10.1, 9.9, 10.05], [11.0, 11.1, 10.9, 11.05])
    assert w["significant"] and w["p"] < 1e-4 and w["ci_hi"] < 0


def test_paired_by_hand():
    # d = 1, 2, 3: mean 2, sd 1, se 1/sqrt 3, t = 2 sqrt 3 = 3.4641 on 2 dof, two-sided p = 0.07418;
    # CI 2 +- 4.302653/sqrt 3.
    p = sr.paired_test([2.0, 4.0, 6.0], [1.0, 2.0, 3.0])
    assert abs(p["t"] - 2 * math.sqrt(3)) < 1e-12 and p["nu"] == 2
    assert abs(p["p"] - 0.07418) < 1e-4 and not p["significant"]
    assert sr.paired_test([2.0, 4.0, 6.0], [1.0, 2.0, 3.0], level=0.08)["significant"]
    assert abs(p["ci_hi"] - (2 + 4.302653 / math.sqrt(3))) < 1e-5


def test_paired_roundoff_is_zero():
    # Two codes equal to round-off make d = 1e-15-ish: counted as 0, no t of their own.
    p = sr.paired_test([3.0, 4.0, 5.0], [3.0 + 1e-14, 4.0 - 2e-14, 5.0 + 3e-15])
    assert p["d"] == [0.0, 0.0, 0.0] and p["p"] == 1.0 and not p["significant"]


# ---------------------------------------------------------------- the LAMMPS count

def _dump(path, frames):
    with open(path, "w") as f:
        for step, atoms in frames:
            f.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(atoms)}\nITEM: BOX BOUNDS pp mm pp\n"
                    f"0 0.04\n-0.1 0.5\n0 0.04\nITEM: ATOMS id y\n")
            for i, y in atoms:
                f.write(f"{i} {y!r}\n")


def test_holdup_count(tmp_path):
    # 3 spheres, floor at rest (amp 0): the criterion is y < -0.01. Step 0: all on; step 10: sphere 2
    # below (passed), step 20: sphere 3 deleted (passed), sphere 2 back above (a "return": still passed).
    path = str(tmp_path / "d.dump")
    _dump(path, [(0, [(1, 0.05), (2, 0.02), (3, 0.03)]), (0, [(1, 0.05), (2, 0.02), (3, 0.03)]),
                 (10, [(1, 0.05), (2, -0.0101), (3, 0.0)]), (20, [(1, 0.05), (2, -0.009)])])
    t, n, back = sr.read_holdup_dump(path, 0.1, 0.0, 1.0, 3)
    assert t == [0.0, 1.0, 2.0] and n == [3, 2, 1] and back == 1


def test_bad_input_exit_2(tmp_path):
    assert sr.main(["--sievedem", "/nonexistent/sievedem", "--out", str(tmp_path)]) == 2
    assert sr.main(["--sievedem", "/bin/true", "--out", str(tmp_path), "--replicas", "2"]) == 2
