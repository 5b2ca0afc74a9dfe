#!/usr/bin/python3
"""Heat map of the extremes grid (extremes.csv): one panel per integrator, a row per physical case
(configuration, K1, e, μ, angle), a column per setting (n or rtol), coloured by outcome."""
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

STATUS = ["pass", "refused", "stopped", "wrong", "hang", "crash"]
COLOURS = ["#4caf50", "#90caf9", "#ffb74d", "#d32f2f", "#6a1b9a", "#000000"]


def main(folder):
    with open(f"{folder}/extremes.csv", newline="") as f:  # keyed by the bare name: "k1 [N/m]" -> "k1"
        rows = [{k.rsplit(" [", 1)[0]: v for k, v in r.items()} for r in csv.DictReader(f)]
    integrators = ["verlet", "euler", "adams", "bdf"]
    cases = OrderedDict()
    for r in rows:
        cases.setdefault((r["config"], r["k1"], r["e"], r["mu"], r["angle"]), None)
    case_index = {c: i for i, c in enumerate(cases)}
    fig, axes = plt.subplots(1, 4, figsize=(16, max(4, 0.09 * len(cases) + 2)), sharey=True)
    for ax, ig in zip(axes, integrators):
        sub = [r for r in rows if r["integrator"] == ig]
        # Columns: the settings in grid order (n_min differs per case: one column "n_min").
        labels = []
        for r in sub:
            lab = r["knob"] if ig in ("adams", "bdf") or float(r["knob"]) in (50.0, 1000.0) else "n_min"
            if lab not in labels:
                labels.append(lab)
        grid = [[-1] * len(labels) for _ in cases]
        for r in sub:
            lab = r["knob"] if ig in ("adams", "bdf") or float(r["knob"]) in (50.0, 1000.0) else "n_min"
            grid[case_index[(r["config"], r["k1"], r["e"], r["mu"], r["angle"])]][labels.index(lab)] = STATUS.index(r["status"])
        ax.imshow(grid, aspect="auto", interpolation="nearest", cmap=ListedColormap(COLOURS), vmin=0, vmax=len(STATUS) - 1)
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, rotation=60, fontsize=7)
        ax.set_title(f"{ig} ({'rtol = atol' if ig in ('adams', 'bdf') else 'n = t_c/dt'})")
    names = [f"{c[0]} K1={c[1]} e={c[2]} μ={c[3]} {c[4]}°" for c in cases]
    axes[0].set_yticks(range(len(names)))
    axes[0].set_yticklabels(names, fontsize=5 if len(names) > 60 else 7)
    counts = {s: sum(1 for r in rows if r["status"] == s) for s in STATUS}
    fig.legend(handles=[Patch(color=c, label=f"{s} ({counts[s]})") for s, c in zip(STATUS, COLOURS)], loc="upper center", ncol=6)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(f"{folder}/extremes.png", dpi=110)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
