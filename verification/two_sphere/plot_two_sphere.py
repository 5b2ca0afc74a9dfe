#!/usr/bin/python3
"""Draws two_sphere.png from the tables verify_two_sphere wrote: plot_two_sphere.py DIR.

Four panels of error against steps per collision n, axis labels with units (all errors are
dimensionless), fonts of 12 pt and more, constrained layout so no title is cut at the edges."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SCHEMES = {"symplectic_euler": ("SE", "o", "none"), "velocity_verlet": ("VV", "+", None)}
TALK = {"font.size": 13, "axes.titlesize": 13, "axes.labelsize": 13, "xtick.labelsize": 12,
        "ytick.labelsize": 12, "legend.fontsize": 12, "figure.titlesize": 15}
COLOURS = {0.3: "tab:blue", 0.6: "tab:orange", 0.9: "tab:green", 1.0: "tab:red"}


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def col(rows, name):
    key = next(k for k in rows[0] if k.split(" [")[0] == name)
    return np.array([float(r[key]) for r in rows])


def pick(rows, **want):
    out = []
    for r in rows:
        ok = True
        for k, v in want.items():
            key = next(c for c in r if c.split(" [")[0] == k)
            ok &= (float(r[key]) == v) if isinstance(v, float) else (r[key] == v)
        if ok:
            out.append(r)
    return out


def order_of(orders, **want):
    hit = pick(orders, **want)
    return float(hit[0]["order [1]"]) if hit else float("nan")


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_two_sphere.py DIR (the folder with two_sphere.csv)")
    d = sys.argv[1]
    rows = read(os.path.join(d, "two_sphere.csv"))
    orders = read(os.path.join(d, "two_sphere_orders.csv"))
    plt.rcParams.update(TALK)
    fig, ax = plt.subplots(2, 2, figsize=(17, 14), constrained_layout=True)

    for (panel, quantity, column, theory, title, ylabel) in (
        (ax[0, 0], "e_error", "e_err_worst", "e_err_bound", "restitution error, worst over phases",
         "|e − √(K1/K2)| (dimensionless)"),
        (ax[0, 1], "tc_error", "tc_relerr_worst", "tc_relerr_theory", "contact-time error, worst over phases",
         "|Δt_c|/t_c (dimensionless)"),
    ):
        for e, colour in COLOURS.items():
            for scheme, (short, marker, face) in SCHEMES.items():
                sel = pick(rows, study="walton", pair="equal", scheme=scheme, e_nominal=e)
                p = order_of(orders, study="walton", pair="equal", scheme=scheme, e_nominal=e, quantity=quantity)
                panel.loglog(col(sel, "n"), col(sel, column), marker=marker, mfc=face, ms=8, ls="-" if short == "SE" else "",
                             color=colour, label=f"e = {e:g} {short}: order {p:.2f}")
            sel = pick(rows, study="walton", pair="equal", scheme="velocity_verlet", e_nominal=e)
            panel.loglog(col(sel, "n"), col(sel, theory), ls=":", color=colour, lw=1)
        panel.set_xlabel("steps per collision n = t_c/dt (dimensionless)")
        panel.set_ylabel(ylabel)
        panel.set_title(title + ("\n(dotted: derived bound (ω1dt)²/(2e)·[(1−e²)/4 + δn])" if quantity == "e_error"
                                 else "\n(dotted: leapfrog phase error (ω1dt)²/(24e))"))
        panel.grid(True, which="both", alpha=0.3)
        panel.legend(ncol=2, fontsize=11)

    panel = ax[1, 0]
    for scheme, (short, marker, face) in SCHEMES.items():
        sel = pick(rows, study="walton", pair="equal", scheme=scheme, e_nominal=1.0)
        p = order_of(orders, study="walton", pair="equal", scheme=scheme, e_nominal=1.0, quantity="energy_after_before")
        panel.loglog(col(sel, "n"), col(sel, "energy_after_before_err_worst"), marker=marker, mfc=face, ms=8,
                     color="tab:red", ls="-" if short == "SE" else "", label=f"after/before, integer n, {short}: order {p:.2f}")
        p = order_of(orders, study="walton", pair="equal", scheme=scheme, e_nominal=1.0, quantity="energy_in_contact")
        panel.loglog(col(sel, "n"), col(sel, "energy_in_contact_err_worst"), marker=marker, mfc=face, ms=8,
                     color="tab:purple" if short == "SE" else "tab:cyan", ls="--",
                     label=f"max during contact, {short}: order {p:.2f}")
        sel = pick(rows, study="elastic_offgrid", scheme=scheme)
        p = order_of(orders, study="elastic_offgrid", scheme=scheme, quantity="energy_after_before")
        panel.loglog(col(sel, "n"), col(sel, "energy_after_before_err_worst"), marker=marker, mfc=face, ms=8,
                     color="tab:gray", ls="-." if short == "SE" else "", label=f"after/before, n + ½, {short}: order {p:.2f}")
    panel.set_xlabel("steps per collision n (dimensionless)")
    panel.set_ylabel("|E/E0 − 1| (dimensionless)")
    panel.set_title("energy error at e = 1, μ = 0, worst over phases")
    panel.grid(True, which="both", alpha=0.3)
    panel.legend(fontsize=11)

    panel = ax[1, 1]
    for e, colour in COLOURS.items():
        if e == 1.0:
            continue
        for scheme, (short, marker, face) in SCHEMES.items():
            sel = pick(rows, study="thesis_reset", scheme=scheme, e_nominal=e)
            p = order_of(orders, study="thesis_reset", scheme=scheme, e_nominal=e, quantity="e_error")
            lim = col(sel, "e_expected")[0]
            panel.loglog(col(sel, "n"), col(sel, "e_err_worst"), marker=marker, mfc=face, ms=8, color=colour,
                         ls="-" if short == "SE" else "", label=f"e0 = {e:g} → e_lim = {lim:.4f}, {short}: order {p:.2f} (n ≥ 1000)")
        panel.loglog(col(sel, "n"), col(sel, "e_err_bound"), ls=":", color=colour, lw=1)
    panel.set_xlabel("steps per collision n (dimensionless)")
    panel.set_ylabel("|e − e_lim| (dimensionless)")
    panel.set_title("thesis reset rule: restitution error, worst over phases\n"
                    "e_lim² = e0² + (1−e0²)²/(2−e0²); dotted: bound (3/2)ω1dt(1−e0²)/e0²")
    panel.grid(True, which="both", alpha=0.3)
    panel.legend(fontsize=11)

    fig.suptitle("two_sphere: head-on Walton collisions, K1 = 1.55e5 N/m, ρ = 1200 kg/m³, d = 0.01 m\n"
                 "(d = 0.01/0.02 m gives the same curves; SE and VV coincide: one leapfrog map)")
    out = os.path.join(d, "two_sphere.png")
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
