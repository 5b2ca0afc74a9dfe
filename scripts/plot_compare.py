#!/usr/bin/env python3
"""Plot `sievedem compare`'s table: a run's mass hold-up against the Richman-Wang prediction.

    python3 scripts/plot_compare.py DIR/compare.csv [-o DIR/compare.png]

Reads compare.csv (one header row naming the columns as "name [unit]") and compare.json beside it
(the parameters: run file, ratio, zone, ...) and draws three panels: the measured and the predicted hold-up m_t against time t,
the same against the Richman-Wang time t* = [1 - (1+r)^2/(1+Delta)^2] t sqrt(g/sigma) (thesis
eq. 3-4-1, t from the first output), and the measured and predicted mass flow rates per output
interval. The title names the case (the run folder's name and its scene's sieve parameters, read
from the run file the table names with python/sievedem when it is there), never its full path.
Exits with status 2 and one line on stderr when the file or a column it needs is
missing. Needs Debian's python3-matplotlib and python3-numpy.
"""
import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "python"))
import sievedem  # noqa: E402

TALK = {"font.size": 13, "axes.titlesize": 14, "axes.labelsize": 13, "xtick.labelsize": 12,
        "ytick.labelsize": 12, "legend.fontsize": 12, "figure.titlesize": 15}

NEEDED = ("time", "tstar", "m_t_measured", "m_t_predicted", "t_mid", "measured_rate",
          "predicted_rate_window", "measured_rate_interval")


class TableError(Exception):
    pass


def read_table(path):
    """-> (parameters from the JSON beside the table ({} without one), {name: (unit, values)})."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise TableError(f"{path}: cannot be read: {e.strerror}")
    meta_path = os.path.splitext(path)[0] + ".json"
    meta = {}
    if os.path.exists(meta_path):
        try:
            with open(meta_path, encoding="utf-8") as f:
                meta = json.load(f)
        except (OSError, ValueError) as e:
            raise TableError(f"{meta_path}: cannot be read: {e}")
    rows = [ln for ln in lines if ln.strip()]
    if not rows:
        raise TableError(f"{path}: no header line")
    columns = []
    for field in rows[0].split(","):
        name, _, unit = field.strip().partition(" [")
        columns.append((name, unit.rstrip("]")))
    data = [[] for _ in columns]
    for number, line in enumerate(rows[1:], start=2):
        fields = line.split(",")
        if len(fields) != len(columns):
            raise TableError(f"{path}: data line {number}: {len(fields)} fields, header has "
                             f"{len(columns)}")
        for j, text in enumerate(fields):
            try:
                data[j].append(float(text))
            except ValueError:
                raise TableError(f"{path}: data line {number}: '{text}' is not a number")
    table = {name: (unit, np.array(values)) for (name, unit), values in zip(columns, data)}
    for name in NEEDED:
        if name not in table:
            raise TableError(f"{path}: column '{name}' is missing")
    return meta, table


def meta_value(meta, key):
    """A parameter of compare.json as text (None when absent or null)."""
    v = meta.get(key)
    return None if v is None else f"{v:.6g}" if isinstance(v, float) else str(v)


def case_title(meta, table_path):
    """The case, not its path: "<run folder>: S2 = ... σ, α = ..., Vn² = ..., Γ = ..." from the run
    file compare.json names (its scene), else that folder's name, else the table's."""
    run_path = meta.get("run")
    if run_path:
        try:
            return sievedem.load_run(run_path, allow_incomplete=True).case_title()
        except sievedem.LoadError:
            folder = run_path if not run_path.endswith(".h5") else os.path.dirname(run_path)
            return os.path.basename(os.path.normpath(folder)) or run_path
    return os.path.basename(os.path.dirname(os.path.abspath(table_path)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("table", help="compare.csv written by `sievedem compare`")
    parser.add_argument("-o", "--output", help="PNG to write (default: compare.png beside the table)")
    args = parser.parse_args()
    out = args.output or os.path.join(os.path.dirname(os.path.abspath(args.table)), "compare.png")
    try:
        meta, t = read_table(args.table)
    except TableError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2

    time, tstar = t["time"][1], t["tstar"][1]
    measured, predicted = t["m_t_measured"][1], t["m_t_predicted"][1]
    ratio = meta_value(meta, "ratio [1]")
    zone = meta_value(meta, "zone")

    plt.rcParams.update(TALK)
    fig, axes = plt.subplots(1, 3, figsize=(19, 6.2), constrained_layout=True)
    ax = axes[0]
    ax.plot(time, measured, "k.-", label="measured (DEM), mass_holdup_remaining")
    ax.plot(time, predicted, "C3--", label="Richman-Wang from the measured T, ν, v")
    ax.set_xlabel("time $t$ [s]")
    ax.set_ylabel("mass hold-up $m_t$ (dimensionless)")
    ax.legend()
    ax.set_title("hold-up against time")

    ax = axes[1]
    ax.plot(tstar, measured, "k.-", label="measured (DEM)")
    ax.plot(tstar, predicted, "C3--", label="Richman-Wang")
    ax.set_xlabel(r"$t^* = [1-(1+r)^2/(1+\Delta)^2]\,t\,\sqrt{g/\sigma}$ (dimensionless)")
    ax.set_ylabel("mass hold-up $m_t$ (dimensionless)")
    ax.legend()
    ax.set_title("hold-up against t* (thesis eq. 3-4-1)")

    ax = axes[2]
    mid = t["t_mid"][1][1:]
    ax.plot(mid, t["measured_rate_interval"][1][1:], ".", color="0.6", label="measured, per interval")
    ax.plot(mid, t["measured_rate"][1][1:], "k-", label="measured, windowed slope")
    ax.plot(mid, t["predicted_rate_window"][1][1:], "C3--", label="predicted $QA$, same window")
    unit = t["measured_rate"][0]
    ax.set_xlabel("time $t$ (interval midpoint) [s]")
    ax.set_ylabel(f"mass flow rate through the sieve [{unit}]")
    ax.legend()
    title = "mass flow rate"
    if ratio is not None and not math.isnan(float(ratio)):
        title += f": measured/predicted = {float(ratio):.3g}"
    ax.set_title(title)

    title = f"{case_title(meta, args.table)}: measured hold-up against Richman-Wang"
    if zone is not None:
        title += f" (T, ν, v of zone {zone})"
    fig.suptitle(title)
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
