#!/usr/bin/python3
"""Screening efficiency of the inclined, continuously fed screen against the deck's inclination (issue 18
item 5), from a sweep of scenes/sweeps/inclined.toml:

    sievedem sweep scenes/sweeps/inclined.toml -o OUT
    verification/screens/inclined.py OUT [--csv OUT/inclined.csv]

Per (inclination, vibration amplitude) cell it takes every replica (the feed.seed axis) case's
summary.json: the undersize efficiency E_u = undersize mass passed / undersize mass fed over the
steady-state window [feed.window_start, end] (procedure/feed.hpp), each class's efficiency and, from
feed_classes.csv, out/fed = (mass passed + discharged) / mass fed over the window (1 at steady state,
below 1 while the bed still grows: efficiencies of a run short of steady state are transients), and
writes their mean, sample sd and Student-t 95 % interval over the replicas (near_stats.summary). A cell
with a case that did not finish, or with fewer than 2 replicas, is refused (exit 2): its interval
would not be one. Output: a table on stdout and a CSV (one quantity a column, units in the names)."""
import argparse
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from near_stats import summary  # noqa: E402


def refuse(msg):
    print(f"inclined.py: {msg}", file=sys.stderr)
    sys.exit(2)


def column(header, axis):
    """The index.csv column of an axis: its name, then the unit in brackets."""
    for h in header:
        if h.split(" [")[0] == axis:
            return h
    refuse(f"index.csv has no column for the axis '{axis}' (columns: {', '.join(header)}): is it a sweep of "
           f"scenes/sweeps/inclined.toml?")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweep", help="the sweep's output folder (index.csv, cases/)")
    ap.add_argument("--csv", help="where to write the table (default SWEEP/inclined.csv)")
    a = ap.parse_args()
    index = os.path.join(a.sweep, "index.csv")
    if not os.path.isfile(index):
        refuse(f"{index}: no such file (run `sievedem sweep scenes/sweeps/inclined.toml -o {a.sweep}` first)")
    with open(index, newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        rows = list(reader)
    name_col, th_col, va_col = column(header, "name"), column(header, "theta"), column(header, "vamp")
    cells = {}
    for r in rows:
        path = os.path.join(a.sweep, "cases", r[name_col], "summary.json")
        if not os.path.isfile(path):
            refuse(f"{path}: missing (the case did not finish: rerun the sweep, it resumes)")
        with open(path) as f:
            s = json.load(f)
        if s.get("interrupted") not in (None, "no", False):
            refuse(f"{path}: the run was interrupted")
        if "undersize_efficiency" not in s:
            refuse(f"{path}: no undersize_efficiency (not a fed run)")
        # The steady-state check: over the window, the mass leaving (passed + discharged) against the
        # mass fed; 1 at steady state, below 1 while the bed on the deck still grows.
        with open(os.path.join(a.sweep, "cases", r[name_col], "feed_classes.csv"), newline="") as f:
            fc = list(csv.DictReader(f))
        wfed = sum(float(c["window_fed_mass [kg]"]) for c in fc)
        wout = sum(float(c["window_passed_mass [kg]"]) + float(c["window_discharged_mass [kg]"]) for c in fc)
        s["out_over_fed"] = wout / wfed if wfed > 0 else math.nan
        key = (float(r[th_col]), r[va_col])
        cells.setdefault(key, []).append(s)
    out_rows = []
    classes = 0
    for (theta, vamp), runs in sorted(cells.items()):
        if len(runs) < 2:
            refuse(f"inclination {theta:g} deg, vamp {vamp}: {len(runs)} replica(s); a 95 % interval needs 2 or more")
        classes = max(classes, max(int(k.rsplit("_", 1)[1]) for k in runs[0] if k.startswith("efficiency_class_")))
        row = {"inclination [deg]": theta, "velocity_amplitude [toml]": vamp, "replicas [1]": len(runs),
               "window_start [s]": runs[0]["efficiency_window_start"],
               "duration [s]": runs[0].get("simulated_seconds", math.nan)}
        quantities = [("out_over_fed", "out_over_fed"), ("undersize_efficiency", "E_under")] + [(f"efficiency_class_{k}", f"E_class_{k}")
                                                             for k in range(1, classes + 1)]
        for key, label in quantities:
            xs = [r.get(key) for r in runs]
            if any(x is None or (isinstance(x, float) and math.isnan(x)) for x in xs):
                for q in ("mean", "sd", "lo95", "hi95"):
                    row[f"{label}_{q} [1]"] = math.nan  # a class not fed in the window of some replica
                continue
            st = summary([float(x) for x in xs])
            row[f"{label}_mean [1]"], row[f"{label}_sd [1]"] = st["mean"], st["sd"]
            row[f"{label}_lo95 [1]"], row[f"{label}_hi95 [1]"] = st["lo"], st["hi"]
        out_rows.append(row)
    path = a.csv or os.path.join(a.sweep, "inclined.csv")
    names = list(out_rows[0].keys())
    for r in out_rows:
        names += [k for k in r if k not in names]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        # The amplitude column is the axis's TOML text, [vx, vy, vz] in m/s (a [toml] column, as the index's).
        w.writerow(names)
        for r in out_rows:
            w.writerow([r.get(n, math.nan) for n in names])
    print(f"{'theta [deg]':>11} {'vamp [m/s]':>20} {'R':>2} {'out/fed (95 % CI)':>22} {'E_under (95 % CI)':>22}"
          + "".join(f" {'E_class_' + str(k):>22}" for k in range(1, classes + 1)))
    for r in out_rows:
        def cell(label):
            m, lo, hi = r[f"{label}_mean [1]"], r[f"{label}_lo95 [1]"], r[f"{label}_hi95 [1]"]
            return f"{m:.3f} [{lo:.3f}, {hi:.3f}]"
        print(f"{r['inclination [deg]']:>11g} {r['velocity_amplitude [toml]']:>20} {r['replicas [1]']:>2} "
              f"{cell('out_over_fed'):>22} {cell('E_under'):>22}" + "".join(f" {cell('E_class_' + str(k)):>22}" for k in range(1, classes + 1)))
    print(f"window [{out_rows[0]['window_start [s]']:g} s, end], run length {out_rows[0]['duration [s]']} s; "
          f"written to {path}")


if __name__ == "__main__":
    main()
