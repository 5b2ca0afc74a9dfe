"""make_report.py on synthetic matrices whose effects are set here: a real aperture, friction and
limit-energy effect is found (agrees), no effect gives no agreement, an effect against the thesis
gives disagrees, and cases from two builds are refused (exit 2)."""
import itertools
import json
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPORT = os.path.join(HERE, os.pardir, "make_report.py")


def matrix(tmp, q_of, replicas=3, seed=5, provenance=None):
    rng = np.random.default_rng(seed)
    rows = []
    i = 0
    for mu, S2, al, v in itertools.product([0.03, 0.8], [0.0104, 0.0108, 0.0112], [0.25, 0.5, 1.0], [0.0, 1.0, 2.0, 3.0]):
        for r in range(replicas):
            q = q_of(mu, S2, al, v) + rng.normal(0, 0.5)
            rows.append(f"{i},c{i},complete,{mu},{S2},{al},{v},{r + 1},p,{r},{q},1.0,30,5.37e-6")
            if provenance:
                os.makedirs(os.path.join(tmp, "cases", f"c{i}"))
                with open(os.path.join(tmp, "cases", f"c{i}", "summary.json"), "w") as f:
                    json.dump({"provenance": provenance(i)}, f)
            i += 1
    with open(os.path.join(tmp, "index.csv"), "w") as f:
        f.write("index [1],name,status,mu,S2,alpha,vn2,seed,packing,replica [1],flow_rate [1/s],"
                "simulated_seconds [s],wall_seconds [s],dt [s]\n" + "\n".join(rows) + "\n")


def report(tmp):
    p = subprocess.run([sys.executable, REPORT, "--matrix", str(tmp), "-o", os.path.join(tmp, "R.md"),
                        "--figures", os.path.join(tmp, "fig")], capture_output=True, text=True)
    return p.returncode, (open(os.path.join(tmp, "R.md")).read() if p.returncode == 0 else p.stderr)


def section(text, n):
    return text.split(f"## {n}.")[1].split("\n## ")[0]


def test_real_effects_are_found(tmp_path):
    # q grows by 1.6/s from 1.04σ to 1.12σ, drops by 3/s with friction, peaks at E_n = 1.5 (gσ).
    matrix(tmp_path, lambda mu, S2, al, v: 10 + (S2 - 0.0108) * 2000 - (3 if mu == 0.8 else 0)
           + 1.5 * (al * al * v) * (3 - al * al * v) / 2.25)
    rc, text = report(tmp_path)
    assert rc == 0, text
    assert "Verdict: **agrees**" in section(text, 1)
    assert "Verdict: **agrees**" in section(text, 2)
    assert "limit energy exists: **agrees**" in section(text, 4)


def test_no_effect_does_not_agree_and_a_reversed_one_disagrees(tmp_path):
    matrix(tmp_path, lambda mu, S2, al, v: 10.0, seed=9)
    rc, text = report(tmp_path)
    assert rc == 0, text
    for k in (1, 2):
        assert "Verdict: **agrees**" not in section(text, k), section(text, k)
    assert "limit energy exists: **agrees**" not in section(text, 4)
    rev = tmp_path / "rev"
    rev.mkdir()
    matrix(rev, lambda mu, S2, al, v: 10 - (S2 - 0.0108) * 2000)
    rc, text = report(rev)
    assert "Verdict: **disagrees**" in section(text, 1)


def test_two_builds_are_refused(tmp_path):
    matrix(tmp_path, lambda *k: 10.0, replicas=1,
           provenance=lambda i: {"commit": "abc" if i < 10 else "def", "host": f"h{i}", "started_utc": str(i)})
    rc, err = report(tmp_path)
    assert rc == 2 and "2 different builds" in err and "commit" in err, err
    one = tmp_path / "one"
    one.mkdir()
    matrix(one, lambda *k: 10.0, replicas=1, provenance=lambda i: {"commit": "abc", "host": f"h{i}"})
    rc, text = report(one)
    assert rc == 0 and "commit abc" in text, text


def test_case5_from_another_build_is_refused(tmp_path):
    # The matrix from commit abc; a Case 5 sweep from def must not be reported beside it, one from abc may.
    m = tmp_path / "m"
    m.mkdir()
    matrix(m, lambda *k: 10.0, replicas=1, provenance=lambda i: {"commit": "abc", "host": f"h{i}"})
    for commit, expect in (("def", 2), ("abc", 0)):
        c5 = tmp_path / f"c5-{commit}"
        os.makedirs(c5 / "cases" / "k0")
        with open(c5 / "cases" / "k0" / "summary.json", "w") as f:
            json.dump({"provenance": {"commit": commit, "host": "x"}}, f)
        with open(c5 / "index.csv", "w") as f:
            f.write("index [1],name,status,S2,alpha,seed,packing,replica [1],flow_rate [1/s],simulated_seconds [s],"
                    "wall_seconds [s],dt [s]\n0,k0,complete,0.0108,0.5,1,p,0,4.0,1.0,30,5.37e-6\n")
        p = subprocess.run([sys.executable, REPORT, "--matrix", str(m), "--case5", str(c5), "-o", str(tmp_path / "R.md"),
                            "--figures", str(tmp_path / "fig")], capture_output=True, text=True)
        assert p.returncode == expect, (commit, p.stderr)
        if expect == 2:
            assert "another build" in p.stderr and "commit def" in p.stderr, p.stderr
