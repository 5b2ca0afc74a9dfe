#!/usr/bin/env python3
"""Plot a sievedem run file: mass hold-up against time, and time-averaged y-zone profiles.

    python3 scripts/plot_run.py RUN.h5 -o OUTDIR [--average-from T] [--no-holdup]

Draws OUTDIR/holdup.png (series `mass_holdup` against series `time`, titled by the run's folder
name and the scene's sieve parameters S2/σ, α, Vn², Γ as /scene gives them) and, when the file has
/profiles, OUTDIR/profiles.png: the time averages of `solid_fraction` and `granular_temperature`
over the profile outputs at t >= T (all of them by default), against the zone centre height
(zone_lower + zone_upper) / 2. --no-holdup draws no holdup.png (a run without a sieve has no
hold-up). Axis labels carry the units stored with the datasets.
Exits with status 2 and one line on stderr when the file or a dataset it needs is missing.
Works on a run still being written (the writer takes no file lock): it uses the complete rows.
Reads the file with the package python/sievedem (found beside this script).
Needs Debian's python3-h5py, python3-matplotlib and python3-numpy.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "python"))
import sievedem  # noqa: E402

PROFILE_FIELDS = ("solid_fraction", "granular_temperature")
LABELS = {
    "time": "time $t$",
    "mass_holdup": "mass hold-up $m_t$",
    "solid_fraction": r"solid fraction $\nu$",
    "granular_temperature": "granular temperature $T$",
}
TALK = {"font.size": 13, "axes.titlesize": 14, "axes.labelsize": 13, "xtick.labelsize": 12,
        "ytick.labelsize": 12, "legend.fontsize": 12, "figure.titlesize": 14}


class RunFileError(Exception):
    pass


def label(name, unit):
    words = LABELS.get(name, name.replace("_", " "))
    if unit in ("1", ""):
        return f"{words} (dimensionless)"
    return f"{words} [$\\mathrm{{{unit}}}$]"


def need_unit(table, name, where, path):
    if name not in table:
        raise RunFileError(f"{path}: dataset /{where}/{name} is missing")
    if table.units.get(name) is None:
        raise RunFileError(f"{path}: dataset /{where}/{name} has no 'unit' attribute")
    return table.units[name]


def read_holdup(run):
    time_unit = need_unit(run.series, "time", "series", run.run_file)
    m_unit = need_unit(run.series, "mass_holdup", "series", run.run_file)
    if len(run.series["time"]) == 0:
        raise RunFileError(f"{run.run_file}: the series are empty")
    remaining = run.series.get("mass_holdup_remaining")
    return run.series["time"], time_unit, run.series["mass_holdup"], m_unit, remaining


def read_profiles(run, average_from):
    p, path = run.profiles, run.run_file
    for name in ("zone_lower", "zone_upper", "time") + PROFILE_FIELDS:
        need_unit(p, name, "profiles", path)
    centre = 0.5 * (p["zone_lower"] + p["zone_upper"])
    t = p["time"]
    keep = t >= average_from
    if not keep.any():
        raise RunFileError(f"{path}: no profile output at t >= {average_from} {p.units['time']}")
    fields = {name: (p[name][keep].mean(axis=0), p.units[name]) for name in PROFILE_FIELDS}
    return centre, p.units["zone_lower"], fields, (t[keep][0], t[keep][-1], int(keep.sum()), p.units["time"])


def plot_holdup(path, holdup, title):
    time, time_unit, m, m_unit, remaining = holdup
    with plt.rc_context(TALK):
        fig, ax = plt.subplots(figsize=(8, 5.5), constrained_layout=True)
        ax.plot(time, m, lw=2, label="on the sieve (centre above the floor by > r, thesis eq. 2-8-2)")
        if remaining is not None:
            ax.plot(time, remaining, lw=2, ls="--", label="not yet passed (centre above floor − d)")
            ax.legend(loc="best")
        ax.set_xlabel(label("time", time_unit))
        ax.set_ylabel(label("mass_holdup", m_unit))
        ax.set_title(f"mass hold-up — {title}")
        ax.grid(True, alpha=0.3)
        fig.savefig(path, dpi=150)
        plt.close(fig)


def plot_profiles(path, profiles, title):
    centre, height_unit, fields, (t0, t1, n, t_unit) = profiles
    with plt.rc_context(TALK):
        fig, axes = plt.subplots(1, len(fields), figsize=(11, 5.5), sharey=True, constrained_layout=True)
        for ax, (name, (mean, unit)) in zip(axes, fields.items()):
            ax.plot(mean, centre, marker="o")
            ax.set_xlabel(label(name, unit))
            ax.grid(True, alpha=0.3)
        axes[0].set_ylabel(label("zone centre height $y$", height_unit))
        fig.suptitle(f"depth profiles — {title}\naverage of {n} outputs, t = {t0:g} to {t1:g} {t_unit}")
        fig.savefig(path, dpi=150)
        plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description="Plot a sievedem run file (HDF5).")
    parser.add_argument("run", help="the run's .h5 file")
    parser.add_argument("-o", "--outdir", required=True, help="folder for holdup.png and profiles.png")
    parser.add_argument("--average-from", type=float, default=-np.inf, metavar="T",
                        help="average the profiles over outputs at t >= T seconds (default: all)")
    parser.add_argument("--no-holdup", action="store_true",
                        help="draw no holdup.png (a run without a sieve)")
    args = parser.parse_args(argv)

    try:
        try:
            # a run still being written is fine here: its complete rows are plotted
            run = sievedem.load_run(args.run, allow_incomplete=True)
        except sievedem.LoadError as error:
            raise RunFileError(str(error)) from None
        holdup = None if args.no_holdup else read_holdup(run)
        profiles = read_profiles(run, args.average_from) if run.profiles is not None else None
        title = run.case_title()
        try:
            os.makedirs(args.outdir, exist_ok=True)
            if holdup is not None:
                plot_holdup(os.path.join(args.outdir, "holdup.png"), holdup, title)
            if profiles is not None:
                plot_profiles(os.path.join(args.outdir, "profiles.png"), profiles, title)
        except OSError as error:
            raise RunFileError(f"{args.outdir}: cannot write the plots: {error}") from None
    except RunFileError as error:
        print(f"plot_run.py: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
