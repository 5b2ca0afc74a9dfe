#!/usr/bin/env python3
"""Plot of study speed_accuracy: error against cost, one column per case.

    /usr/bin/python3 plot_speed_accuracy.py DIR

Reads DIR/speed_accuracy.csv (written by verify_speed_accuracy --out DIR) and draws
DIR/speed_accuracy.png: top row error against RHS + root-function evaluations, bottom row error
against wall seconds; fixed steps are labelled by n at their points; the dashed green line is the
difference between the reference and its check run (errors below it are not resolved). Needs python3-matplotlib.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {
    "symplectic_euler": ("tab:gray", "o", "-"),
    "velocity_verlet": ("k", "s", "-"),
    "cvode_adams": ("tab:blue", "^", "-"),
    "cvode_bdf": ("tab:red", "v", "-"),
    "cvode_adams_noevents": ("tab:blue", "^", ":"),
    "cvode_bdf_noevents": ("tab:red", "v", ":"),
}
ERROR_LABEL = {
    "a_head_on": r"$|e - \sqrt{K_1/K_2}|$",
    "b_oblique": r"max $|\Delta v|, R|\Delta\omega|$ / $v_0$",
    "c_cradle": r"max$_i$ $|\Delta v_i|/v_0$",
    "d_bed": r"RMS $|\Delta x|$ / d",
}


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: plot_speed_accuracy.py DIR\n")
        return 2
    d = sys.argv[1]
    try:
        with open(os.path.join(d, "speed_accuracy.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.stderr.write(f"plot_speed_accuracy.py: {e}\n")
        return 2
    cases = sorted({r["case"] for r in rows})
    fig, axes = plt.subplots(2, len(cases), figsize=(4.2 * len(cases), 8), squeeze=False)
    for col, case in enumerate(cases):
        for row, (cost, xlabel) in enumerate((("cost_evaluations", "RHS + root evaluations"), ("wall_seconds", "wall seconds"))):
            ax = axes[row][col]
            for fam, (colour, marker, line) in STYLE.items():
                sel = [r for r in rows if r["case"] == case and r["integrator"] == fam]
                if not sel:
                    continue
                x = [max(float(r[cost]), 1e-7) for r in sel]
                y = [max(float(r["error"]), 1e-16) for r in sel]
                ax.loglog(x, y, line, color=colour, marker=marker, ms=4, lw=1, label=fam)
                if fam == "velocity_verlet" and row == 0:
                    for r, xi, yi in zip(sel, x, y):
                        ax.annotate(f'n={float(r["setting"]):g}', (xi, yi), fontsize=5, xytext=(2, 2), textcoords="offset points")
            spread = [r for r in rows if r["case"] == case and r["integrator"] == "reference_check"]
            if spread and float(spread[0]["error"]) > 0:
                ax.axhline(float(spread[0]["error"]), color="tab:green", ls="--", lw=0.8, label="reference's own spread")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ERROR_LABEL.get(case, "error"))
            ax.grid(True, which="both", alpha=0.3)
            if row == 0:
                ax.set_title(case)
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "speed_accuracy.png"), dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
