#!/usr/bin/env python3
"""Plots of verification case cvode: head_on.png, oblique.png, rest_drop.png from the CSV files.

    /usr/bin/python3 plot_cvode.py DIR

DIR holds head_on.csv, oblique.csv and rest_drop_series.csv (written by verify_cvode --out DIR).
Needs Debian's python3-matplotlib (Agg backend).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    """The rows as dicts keyed by the bare column name: "e_error [1]" -> "e_error"."""
    with open(path, newline="") as f:
        return [{k.rsplit(" [", 1)[0]: v for k, v in r.items()} for r in csv.DictReader(f)]


def head_on(d):
    r = rows(os.path.join(d, "head_on.csv"))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    colours = {"0.3": "tab:blue", "0.6": "tab:orange", "0.9": "tab:green", "1.0": "tab:red"}
    for (err, bound, ax, label) in (("e_error", "e_bound", axes[0], r"$|\Delta e|$"),
                                    ("tc_error", "tc_bound", axes[1], r"$|\Delta t_c|$ (s)")):
        for pair, marker in (("equal", "o"), ("unequal", "s")):
            for method, style in (("adams", "-"), ("bdf", "--"), ("erk", "-.")):
                for e, c in colours.items():
                    sel = [x for x in r if x["pair"] == pair and x["method"] == method and float(x["e"]) == float(e)]
                    if not sel:
                        continue
                    rt = [float(x["rtol"]) for x in sel]
                    ax.loglog(rt, [max(float(x[err]), 1e-17) for x in sel], style, marker=marker, color=c, ms=3, lw=0.8,
                              label=f"e={e} {method} {pair}" if ax is axes[0] else None)
        sel = [x for x in r if x["pair"] == "equal" and x["method"] == "bdf" and float(x["e"]) == 0.3]
        ax.loglog([float(x["rtol"]) for x in sel], [float(x[bound]) for x in sel], "k:", lw=1.5, label="bound (e=0.3, bdf, equal)")
        ax.set_xlabel("rtol = atol")
        ax.set_ylabel(label)
        ax.invert_xaxis()
        ax.grid(True, which="both", alpha=0.3)
    axes[0].axhline(1e-6, color="grey", lw=0.8)
    axes[0].set_title("restitution error (lines: adams solid, bdf dashed, erk dash-dot)")
    axes[1].set_title("force-duration error from the roots")
    axes[0].legend(fontsize=5, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "head_on.png"), dpi=130)


def oblique(d):
    r = rows(os.path.join(d, "oblique.csv"))
    fig, ax = plt.subplots(figsize=(11, 4))
    labels = [f'{x["case"]}\n{x["integrator"]}\n{x["component"]}' for x in r]
    ratio = [float(x["difference"]) / float(x["tolerance"]) for x in r]
    ax.bar(range(len(r)), ratio, color=["tab:blue" if "adams" in x["integrator"] else "tab:green" if "erk" in x["integrator"] else "tab:orange" for x in r])
    ax.axhline(1.0, color="k", lw=1)
    ax.set_xticks(range(len(r)))
    ax.set_xticklabels(labels, fontsize=4.5, rotation=90)
    ax.set_ylabel("|CVODE − VV(1e4)| / tolerance")
    ax.set_title("oblique impacts with friction, μ = 0.8: CVODE (rtol 1e-9) against the fixed-step limit")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "oblique.png"), dpi=130)


def rest_drop(d):
    r = rows(os.path.join(d, "rest_drop_series.csv"))
    alpha_s = 1200.0 * 3.141592653589793 / 6 * 0.01 ** 3 * 9.81 / 1.55e5
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for integ in sorted({x["integrator"] for x in r}):
        rest = [x for x in r if x["case"] == "rest" and x["integrator"] == integ]
        axes[0].plot([float(x["t"]) for x in rest], [float(x["overlap"]) / alpha_s - 1 for x in rest], lw=0.6, label=integ)
        drop = [x for x in r if x["case"] == "drop" and x["integrator"] == integ]
        axes[1].plot([float(x["t"]) for x in drop], [float(x["overlap"]) * 1e9 for x in drop], lw=0.6, label=integ)
        tail = [x for x in drop if float(x["t"]) >= 0.195]
        axes[2].plot([float(x["t"]) for x in tail], [float(x["overlap"]) / alpha_s for x in tail], lw=0.8, label=integ)
    axes[0].set_ylabel(r"$\alpha/\alpha_s - 1$")
    axes[0].set_title(r"placed at rest at $\alpha_s = mg/K_1$: stays")
    axes[1].set_ylabel("overlap (nm)")
    axes[1].set_title("dropped from 0.1 mm: bounces die out")
    axes[2].set_ylabel(r"$\alpha/\alpha_s$")
    axes[2].axhline(1.0, color="grey", lw=0.6)
    axes[2].set_title("... then it oscillates on the unloading line")
    for ax in axes:
        ax.set_xlabel("t (s)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "rest_drop.png"), dpi=130)


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: plot_cvode.py DIR\n")
        return 2
    d = sys.argv[1]
    try:
        head_on(d)
        oblique(d)
        rest_drop(d)
    except (OSError, KeyError, ValueError) as e:
        sys.stderr.write(f"plot_cvode.py: {e}\n")
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
