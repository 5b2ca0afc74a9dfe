"""Shared helpers of the thesis study scripts: read a sweep's index.csv and its cases' series.csv."""
import csv
import math
import os


def read_csv(path):
    """Rows of a CSV as dicts keyed by the column name without its "[unit]"."""
    with open(path, newline="") as f:
        r = csv.reader(f)
        head = [h.split(" [")[0] for h in next(r)]
        return [dict(zip(head, row)) for row in r]


def num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def read_index(sweep_dir):
    rows = read_csv(os.path.join(sweep_dir, "index.csv"))
    for r in rows:
        for k, v in list(r.items()):
            if k not in ("name", "status", "packing"):
                v2 = v.strip('"')
                r[k] = num(v2) if v2 not in ("safe", "thesis") else v2
    return rows


def read_series(case_dir):
    """time, mass_holdup, mass_holdup_remaining lists of one case (empty when missing)."""
    p = os.path.join(case_dir, "series.csv")
    if not os.path.exists(p):
        return [], [], []
    rows = read_csv(p)
    return ([num(r["time"]) for r in rows], [num(r["mass_holdup"]) for r in rows],
            [num(r["mass_holdup_remaining"]) for r in rows])


def mean_sd(xs):
    xs = [x for x in xs if math.isfinite(x)]
    if not xs:
        return math.nan, math.nan, 0
    m = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else math.nan
    return m, sd, len(xs)


def find_sievedem(hint=None):
    for c in ([hint] if hint else []) + ["build-sweep/sievedem", "build/sievedem"]:
        if c and os.path.exists(c):
            return os.path.abspath(c)
    return None
