#!/usr/bin/python3
"""mesh_passage.png from mesh_passage.csv: probability of a clean vertical passage through the still
bump mesh against d/S2, both lattices: the derived curve, the DEM drops with their 99.9 % Wilson
intervals, and Gaudin's (1 − d/a)² for a square aperture a = S2 (a different hole, for comparison).

    plot_mesh_passage.py DIR     (reads DIR/mesh_passage.csv, writes DIR/mesh_passage.png)
"""
import csv
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

S, S2_RECT = 0.01, 0.0108
DB = math.sqrt(2) * S - S2_RECT


def lens(R):
    return 0.0 if R <= S / 2 else 2 * R * R * math.acos(S / (2 * R)) - 0.5 * S * math.sqrt(4 * R * R - S * S)


def p_theory(lattice, d):
    R = 0.5 * (d + DB)
    if lattice == "rectangular":
        return 0.0 if R >= S / math.sqrt(2) else 1 - (math.pi * R * R - 2 * lens(R)) / S ** 2
    return 0.0 if R >= S / math.sqrt(3) else 1 - (math.pi * R * R - 3 * lens(R)) / (S * S * math.sqrt(3) / 2)


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "."
    with open(os.path.join(d, "mesh_passage.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    fig, ax = plt.subplots(figsize=(7, 4.6))
    for lattice, color in (("rectangular", "tab:blue"), ("triangular", "tab:orange")):
        rs = [r for r in rows if r["lattice [text]"] == lattice]
        if not rs:
            continue
        s2 = float(rs[0]["S2 [m]"])
        x = np.linspace(0.0, 1.1, 300)
        ax.plot(x, [p_theory(lattice, q * s2) for q in x], color=color, label=f"{lattice}: derived (S2 = {s2 * 1e3:.2f} mm)")
        q = np.array([float(r["d_over_S2 [1]"]) for r in rs])
        p = np.array([float(r["p_dem [1]"]) for r in rs])
        lo = np.array([float(r["ci999_low [1]"]) for r in rs])
        hi = np.array([float(r["ci999_high [1]"]) for r in rs])
        ax.errorbar(q, p, yerr=[p - lo, hi - p], fmt="o", color=color, capsize=3,
                    label=f"{lattice}: DEM, {rs[0]['drops [1]']} drops per point (99.9 % interval)")
    x = np.linspace(0, 1, 200)
    ax.plot(x, (1 - x) ** 2, "k--", lw=1, label="Gaudin (1 − d/a)², square aperture a = S2")
    ax.set_xlabel("sphere diameter / aperture, d/S2 [1]")
    ax.set_ylabel("probability of a clean passage [1]")
    ax.set_title(f"Vertical drop through the still bump mesh: pitch S = {S * 1e3:g} mm, bump diameter {DB * 1e3:.3f} mm",
                 fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = os.path.join(d, "mesh_passage.png")
    fig.savefig(out, dpi=110)
    print("wrote", out)


if __name__ == "__main__":
    main()
