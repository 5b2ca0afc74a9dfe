#!/usr/bin/env python3
"""Plot of study speed_accuracy: error against cost, one column per case.

    /usr/bin/python3 plot_speed_accuracy.py DIR

Reads DIR/speed_accuracy.csv (written by verify_speed_accuracy --out DIR) and draws
DIR/speed_accuracy.png: top row error against RHS + root-function evaluations, bottom row error
against wall seconds, each column titled by what its case simulates; velocity Verlet's points are
labelled by n (steps per collision), as many as fit without overlapping; the dashed green line is the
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
    "a_head_on": r"error $|e - \sqrt{K_1/K_2}|$ (dimensionless)",
    "b_oblique": r"error max($|\Delta v|, R|\Delta\omega|$) / $v_0$ (dimensionless)",
    "c_cradle": r"error max$_i$ $|\Delta v_i|/v_0$ (dimensionless)",
    "d_bed": r"error RMS $|\Delta x|$ / d (dimensionless)",
}
TITLE = {  # what each case simulates (README.md's table)
    "a_head_on": "(a) head-on: two spheres, e = 0.9",
    "b_oblique": "(b) oblique: sphere on a plane at 45°",
    "c_cradle": "(c) cradle: 10 spheres in a row",
    "d_bed": "(d) bed: 50 spheres, vibrated plane",
}
TALK = {"font.size": 13, "axes.titlesize": 14, "axes.labelsize": 13, "xtick.labelsize": 12,
        "ytick.labelsize": 12, "legend.fontsize": 12, "figure.titlesize": 16}


def label_points(ax, points, min_gap=48):
    """Annotate (x, y, text) points left to right, skipping any within min_gap display pixels of
    the last one labelled, so the labels stay readable."""
    last = None
    for x, y, text in sorted(points):
        at = ax.transData.transform((x, y))
        if last is not None and ((at - last) ** 2).sum() ** 0.5 < min_gap:
            continue
        ax.annotate(text, (x, y), fontsize=12, xytext=(4, 4), textcoords="offset points")
        last = at


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: plot_speed_accuracy.py DIR\n")
        return 2
    d = sys.argv[1]
    try:
        with open(os.path.join(d, "speed_accuracy.csv"), newline="") as f:
            rows = [{k.rsplit(" [", 1)[0]: v for k, v in r.items()} for r in csv.DictReader(f)]  # "error [1]" -> "error"
    except OSError as e:
        sys.stderr.write(f"plot_speed_accuracy.py: {e}\n")
        return 2
    cases = sorted({r["case"] for r in rows})
    plt.rcParams.update(TALK)
    fig, axes = plt.subplots(2, len(cases), figsize=(5.6 * len(cases), 10.5), squeeze=False,
                             constrained_layout=True)
    col_labels = []
    for col, case in enumerate(cases):
        labels = []
        col_labels.append(labels)
        for row, (cost, xlabel) in enumerate((("cost_evaluations", "RHS + root evaluations (count)"), ("wall_seconds", "wall time [s]"))):
            ax = axes[row][col]
            for fam, (colour, marker, line) in STYLE.items():
                sel = [r for r in rows if r["case"] == case and r["integrator"] == fam]
                if not sel:
                    continue
                x = [max(float(r[cost]), 1e-7) for r in sel]
                y = [max(float(r["error"]), 1e-16) for r in sel]
                ax.loglog(x, y, line, color=colour, marker=marker, ms=6, lw=1.5, label=fam.replace("_", " "))
                if fam == "velocity_verlet" and row == 0:
                    labels.append((sel, x, y))
            spread = [r for r in rows if r["case"] == case and r["integrator"] == "reference_check"]
            if spread and float(spread[0]["error"]) > 0:
                ax.axhline(float(spread[0]["error"]), color="tab:green", ls="--", lw=0.8, label="reference's own spread")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ERROR_LABEL.get(case, "error"))
            ax.grid(True, which="both", alpha=0.3)
            if row == 0:
                ax.set_title(TITLE.get(case, case))
    fig.canvas.draw()  # final limits and layout before placing the n labels
    for col, case in enumerate(cases):
        ax = axes[0][col]
        for sel, x, y in [entry for entry in col_labels[col]]:
            label_points(ax, [(xi, yi, f'n={float(r["setting"]):g}') for r, xi, yi in zip(sel, x, y)])
    axes[1][0].legend(loc="lower left", fontsize=11)  # the empty corner below the fixed-step line
    fig.suptitle("integrator error against cost, per case (fixed steps labelled by n = steps per collision)")
    fig.savefig(os.path.join(d, "speed_accuracy.png"), dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
