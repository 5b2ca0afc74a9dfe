#!/usr/bin/env python3
"""Plot of study speed_accuracy: error against cost, one column per case, and its crossovers.

    /usr/bin/python3 plot_speed_accuracy.py DIR

Reads DIR/speed_accuracy.csv (written by verify_speed_accuracy --out DIR) and writes

- DIR/speed_accuracy.png: top row error against RHS + root-function evaluations, bottom row error
  against CPU seconds, each column titled by what its case simulates; velocity Verlet's points are
  labelled by n (steps per collision), CVODE Adams's and BDF's (with events) by rtol, as many as fit
  without overlapping; the dashed green line is the difference between the reference and its check
  run (errors below it are not resolved);
- DIR/crossovers.csv: for each case and each fixed-step scheme, where its error-against-cost curve
  crosses CVODE Adams's (with events), in evaluations and in CPU seconds. Each curve is the polyline
  through its points in log cost, log error (sorted by cost); over the cost range both cover, their
  difference is piecewise linear between the union of the breakpoints, so a sign change between two
  breakpoints gives the crossing exactly by linear interpolation there (log-log interpolation
  between the bracketing points). fixed_better says on which side of the crossing cost the fixed
  step has the smaller error; a row with crossover_cost nan says that the curves do not cross on
  the common range, and fixed_better then says whether the fixed step is better on all of it.
  resolved is "no" where the crossing error is below the reference's own spread.

Needs python3-matplotlib.
"""
import csv
import math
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
    "arkode_erk": ("tab:green", "D", "-"),
}
# Which families' points get a label, how, and where (offset in points, horizontal alignment).
LABELLED = {
    "velocity_verlet": (lambda v: f"n={v:g}", (5, 5), "left"),
    "cvode_adams": (lambda v: rtol_text(v), (-5, -15), "right"),
    "cvode_bdf": (lambda v: rtol_text(v), (5, -15), "left"),
    "arkode_erk": (lambda v: rtol_text(v), (5, 5), "left"),
}
ERROR_LABEL = {
    "a_head_on": r"error $|e - \sqrt{K_1/K_2}|$ (dimensionless)",
    "b_oblique": r"error max($|\Delta v|, R|\Delta\omega|$) / $v_0$ (dimensionless)",
    "c_cradle": r"error max$_i$ $|\Delta v_i|/v_0$ (dimensionless)",
    "d_bed_height": r"error $|\Delta h|$ / d, bed height (dimensionless)",
    "d_bed_temperature": r"error $|\Delta T| / T_{ref}$, granular temperature (dimensionless)",
}
TITLE = {  # what each case simulates (README.md's table)
    "a_head_on": "(a) head-on: two spheres, e = 0.9",
    "b_oblique": "(b) oblique: sphere on a plane at 45°",
    "c_cradle": "(c) cradle: 10 spheres in a row",
    "d_bed_height": "(d) bed: 50 spheres, vibrated; height",
    "d_bed_temperature": "(d) bed: granular temperature",
}
COSTS = (("cost_evaluations", "RHS + root evaluations (count)", "evaluations", "1"),
         ("cpu_seconds", "CPU time [s]", "cpu_seconds", "s"))
TALK = {"font.size": 13, "axes.titlesize": 14, "axes.labelsize": 13, "xtick.labelsize": 12,
        "ytick.labelsize": 12, "legend.fontsize": 12, "figure.titlesize": 16}
FIXED = ("symplectic_euler", "velocity_verlet")
CVODE = "cvode_adams"


def rtol_text(v):
    """1e-04 -> '1e-4' (short enough to sit beside a marker)."""
    m, e = f"{v:.0e}".split("e")
    return f"{m}e{int(e)}"


def label_points(ax, points, placed, min_gap=34):
    """Annotate (x, y, text, offset, ha, colour) points, skipping any whose anchor lies within
    min_gap display pixels of a label already placed on this axis (placed: their anchors)."""
    for x, y, text, offset, ha, colour in points:
        at = ax.transData.transform((x, y)) + offset
        if any(((at - p) ** 2).sum() ** 0.5 < min_gap for p in placed):
            continue
        ax.annotate(text, (x, y), fontsize=12, xytext=offset, textcoords="offset points", ha=ha,
                    color=colour)
        placed.append(at)


def reference_floor(rows, case):
    """How far the reference is from its check run: the error, plus its 95 % half-width where it has
    one (case d); 0 without a check."""
    for r in rows:
        if r["case"] == case and r["integrator"] == "reference_check":
            ci = float(r.get("difference_ci95", "nan"))
            return float(r["error"]) + (ci if math.isfinite(ci) else 0.0)
    return 0.0


def curve(rows, case, fam, cost):
    pts = sorted((float(r[cost]), float(r["error"])) for r in rows
                 if r["case"] == case and r["integrator"] == fam)
    return [(math.log10(c), math.log10(e)) for c, e in pts if c > 0 and e > 0]


def interp(poly, x):
    for (x0, y0), (x1, y1) in zip(poly, poly[1:]):
        if x0 <= x <= x1:
            return y0 if x1 == x0 else y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    raise ValueError(x)


def crossings(fixed, cvode):
    """-> ([(log cost, log error, fixed better below the crossing cost?)], fixed better on the whole
    common range? or None where they cross; None, None where the ranges do not overlap)."""
    if len(fixed) < 2 or len(cvode) < 2:
        return None, None
    lo, hi = max(fixed[0][0], cvode[0][0]), min(fixed[-1][0], cvode[-1][0])
    if lo >= hi:
        return None, None
    xs = sorted({lo, hi} | {x for x, _ in fixed + cvode if lo < x < hi})
    diff = [interp(fixed, x) - interp(cvode, x) for x in xs]  # < 0: the fixed step is better
    out = []
    for (x0, d0), (x1, d1) in zip(zip(xs, diff), zip(xs[1:], diff[1:])):
        if d0 == 0 or d0 * d1 < 0:
            x = x0 if d0 == 0 else x0 + (x1 - x0) * d0 / (d0 - d1)
            out.append((x, interp(fixed, x), d1 > 0))
    return out, (all(d < 0 for d in diff) if not out else None)


def write_crossovers(d, rows, cases):
    path = os.path.join(d, "crossovers.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["case [text]", "fixed [text]", "cvode [text]", "cost [text]", "crossover_cost [see unit]",
                    "unit [text]", "crossover_error [1]", "fixed_better [text]", "reference_spread [1]",
                    "resolved [text]"])
        for case in cases:
            floor = reference_floor(rows, case)
            for fam in FIXED:
                for cost, _, cname, unit in COSTS:
                    found, everywhere = crossings(curve(rows, case, fam, cost), curve(rows, case, CVODE, cost))
                    if found is None:
                        continue
                    for x, y, below in found:
                        err = 10 ** y
                        w.writerow([case, fam, CVODE, cname, f"{10 ** x:.4g}", unit, f"{err:.4g}",
                                    "below" if below else "above", f"{floor:.4g}", "yes" if err > floor else "no"])
                    if not found:
                        w.writerow([case, fam, CVODE, cname, "nan", unit, "nan",
                                    "everywhere" if everywhere else "nowhere", f"{floor:.4g}", "yes"])
    return path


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
    if rows and "cpu_seconds" not in rows[0]:
        sys.stderr.write(f"plot_speed_accuracy.py: {d}/speed_accuracy.csv has no 'cpu_seconds [s]' column "
                         "(written by an older verify_speed_accuracy: rerun it)\n")
        return 2
    cases = sorted({r["case"] for r in rows})
    write_crossovers(d, rows, cases)
    plt.rcParams.update(TALK)
    fig, axes = plt.subplots(2, len(cases), figsize=(5.6 * len(cases), 10.5), squeeze=False,
                             constrained_layout=True)
    pending = {}  # axis -> points to label once the layout is final
    for col, case in enumerate(cases):
        for row, (cost, xlabel, _, _) in enumerate(COSTS):
            ax = axes[row][col]
            pending[ax] = []
            for fam, (colour, marker, line) in STYLE.items():
                sel = [r for r in rows if r["case"] == case and r["integrator"] == fam]
                if not sel:
                    continue
                x = [max(float(r[cost]), 1e-7) for r in sel]
                y = [max(float(r["error"]), 1e-16) for r in sel]
                ax.loglog(x, y, line, color=colour, marker=marker, ms=6, lw=1.5, label=fam.replace("_", " "))
                ci = [float(r.get("difference_ci95", "nan")) for r in sel]
                if any(math.isfinite(c) for c in ci):  # case d: 95 % interval; hollow where it covers 0
                    lo = [min(c, 0.95 * yi) if math.isfinite(c) else 0 for c, yi in zip(ci, y)]
                    hi = [c if math.isfinite(c) else 0 for c in ci]
                    ax.errorbar(x, y, yerr=[lo, hi], fmt="none", ecolor=colour, elinewidth=1, capsize=3)
                    hollow = [(xi, yi) for xi, yi, c in zip(x, y, ci) if math.isfinite(c) and yi <= c]
                    if hollow:
                        ax.plot(*zip(*hollow), ls="none", marker=marker, ms=9, mfc="white", mec=colour, zorder=3)
                if fam in LABELLED:
                    text, offset, ha = LABELLED[fam]
                    pending[ax] += [(xi, yi, text(float(r["setting"])), offset, ha, colour)
                                    for r, xi, yi in zip(sel, x, y)]
            floor = reference_floor(rows, case)
            if floor > 0:
                ax.axhline(floor, color="tab:green", ls="--", lw=0.8, label="reference's own spread")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ERROR_LABEL.get(case, "error"))
            ax.grid(True, which="both", alpha=0.3)
            if row == 0:
                ax.set_title(TITLE.get(case, case))
    fig.canvas.draw()  # final limits and layout before placing the labels
    for ax, points in pending.items():
        label_points(ax, points, [])
    axes[1][0].legend(loc="lower left", fontsize=11)  # the empty corner below the fixed-step line
    fig.suptitle("integrator error against cost, per case (Verlet labelled by n = steps per collision, CVODE by rtol)")
    fig.savefig(os.path.join(d, "speed_accuracy.png"), dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
