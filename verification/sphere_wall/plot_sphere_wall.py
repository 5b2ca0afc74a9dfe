#!/usr/bin/python3
"""Draws sphere_wall.png from the tables verify_sphere_wall wrote: plot_sphere_wall.py DIR."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    # Strip the units: "energy_ratio [1]" -> "energy_ratio".
    return [{k.split(" [")[0]: v for k, v in r.items()} for r in rows]


def num(rows, key):
    return np.array([float(r[key]) for r in rows])


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_sphere_wall.py DIR (the folder with sphere_wall.csv)")
    d = sys.argv[1]
    sweep = read(os.path.join(d, "sphere_wall.csv"))
    headon = read(os.path.join(d, "sphere_wall_headon.csv"))
    e_show = 0.9
    n_show = max(float(r["n"]) for r in sweep if float(r["n"]) <= 200)
    mus = sorted({float(r["mu"]) for r in sweep})
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(mus)))

    def sel(config, mu, scheme="velocity_verlet"):
        return [r for r in sweep if r["config"] == config and float(r["mu"]) == mu and float(r["e_nominal"]) == e_show
                and float(r["n"]) == n_show and r["scheme"] == scheme]

    fig, ax = plt.subplots(2, 2, figsize=(13, 10))
    below_one = [r for r in sweep if float(r["e_nominal"]) < 1]
    worst = max(below_one, key=lambda r: float(r["energy_ratio"]))
    for panel, configs in ((ax[0, 0], ("wall", "wall_spin")), (ax[0, 1], ("pair_rest", "pair_moving_spin"))):
        for mu, c in zip(mus, colours):
            for config, ls in zip(configs, ("-", "--")):
                rows = sel(config, mu)
                panel.plot(num(rows, "angle"), num(rows, "energy_ratio"), ls=ls, color=c,
                           label=f"{config}, μ = {mu:g}")
        panel.axhline(1.0, color="k", lw=0.8)
        panel.set_xlabel("impact angle from the normal (deg)")
        panel.set_ylabel("(kinetic + rotational) after / before")
        panel.set_title(f"energy ratio, e = {e_show:g}, n = {n_show:g}, velocity Verlet (SE identical)", fontsize=9)
        panel.grid(True, alpha=0.3)
        panel.legend(fontsize=6, ncol=2)

    panel = ax[1, 0]
    theta = np.linspace(0, 89, 400)
    for mu, c in zip(mus, colours):
        if mu == 0:
            continue
        rows = sel("wall", mu)
        panel.plot(num(rows, "angle"), num(rows, "dvt_ratio"), color=c, marker=".", ms=3, label=f"μ = {mu:g}")
        rigid = np.minimum(1.0, np.tan(np.radians(theta)) / (3.5 * mu * (1 + e_show)))
        panel.plot(theta, rigid, color=c, ls=":", lw=1)
        onset = np.degrees(np.arctan(3.5 * mu * (1 + e_show)))
        panel.axvline(onset, color=c, lw=0.6, ls="--")
    panel.axhline(1.0, color="k", lw=0.8)
    panel.set_xlabel("impact angle from the normal (deg)")
    panel.set_ylabel("Δv_t / (μ(1+e)v_n)")
    panel.set_title(f"sphere–wall tangential impulse, e = {e_show:g}, n = {n_show:g}\n"
                    "dashed: rigid-body sliding onset tan θ = 3.5μ(1+e); dotted: rigid sphere that sticks when it can",
                    fontsize=9)
    panel.set_ylim(-0.05, 1.6)
    panel.grid(True, alpha=0.3)
    panel.legend(fontsize=7)

    panel = ax[1, 1]
    for e, c in zip((0.3, 0.6, 0.9, 1.0), ("tab:blue", "tab:orange", "tab:green", "tab:red")):
        for scheme, marker, face in (("symplectic_euler", "o", "none"), ("velocity_verlet", "+", None)):
            rows = [r for r in headon if r["scheme"] == scheme and float(r["e_nominal"]) == e]
            if not rows:
                continue
            panel.loglog(num(rows, "n"), num(rows, "e_err_worst"), marker=marker, mfc=face, ms=8, color=c,
                         ls="-" if face else "", label=f"e = {e:g}, {'SE' if face else 'VV'}")
        rows = [r for r in headon if r["scheme"] == "velocity_verlet" and float(r["e_nominal"]) == e]
        panel.loglog(num(rows, "n"), num(rows, "e_err_bound"), color=c, ls=":", lw=1)
    panel.set_xlabel("steps per collision n = t_c/dt (m* = m)")
    panel.set_ylabel("worst |e − √(K1/K2)| over 10 start phases")
    panel.set_title("head-on sphere–wall restitution (dotted: derived kink bound)", fontsize=9)
    panel.grid(True, which="both", alpha=0.3)
    panel.legend(fontsize=7, ncol=2)

    fig.suptitle("sphere_wall: d = 0.01 m acrylic sphere on the wall y = 0 and equal-sphere impacts, no gravity, "
                 "Walton normal + Walton–Braun tangential (ratk = 0.773)\nlargest energy ratio of the sweep (e < 1): "
                 f"{float(worst['energy_ratio']):.9f} ({worst['config']}, {worst['scheme']}, μ = {worst['mu']}, "
                 f"{worst['angle']}°, n = {worst['n']}, e = {worst['e_nominal']})", fontsize=11)
    fig.tight_layout()
    out = os.path.join(d, "sphere_wall.png")
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
