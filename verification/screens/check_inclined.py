#!/usr/bin/python3
"""ctest verification.inclined (reduced, seconds): the inclined-screen sweep (scenes/sweeps/inclined.toml)
with runs of 0.4 s, then verification/screens/inclined.py on it. Checks the machinery, and what holds for
any run length: every case conserves mass (fed + initial = passed + discharged + on the deck, to the
rounding of the sums); the 12 mm class passes nothing (geometry: a sphere passes the square hole of four
bumps only if its radius plus the bump radius is below S/√2, 6 + 1.67 > 7.07 mm); the efficiencies are
window passed over window fed, recomputed from each case's feed_classes.csv; the table's mean and 95 %
interval are the replicas' (Student t on 2 dof); the table follows the CSV convention.

    check_inclined.py SIEVEDEM SOURCE_DIR WORK_DIR
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

BIN, SRC, WORK = sys.argv[1:4]
PY = sys.executable
T975_2 = 4.30265272975  # Student t_{0.975} on 2 dof (table, 12 digits): 3 replicas


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


shutil.rmtree(WORK, ignore_errors=True)
sweep = [BIN, "sweep", os.path.join(SRC, "scenes", "sweeps", "inclined.toml"), "-o", WORK, "-j", "2",
         "--progress", "none", "--heartbeat", "0", "--set", "run.duration=0.4", "--set", "feed.window_start=0.2"]
if subprocess.run(sweep).returncode != 0:
    fail(" ".join(sweep) + " failed")
script = [PY, os.path.join(SRC, "verification", "screens", "inclined.py"), WORK]
if subprocess.run(script).returncode != 0:
    fail(" ".join(script) + " failed")
# A sweep that is not complete is refused (exit 2), not averaged.
case0 = sorted(os.listdir(os.path.join(WORK, "cases")))[0]
s0 = os.path.join(WORK, "cases", case0, "summary.json")
os.rename(s0, s0 + ".away")
if subprocess.run(script, capture_output=True).returncode != 2:
    fail("inclined.py did not refuse a sweep with a case missing its summary.json")
os.rename(s0 + ".away", s0)

eff = {}
for case in sorted(os.listdir(os.path.join(WORK, "cases"))):
    d = os.path.join(WORK, "cases", case)
    with open(os.path.join(d, "summary.json")) as f:
        s = json.load(f)
    total_in = s["fed_mass"] + s["initial_mass"]
    total_out = s["passed_mass"] + s["discharged_mass"] + s["bed_mass"]
    # Sums of ~100 masses each: a relative 1e-12 is far above their rounding, far below one sphere.
    if abs(total_in - total_out) > 1e-12 * total_in:
        fail(f"{case}: fed + initial {total_in} kg != passed + discharged + bed {total_out} kg")
    with open(os.path.join(d, "feed_classes.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if len(rows) != 2:
        fail(f"{case}: {len(rows)} classes in feed_classes.csv, expected 2")
    if float(rows[1]["passed_mass [kg]"]) != 0.0:
        fail(f"{case}: the 12 mm class passed the 10.8 mm mesh")
    for k, r in enumerate(rows, start=1):
        wf, wp = float(r["window_fed_mass [kg]"]), float(r["window_passed_mass [kg]"])
        e = wp / wf if wf > 0 else math.nan
        # feed_classes.csv writes 9 significant digits: each mass within 5e-9 relative (leading digit 1),
        # the ratio within 1e-8.
        ek = s[f"efficiency_class_{k}"]
        if not ((math.isnan(e) and ek is None) or math.isclose(e, ek if ek is not None else math.nan, rel_tol=1e-8, abs_tol=1e-15)):
            fail(f"{case}: efficiency_class_{k} {s[f'efficiency_class_{k}']} != {wp}/{wf}")
    key = case.rsplit("_seed-", 1)[0]
    eff.setdefault(key, []).append(s["undersize_efficiency"])

with open(os.path.join(WORK, "inclined.csv"), newline="") as f:
    table = list(csv.DictReader(f))
if len(table) != 6:
    fail(f"inclined.csv: {len(table)} rows, expected 6 (3 inclinations x 2 amplitudes)")
means = sorted(sum(v) / len(v) for v in eff.values())
got = sorted(float(r["E_under_mean [1]"]) for r in table)
for m, g in zip(means, got):
    if not math.isclose(m, g, rel_tol=1e-12):
        fail(f"inclined.csv: E_under_mean {g} is not a replica mean ({means})")
for r in table:
    m, sd, lo = float(r["E_under_mean [1]"]), float(r["E_under_sd [1]"]), float(r["E_under_lo95 [1]"])
    if not math.isclose(m - lo, T975_2 * sd / math.sqrt(3), rel_tol=1e-9, abs_tol=1e-15):
        fail(f"inclined.csv: interval half-width {m - lo} != t sd/sqrt(3) = {T975_2 * sd / math.sqrt(3)}")
conv = [PY, os.path.join(SRC, "python", "tests", "csv_convention.py"), os.path.join(WORK, "inclined.csv")]
if subprocess.run(conv).returncode != 0:
    fail("inclined.csv breaks the CSV convention")
print("verification.inclined: OK (machinery, mass balance, geometry; run length 0.4 s, 3 seeds)")
