#!/usr/bin/python3
"""ctest verification.screens (reduced, < 1 min): runs run_study.py with R = 2 and short runs, then checks
the machinery end to end, not physics: the files are written and follow the CSV convention; every
replica's k is partition.csv's; near_mesh.csv's mean, sd, se and 95 % interval and the Welch t and dof of
near_mesh_tests.csv agree with a recomputation here (numpy, the t table); every verdict is one of the
allowed words and agrees with its p and sign; the report is marked reduced; the 1.1 S2 class passed
nothing (geometry: d > S2, true of any run length); a report over runs of two builds is refused (exit 2).

    check_ci.py SIEVEDEM SOURCE_DIR WORK_DIR
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np

BIN, SRC, WORK = sys.argv[1:4]
HERE = os.path.join(SRC, "verification", "screens")
PY = sys.executable
T975_1 = 12.706205  # Student t_{0.975} on 1 dof (table): R = 2


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def rows(name):
    with open(os.path.join(WORK, name), newline="") as f:
        return list(csv.DictReader(f))


shutil.rmtree(WORK, ignore_errors=True)
cmd = [PY, os.path.join(HERE, "run_study.py"), "--sievedem", BIN, "-o", WORK, "-R", "2"]
if subprocess.run(cmd).returncode != 0:
    fail(f"{' '.join(cmd)} failed")
for n in ("near_mesh.csv", "near_mesh_replicas.csv", "near_mesh_tests.csv", "REPORT.md", "near_mesh.png"):
    if not os.path.exists(os.path.join(WORK, n)):
        fail(f"{WORK}/{n} not written")
with open(os.path.join(WORK, "near_mesh.png"), "rb") as f:
    if f.read(8) != b"\x89PNG\r\n\x1a\n":
        fail("near_mesh.png is not a PNG")
conv = [PY, os.path.join(SRC, "python", "tests", "csv_convention.py"), WORK, "near_mesh.csv", "near_mesh_replicas.csv",
        "near_mesh_tests.csv"]
if subprocess.run(conv).returncode != 0:
    fail("the CSV convention")

# Every replica's k from its run's partition.csv (last time; nan with nothing passed is k = 0).
rep = rows("near_mesh_replicas.csv")
if len(rep) != 2 * (3 + 1 + 1 + 1):
    fail(f"near_mesh_replicas.csv: {len(rep)} rows, expected 12 (2 seeds × 6 feed-classes)")
ks = {}
for r in rep:
    with open(os.path.join(WORK, "runs", r["feed [text]"], f"seed-{r['seed [1]']}", "partition.csv")) as f:
        part = list(csv.DictReader(f))
    t_end = max(float(p["time [s]"]) for p in part)
    cls = [p for p in part if float(p["time [s]"]) == t_end and abs(float(p["d_over_S2 [1]"]) - float(r["d_over_S2 [1]"])) < 1e-9]
    if len(cls) != 1:
        fail(f"run {r['feed [text]']} seed {r['seed [1]']}: class {r['d_over_S2 [1]']} not in its partition.csv")
    k = float(cls[0]["rate_constant [1/s]"])
    k = 0.0 if math.isnan(k) and float(cls[0]["passed_mass [kg]"]) == 0.0 else k
    if abs(k - float(r["rate_constant [1/s]"])) > 1e-9 * max(1.0, abs(k)):  # 10 significant digits written
        fail(f"replica k {r['rate_constant [1/s]']} != partition.csv's {k}")
    if float(r["d_over_S2 [1]"]) > 1.0 and float(cls[0]["passed_mass [kg]"]) != 0.0:
        fail(f"the 1.1 S2 class passed in {r['feed [text]']} seed {r['seed [1]']}: d > S2 cannot pass")
    ks.setdefault((r["feed [text]"], r["class [1]"]), []).append(k)

# Per-class statistics, recomputed: sd with ddof = 1, se = sd/sqrt 2, interval mean ± t_{0.975,1} se.
for r in rows("near_mesh.csv"):
    x = np.array(ks[(r["feed [text]"], r["class [1]"])])
    m, sd = x.mean(), x.std(ddof=1)
    want = {"k_mean [1/s]": m, "k_sd [1/s]": sd, "k_se [1/s]": sd / math.sqrt(2),
            "k_ci95_low [1/s]": m - T975_1 * sd / math.sqrt(2), "k_ci95_high [1/s]": m + T975_1 * sd / math.sqrt(2)}
    for col, v in want.items():
        # 1e-6 relative: the t table's 8 digits; the CSV's 10 digits
        if abs(float(r[col]) - v) > 1e-6 * max(abs(v), abs(m), 1e-12):
            fail(f"near_mesh.csv {r['feed [text]']} class {r['class [1]']} {col} = {r[col]}, recomputed {v}")

# Welch t and dof of mixture - mono, recomputed from the replicas; verdicts against p and sign.
mono = {"1": "mono-080", "2": "mono-095", "3": "mono-110"}
tests = rows("near_mesh_tests.csv")
if len(tests) != 7:
    fail(f"near_mesh_tests.csv: {len(tests)} tests, expected 7 (3 mixture-mono, 4 trend)")
for i, t in enumerate(tests):
    v, p, d = t["verdict [text]"], float(t["p [1]"]), float(t["difference [1/s]"])
    if i < 3:
        a, b = np.array(ks[("mix", str(i + 1))]), np.array(ks[(mono[str(i + 1)], str(i + 1))])
        va, vb = a.var(ddof=1) / 2, b.var(ddof=1) / 2
        if va + vb > 0:
            tw = (a.mean() - b.mean()) / math.sqrt(va + vb)
            dof = (va + vb) ** 2 / (va ** 2 + vb ** 2)  # n - 1 = 1 for both
            if abs(float(t["t [1]"]) - tw) > 1e-6 * abs(tw) or abs(float(t["dof [1]"]) - dof) > 1e-6 * dof:
                fail(f"{t['test [text]']}: t {t['t [1]']} dof {t['dof [1]']}, recomputed {tw} {dof}")
        ok = {"hindered": p < 0.05 and d < 0, "helped": p < 0.05 and d > 0, "unresolved": not p < 0.05}
        if v.startswith("unresolved (no spread") or v.startswith("none passes"):
            ok[v] = math.isnan(p)
    else:
        ok = {"falls": p < 0.05, "unresolved": not p < 0.05}
    if not ok.get(v, False):
        fail(f"{t['test [text]']}: verdict '{v}' with p = {p}, difference {d}")

with open(os.path.join(WORK, "REPORT.md")) as f:
    rep_text = f.read()
for s in ("Reduced run", "R = 2", "Build: ", "Command: ", "wall time"):
    if s not in rep_text:
        fail(f"REPORT.md lacks '{s}'")

# Runs of two builds in one report are refused: alter one run's recorded commit, rebuild the report.
sj = os.path.join(WORK, "runs", "mono-095", "seed-2", "summary.json")
with open(sj) as f:
    s = json.load(f)
s["provenance"]["commit"] = "0000000-other"
with open(sj, "w") as f:
    json.dump(s, f)
p = subprocess.run(cmd + ["--reuse"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
if p.returncode != 2 or "different builds" not in p.stdout:
    fail(f"a report over two builds was not refused (exit {p.returncode}): {p.stdout[-500:]}")
print("verification.screens: ok")
