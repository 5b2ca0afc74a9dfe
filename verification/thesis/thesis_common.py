"""Shared helpers of the thesis study scripts: read a sweep's index and its cases' series.csv, with
the package python/sievedem (load_sweep, read_csv_table)."""
import csv
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir, "python"))
import sievedem  # noqa: E402

TEXT_COLUMNS = ("name", "status", "packing")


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
    """The sweep's cases (sievedem.load_sweep: index.h5, else index.csv) as dicts keyed by column name:
    name, status and packing as text, axis values "safe"/"thesis" as text, everything else a float
    (nan where not a number)."""
    sweep = sievedem.load_sweep(sweep_dir)
    rows = []
    for k in range(len(sweep.table["name"])):
        r = {}
        for name, values in sweep.table.items():
            v = values[k]
            if name in TEXT_COLUMNS:
                r[name] = str(v)
            elif isinstance(v, str):
                v2 = v.strip('"')
                r[name] = num(v2) if v2 not in ("safe", "thesis") else v2
            else:
                r[name] = float(v)
        rows.append(r)
    return rows


def read_series(case_dir):
    """time, mass_holdup, mass_holdup_remaining lists of one case (empty when missing)."""
    p = os.path.join(case_dir, "series.csv")
    if not os.path.exists(p):
        return [], [], []
    s = sievedem.read_csv_table(p)
    return ([float(x) for x in s["time"]], [float(x) for x in s["mass_holdup"]],
            [float(x) for x in s["mass_holdup_remaining"]])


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
