#!/usr/bin/python3
"""Time-step sensitivity of the default scene: flow rate and hold-up curve vs n = t_c/dt.

    dt_sensitivity.py SWEEP_DIR [-o FIG_DIR]

SWEEP_DIR is the output of `sievedem sweep scenes/sweeps/dt-sensitivity.toml` (realizations = pour
seeds) or of dt-sensitivity-quick.toml (realizations = phases of the floor motion). For each setting
(neighbour rule, n) it takes the mean and the sample standard deviation of the flow rate over the
realizations, and calls the flow rate converged from the smallest n of the safe rule beyond which the
mean stays within one pooled realization-to-realization standard deviation of the mean at the largest
n (and, stricter, within two standard errors of the difference). Writes FIG_DIR/dt_sensitivity.png,
FIG_DIR/dt_sensitivity.md (the table) and prints the table.
"""
import argparse
import math
import os
import sys
from collections import defaultdict

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from thesis_common import read_index, read_series, mean_sd  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_dir")
    ap.add_argument("-o", "--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    every = read_index(a.sweep_dir)
    rows = [r for r in every if r["status"] == "complete"]
    real_key = "seed" if "seed" in rows[0] else "phase"
    by = defaultdict(list)
    for r in rows:
        by[(r["rule"], int(round(r["n"])))].append(r)
    # Cases that did not complete (the numerical watchdog stops a run whose overlaps or energy run
    # away): counted per setting, with the reason from the case's log; a finding, not noise.
    stopped = defaultdict(list)
    for r in every:
        if r["status"] != "complete":
            reason = "no log"
            log = os.path.join(a.sweep_dir, "cases", r["name"], "sweep.log")
            if os.path.exists(log):
                errs = [ln.strip() for ln in open(log, errors="replace") if ln.startswith("error:")]
                reason = errs[-1].split(" [")[0] if errs else "no error line"
            stopped[(r["rule"], int(round(r["n"])))].append((r["name"], reason))
    dur = max(r["simulated_seconds"] for r in rows)

    stats = {}
    for k, rs in sorted(by.items()):
        q = mean_sd([r["flow_rate"] for r in rs])
        th = mean_sd([r["t_half"] for r in rs])
        end = mean_sd([r["holdup_end"] for r in rs])
        wall = mean_sd([r["wall_seconds"] for r in rs])
        stats[k] = dict(q=q, t_half=th, end=end, wall=wall, dt=rs[0]["dt"], k=len(rs))
    safe = sorted(n for (rule, n) in stats if rule == "safe")
    pooled = math.sqrt(sum(stats[("safe", n)]["q"][1] ** 2 for n in safe if math.isfinite(stats[("safe", n)]["q"][1]))
                       / max(1, sum(1 for n in safe if math.isfinite(stats[("safe", n)]["q"][1]))))
    ref = stats[("safe", safe[-1])]["q"]
    conv_sd = conv_se = None
    for i, n in enumerate(safe):
        ok_sd = all(abs(stats[("safe", m)]["q"][0] - ref[0]) <= pooled for m in safe[i:])
        ok_se = all(abs(stats[("safe", m)]["q"][0] - ref[0]) <= 2 * math.sqrt(
            (stats[("safe", m)]["q"][1] ** 2) / stats[("safe", m)]["k"] + ref[1] ** 2 / ref[2]) for m in safe[i:] if m != safe[-1])
        if ok_sd and conv_sd is None:
            conv_sd = n
        if ok_se and conv_se is None:
            conv_se = n

    lines = [f"Flow rate q = −dm_t/dt (least squares from t = 0 until the hold-up halves, or over the whole run when it does not), {dur:.2g} s of shaking, "
             f"{stats[('safe', safe[0])]['k']} realizations ({real_key}) per setting; mean ± sample sd\n",
             "| rule | n | dt [s] | q [1/s] | t½ [s] | m_t at end | wall per case [s] | runs stopped |",
             "|---|---|---|---|---|---|---|---|"]
    f = lambda ms, p=3: f"{ms[0]:.{p}g} ± {ms[1]:.2g}" if math.isfinite(ms[1]) else f"{ms[0]:.{p}g}"
    for key in sorted(set(stats) | set(stopped)):
        rule, n = key
        bad = f"{len(stopped[key])} of {len(stopped[key]) + len(by[key])}"
        if key not in stats:
            lines.append(f"| {rule} | {n} | — | — | — | — | — | {bad} |")
            continue
        s = stats[key]
        lines.append(f"| {rule} | {n} | {s['dt']:.3g} | {f(s['q'])} | {f(s['t_half'])} | {f(s['end'])} | {s['wall'][0]:.0f} | {bad} |")
    lines.append("")
    for key in sorted(stopped):
        for name, reason in stopped[key]:
            lines.append(f"Stopped: {name}: {reason}")
    if stopped:
        lines.append("")
    lines.append(f"Pooled realization-to-realization sd of q (safe rule): {pooled:.3g} 1/s. Reference: n = {safe[-1]} "
                 f"(q = {ref[0]:.3g}).")
    lines.append(f"Test 1 (two standard errors of the difference q(n) − q({safe[-1]}), for every n' ≥ n): q stops moving "
                 f"beyond its statistical spread from n = {conv_se}.")
    lines.append(f"Test 2 (stricter: |q(n') − q({safe[-1]})| ≤ one pooled sd for every n' ≥ n, the reference's own "
                 f"noise not allowed for): from n = {conv_sd}.")
    fine = [stats[("safe", n)]["q"][0] for n in safe if n >= 50]
    coarse = [stats[("safe", n)]["q"][0] for n in safe if n < 50]
    if fine and coarse:
        lines.append(f"Mean q for n < 50: {sum(coarse) / len(coarse):.3g}; for n ≥ 50: {sum(fine) / len(fine):.3g} 1/s.")
    for n in sorted(n for (rule, n) in stats if rule == "thesis"):
        if ("safe", n) in stats:
            d = stats[("thesis", n)]["q"][0] - stats[("safe", n)]["q"][0]
            lines.append(f"Neighbour rule at n = {n}: q(thesis) − q(safe) = {d:+.3g} 1/s "
                         f"(pooled sd {pooled:.3g}).")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(a.out, "dt_sensitivity.md"), "w") as f:
        f.write(text)
    print(text)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for rule, mk in (("safe", "o-"), ("thesis", "s--")):
        ns = sorted(n for (r, n) in stats if r == rule)
        if ns:
            a1.errorbar(ns, [stats[(rule, n)]["q"][0] for n in ns], yerr=[stats[(rule, n)]["q"][1] for n in ns],
                        fmt=mk, capsize=3, label=f"rule {rule}")
    a1.axvline(76, color="gray", lw=0.8, ls=":")
    a1.text(76, a1.get_ylim()[0], " thesis dt", fontsize=8, color="gray")
    a1.set_xscale("log")
    a1.set_xlabel("n = t_c / dt")
    a1.set_ylabel("flow rate −dm_t/dt [1/s]")
    a1.grid(alpha=0.3)
    a1.legend()
    cases = os.path.join(a.sweep_dir, "cases")
    for i, n in enumerate(safe):
        for j, r in enumerate(by[("safe", n)]):
            t, _, m = read_series(os.path.join(cases, r["name"]))
            a2.plot(t, m, color=f"C{i}", lw=0.8, label=f"n = {n}" if j == 0 else None)
    a2.set_xlabel("t [s]")
    a2.set_ylabel("mass hold-up m_t (remaining)")
    a2.grid(alpha=0.3)
    a2.legend(fontsize=8)
    fig.suptitle(f"Time-step sensitivity, default scene (μ = 0.8, S2 = 1.08σ, α = 0.5, Vn² = 3), {dur:.2g} s", fontsize=10)
    fig.tight_layout()
    png = os.path.join(a.out, "dt_sensitivity.png")
    fig.savefig(png, dpi=80)
    print("wrote", png)


if __name__ == "__main__":
    main()
