#!/usr/bin/env python3
"""Plot a sievedem run file: mass hold-up against time, and time-averaged y-zone profiles.

    python3 scripts/plot_run.py RUN.h5 -o OUTDIR [--average-from T]

Draws OUTDIR/holdup.png (series `mass_holdup` against series `time`) and, when the file has
/profiles, OUTDIR/profiles.png: the time averages of `solid_fraction` and `granular_temperature`
over the profile outputs at t >= T (all of them by default), against the zone centre height
(zone_lower + zone_upper) / 2. Axis labels carry the units stored with the datasets.
Exits with status 2 and one line on stderr when the file or a dataset it needs is missing.
Works on a run still being written (the writer takes no file lock): it uses the complete rows.
Needs Debian's python3-h5py, python3-matplotlib and python3-numpy.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import h5py  # noqa: E402

RUN_FORMAT = "sievedem-run"
PROFILE_FIELDS = ("solid_fraction", "granular_temperature")
LABELS = {
    "time": "time $t$",
    "mass_holdup": "mass hold-up $m_t$",
    "solid_fraction": r"solid fraction $\nu$",
    "granular_temperature": "granular temperature $T$",
}


class RunFileError(Exception):
    pass


def text(value):
    """An HDF5 string attribute as str, whether h5py gives str or bytes."""
    return value.decode("utf-8") if isinstance(value, (bytes, np.bytes_)) else str(value)


def dataset(run, path):
    if path not in run or not isinstance(run[path], h5py.Dataset):
        raise RunFileError(f"{run.filename}: dataset /{path} is missing")
    return run[path]


def unit_of(ds):
    if "unit" not in ds.attrs:
        raise RunFileError(f"{ds.file.filename}: dataset {ds.name} has no 'unit' attribute")
    return text(ds.attrs["unit"])


def label(name, unit):
    words = LABELS.get(name, name.replace("_", " "))
    if unit in ("1", ""):
        return f"{words} (dimensionless)"
    return f"{words} [$\\mathrm{{{unit}}}$]"


def read_holdup(run):
    time, holdup = dataset(run, "series/time"), dataset(run, "series/mass_holdup")
    n = min(len(time), len(holdup))  # a running run may have one column a row ahead
    remaining = None
    if "series/mass_holdup_remaining" in run:
        remaining = run["series/mass_holdup_remaining"]
        n = min(n, len(remaining))
        remaining = remaining[:n]
    if n == 0:
        raise RunFileError(f"{run.filename}: the series are empty")
    return time[:n], unit_of(time), holdup[:n], unit_of(holdup), remaining


def read_profiles(run, average_from):
    lower, upper = dataset(run, "profiles/zone_lower"), dataset(run, "profiles/zone_upper")
    time = dataset(run, "profiles/time")
    centre = 0.5 * (lower[:] + upper[:])
    values = {name: dataset(run, f"profiles/{name}") for name in PROFILE_FIELDS}
    for name, ds in values.items():
        if ds.ndim != 2 or ds.shape[1] != len(centre):
            raise RunFileError(f"{run.filename}: /profiles/{name} has shape {ds.shape}, "
                               f"expected (outputs, {len(centre)})")
    n = min([len(time)] + [ds.shape[0] for ds in values.values()])  # complete outputs only
    t = time[:n]
    keep = t >= average_from
    if not keep.any():
        raise RunFileError(f"{run.filename}: no profile output at t >= {average_from} {unit_of(time)}")
    fields = {name: (ds[:n][keep].mean(axis=0), unit_of(ds)) for name, ds in values.items()}
    return centre, unit_of(lower), fields, (t[keep][0], t[keep][-1], int(keep.sum()), unit_of(time))


def plot_holdup(path, holdup):
    time, time_unit, m, m_unit, remaining = holdup
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(time, m, label="on the sieve (thesis eq. 2-8-2: centre above the floor by > r)")
    if remaining is not None:
        ax.plot(time, remaining, label="not yet passed (centre above floor − d)")
        ax.legend(fontsize=8)
    ax.set_xlabel(label("time", time_unit))
    ax.set_ylabel(label("mass_holdup", m_unit))
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def plot_profiles(path, profiles):
    centre, height_unit, fields, (t0, t1, n, t_unit) = profiles
    fig, axes = plt.subplots(1, len(fields), figsize=(9, 4), sharey=True)
    for ax, (name, (mean, unit)) in zip(axes, fields.items()):
        ax.plot(mean, centre, marker="o")
        ax.set_xlabel(label(name, unit))
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel(label("zone centre height $y$", height_unit))
    fig.suptitle(f"average of {n} outputs, t = {t0:g} to {t1:g} {t_unit}")
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description="Plot a sievedem run file (HDF5).")
    parser.add_argument("run", help="the run's .h5 file")
    parser.add_argument("-o", "--outdir", required=True, help="folder for holdup.png and profiles.png")
    parser.add_argument("--average-from", type=float, default=-np.inf, metavar="T",
                        help="average the profiles over outputs at t >= T seconds (default: all)")
    args = parser.parse_args(argv)

    try:
        try:
            run = h5py.File(args.run, "r")
        except (OSError, ValueError) as error:
            raise RunFileError(f"{args.run}: cannot open as HDF5: {error}") from None
        with run:
            fmt = text(run.attrs.get("format", ""))
            if fmt != RUN_FORMAT:
                raise RunFileError(f"{args.run}: not a sievedem run file "
                                   f"(format '{fmt}', expected '{RUN_FORMAT}')")
            holdup = read_holdup(run)
            profiles = read_profiles(run, args.average_from) if "profiles" in run else None
        try:
            os.makedirs(args.outdir, exist_ok=True)
            plot_holdup(os.path.join(args.outdir, "holdup.png"), holdup)
            if profiles is not None:
                plot_profiles(os.path.join(args.outdir, "profiles.png"), profiles)
        except OSError as error:
            raise RunFileError(f"{args.outdir}: cannot write the plots: {error}") from None
    except RunFileError as error:
        print(f"plot_run.py: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
