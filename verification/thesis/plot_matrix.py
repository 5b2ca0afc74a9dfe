#!/usr/bin/python3
"""Hold-up curves of the thesis matrix (Cases 2-5) grouped as Figures A3.3-A3.8, and a flow-rate table.

    plot_matrix.py SWEEP_DIR [-o FIG_DIR] [--sievedem BIN]

SWEEP_DIR is the output of `sievedem sweep scenes/sweeps/thesis-matrix.toml`. Writes FIG_DIR/A3.<k>.png (one
PNG per figure group, one panel per thesis sub-figure), FIG_DIR/matrix_flow_rates.md (flow rate of the
hold-up falling to half, or over the whole run, -dm_t/dt in 1/s, per case) and, for the mu = 0.8, Vn^2 = 3 cases (Case 5,
Figures A3.9-A3.13), the Richman-Wang comparison through `sievedem compare` when that command exists.
"""
import argparse
import math
import re
import os
import subprocess
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from thesis_common import read_index, read_series, find_sievedem  # noqa: E402

SIGMA = 0.01
S2S = [0.0104, 0.0108, 0.0112]
ALPHAS = [0.25, 0.5, 1.0]
VN2S = [0.0, 1.0, 2.0, 3.0]
MUS = [0.03, 0.8]


def close(a, b):
    return abs(a - b) < 1e-9 * max(1.0, abs(a), abs(b))


def cell_text(rows, **kw):
    """A cell of the flow-rate table: q (mean ± standard error over the complete replicas; one run's q
    when there is one), t½ in brackets where every replica's hold-up halved, "—" when none completed."""
    done = [r for r in rows if all(close(r[k], v) for k, v in kw.items()) and r["status"] == "complete"]
    if not done:
        return "—"
    q = [r["flow_rate"] for r in done]
    m = sum(q) / len(q)
    c = f"{m:.2f}"
    if len(q) > 1:
        c += f" ± {math.sqrt(sum((x - m) ** 2 for x in q) / (len(q) - 1) / len(q)):.2f}"
    th = [r.get("t_half", math.nan) for r in done]
    if all(math.isfinite(x) for x in th):
        c += f" ({sum(th) / len(th):.2f} s)"
    return c


def label_of(key, v):
    return {"S2": f"S2 = {v / SIGMA:.2f} σ", "alpha": f"α = {v:g}", "vn2": f"Vn² = {v:g}", "mu": f"μ = {v:g}"}[key]


# Each group: (figure id, title, panels); a panel: (sub-title, fixed parameters, varied key, values).
def groups():
    g = []
    for mu, fig in ((0.03, "A3.3"), (0.8, "A3.4")):
        g.append((fig, f"Effect of the aperture S2 (μ = {mu}, α = 1)",
                  [(f"({'abcd'[i]}) Vn² = {v:g}", dict(mu=mu, alpha=1.0, vn2=v), "S2", S2S) for i, v in enumerate(VN2S)]))
    g.append(("A3.4e-h", "Smooth vs rough (α = 1, S2 = 1.08 σ)",
              [(f"({'efgh'[i]}) Vn² = {v:g}", dict(alpha=1.0, S2=0.0108, vn2=v), "mu", MUS) for i, v in enumerate(VN2S)]))
    for mu, fig in ((0.03, "A3.5"), (0.8, "A3.6")):
        g.append((fig, f"Effect of the velocity intensity α (μ = {mu}, S2 = 1.08 σ)",
                  [(f"({'abcd'[i]}) Vn² = {v:g}", dict(mu=mu, S2=0.0108, vn2=v), "alpha", ALPHAS) for i, v in enumerate(VN2S)]))
    for mu, fig in ((0.03, "A3.7"), (0.8, "A3.8")):
        panels = [(f"({'abc'[i]}) α = 1, S2 = {s / SIGMA:.2f} σ", dict(mu=mu, alpha=1.0, S2=s), "vn2", VN2S) for i, s in enumerate(S2S)]
        panels += [("(d) α = 0.5, S2 = 1.08 σ", dict(mu=mu, alpha=0.5, S2=0.0108), "vn2", VN2S),
                   ("(e) α = 0.25, S2 = 1.08 σ", dict(mu=mu, alpha=0.25, S2=0.0108), "vn2", VN2S)]
        g.append((fig, f"Effect of the boundary motion Vn² (μ = {mu})", panels))
    return g



def case5_cells(per_run):
    """Per (S2, α) cell over its replicas: the geometric mean of measured/predicted and its 95 %
    interval (Student's t on ln ratio, n − 1 dof: a rate ratio's error is multiplicative), and the
    two-sided p of ln ratio = 0 (the theory predicting the measured rate)."""
    from scipy import stats
    by = {}
    for S2, al, seed, meas, pred, ratio in per_run:
        by.setdefault((round(S2, 9), round(al, 9)), []).append((meas, pred, ratio))
    out = []
    for (S2, al), v in sorted(by.items()):
        lr = [math.log(x[2]) for x in v if math.isfinite(x[2]) and x[2] > 0]
        n = len(lr)
        m = sum(lr) / n if n else math.nan
        if n > 1:
            sd = math.sqrt(sum((x - m) ** 2 for x in lr) / (n - 1))
            h = stats.t.ppf(0.975, n - 1) * sd / math.sqrt(n)
            p = float(2 * stats.t.sf(abs(m) / (sd / math.sqrt(n)), n - 1)) if sd > 0 else (0.0 if m else 1.0)
        else:
            h, p = math.nan, math.nan
        mean = lambda xs: sum(xs) / len(xs) if xs else math.nan
        out.append(dict(S2=S2, alpha=al, n=n, gmean=math.exp(m), lo=math.exp(m - h), hi=math.exp(m + h), p=p,
                        measured=mean([x[0] for x in v if math.isfinite(x[0])]),
                        predicted=mean([x[1] for x in v if math.isfinite(x[1])])))
    return out


def write_case5(out, per_run, cells):
    """FIG_DIR/case5_runs.csv (one row per run), FIG_DIR/case5_cells.csv and case5.md (one row per cell)."""
    with open(os.path.join(out, "case5_runs.csv"), "w") as f:
        f.write("S2 [m],alpha [1],seed [1],measured [kg/s],predicted [kg/s],ratio [1]\n")
        for S2, al, seed, meas, pred, ratio in per_run:
            f.write(f"{S2:.6g},{al:.6g},{seed:.0f},{meas:.6e},{pred:.6e},{ratio:.6g}\n")
    with open(os.path.join(out, "case5_cells.csv"), "w") as f:
        f.write("S2 [m],alpha [1],replicas [1],measured [kg/s],predicted [kg/s],ratio_geometric_mean [1],"
                "ratio_ci_low [1],ratio_ci_high [1],p [1]\n")
        for c in cells:
            f.write(f"{c['S2']:.6g},{c['alpha']:.6g},{c['n']},{c['measured']:.6e},{c['predicted']:.6e},{c['gmean']:.6g},"
                    f"{c['lo']:.6g},{c['hi']:.6g},{c['p']:.4g}\n")
    with open(os.path.join(out, "case5.md"), "w") as f:
        f.write("| S2/σ | α | replicas | measured [kg/s] (mean) | predicted [kg/s] (mean) | measured/predicted "
                "(geometric mean) | 95 % interval | p (ratio = 1) |\n|---|---|---|---|---|---|---|---|\n")
        for c in cells:
            f.write(f"| {c['S2'] / SIGMA:.2f} | {c['alpha']:g} | {c['n']} | {c['measured']:.3g} | {c['predicted']:.3g} | "
                    f"{c['gmean']:.3g} | {c['lo']:.3g} … {c['hi']:.3g} | {c['p']:.2g} |\n")

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_dir")
    ap.add_argument("-o", "--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
    ap.add_argument("--sievedem", default=None)
    ap.add_argument("--case5", default=None,
                    help="output of the Case 5 sweep (scenes/sweeps/thesis-case5.toml: the mu = 0.8, Vn^2 = 3 "
                         "cases with y-zone profiles); without it, the matrix's own mu = 0.8, Vn^2 = 3 cases")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = read_index(a.sweep_dir)
    cases = os.path.join(a.sweep_dir, "cases")
    duration = max((r["simulated_seconds"] for r in rows if math.isfinite(r["simulated_seconds"])), default=math.nan)

    for fig_id, title, panels in groups():
        n = len(panels)
        cols = 3 if n > 4 else 2
        nrows = (n + cols - 1) // cols
        fig, axs = plt.subplots(nrows, cols, figsize=(5 * cols, 3.6 * nrows), squeeze=False)
        for k, (sub, fixed, key, values) in enumerate(panels):
            ax = axs[k // cols][k % cols]
            for ci, v in enumerate(values):
                # Every complete replica thin, their mean bold (the runs share the output times), the label
                # with the cell's mean q ± standard error.
                reps = [r for r in rows if r["status"] == "complete"
                        and all(close(r[k_], x) for k_, x in {**fixed, key: v}.items())]
                curves = [c for c in (read_series(os.path.join(cases, r["name"])) for r in reps) if c[0]]
                if not curves:
                    continue
                col = f"C{ci}"
                for t, _, m in curves:
                    ax.plot(t, m, color=col, lw=0.6, alpha=0.35)
                L_ = min(len(c[0]) for c in curves)
                mean_m = [sum(c[2][i] for c in curves) / len(curves) for i in range(L_)]
                ax.plot(curves[0][0][:L_], mean_m, color=col, lw=1.8,
                        label=f"{label_of(key, v)}: q = {cell_text(rows, **fixed, **{key: v}).split(' (')[0]}/s"
                              + (f" ({len(curves)} runs)" if len(curves) > 1 else ""))
            ax.set_title(sub, fontsize=10)
            ax.set_xlabel("t [s]")
            ax.set_ylabel("mass hold-up m_t")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        for k in range(n, nrows * cols):
            axs[k // cols][k % cols].axis("off")
        fig.suptitle(f"Figure {fig_id}: {title} — sievedem, {duration:.2g} s of shaking per case", fontsize=11)
        fig.tight_layout()
        p = os.path.join(a.out, f"{fig_id}.png")
        fig.savefig(p, dpi=80)
        plt.close(fig)
        print("wrote", p)

    # Flow-rate table: rows (mu, S2, alpha), columns Vn^2.
    lines = [f"Flow rate q = −dm_t/dt [1/s] from t = 0 until the hold-up halves, else over the whole run ({duration:.2g} s of shaking per case; "
             "t½ in brackets where the hold-up halved; with replicas: mean ± standard error over them; the figures draw "
             "every replica thin and their mean bold)\n",
             "| μ | S2/σ | α | " + " | ".join(f"Vn² = {v:g}" for v in VN2S) + " |",
             "|---|---|---|" + "---|" * len(VN2S)]
    for mu in MUS:
        for s in S2S:
            for al in ALPHAS:
                cells = [cell_text(rows, mu=mu, S2=s, alpha=al, vn2=v) for v in VN2S]
                lines.append(f"| {mu:g} | {s / SIGMA:.2f} | {al:g} | " + " | ".join(cells) + " |")
    p = os.path.join(a.out, "matrix_flow_rates.md")
    with open(p, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote", p)

    # Case 5: the Richman-Wang curve through `sievedem compare` (another subcommand), when present.
    bin_ = find_sievedem(a.sievedem)
    note = ""
    ratios = []
    helptext = subprocess.run([bin_, "--help"], capture_output=True, text=True).stdout if bin_ else ""
    has_compare = any(line.split()[:1] == ["compare"] for line in helptext.splitlines())
    if not has_compare:
        note = "`sievedem compare` is not available in this build: the Case 5 Richman–Wang comparison was skipped."
    else:
        if a.case5:
            rows5, cases5 = read_index(a.case5), os.path.join(a.case5, "cases")
        else:
            rows5 = [r for r in rows if close(r["mu"], 0.8) and close(r["vn2"], 3.0)]
            cases5 = cases
        done = 0
        per_run = []  # (S2, alpha, seed, measured kg/s, predicted kg/s, ratio)
        for r in rows5:
            if r["status"] == "complete":
                d = os.path.join(cases5, r["name"])
                res = subprocess.run([bin_, "compare", os.path.join(d, "run.h5"), "-o", os.path.join(a.out, "case5", r["name"])],
                                     capture_output=True, text=True)
                if res.returncode != 0:
                    note = f"`sievedem compare` failed on {r['name']}: {res.stderr.strip()[:300]}"
                    break
                done += 1
                m = re.search(r"overall ratio measured/predicted = ([-+0-9.eE]+|nan|inf)", res.stdout)
                mr = re.search(r"measured ([-+0-9.eE]+|nan|inf) kg/s, predicted ([-+0-9.eE]+|nan|inf) kg/s", res.stdout)
                ratio = float(m.group(1)) if m else math.nan
                ratios.append((r["name"], ratio))
                per_run.append((r["S2"], r["alpha"], r.get("seed", math.nan),
                                float(mr.group(1)) if mr else math.nan, float(mr.group(2)) if mr else math.nan, ratio))
        else:
            cells = case5_cells(per_run)
            write_case5(a.out, per_run, cells)
            resolved = [c for c in cells if c["p"] < 0.05]
            note = (f"{done} Case 5 comparisons (μ = 0.8, Vn² = 3; `sievedem compare` per run) written under "
                    f"{os.path.join(a.out, 'case5')}, {len(cells)} cells of {min((c['n'] for c in cells), default=0)}–"
                    f"{max((c['n'] for c in cells), default=0)} replicas. Measured/predicted mass flow rate per cell "
                    "(geometric mean over the replicas, 95 % interval from Student's t on log ratio; test of ratio = 1): "
                    + "; ".join(f"S2 = {c['S2'] / SIGMA:.2f}σ, α = {c['alpha']:g}: {c['gmean']:.3g} "
                                f"[{c['lo']:.3g}, {c['hi']:.3g}], p = {c['p']:.2g}" for c in cells)
                    + f". The ratio differs from 1 at 5 % in {len(resolved)} of {len(cells)} cells.")
            for r in rows5:
                if r["status"] != "complete":
                    log = os.path.join(cases5, r["name"], "sweep.log")
                    errs = [ln.strip() for ln in open(log, errors="replace") if ln.startswith("error:")] if os.path.exists(log) else []
                    note += f" Not complete: {r['name']} ({errs[-1].split(' [')[0] if errs else r['status']})."
    with open(os.path.join(a.out, "case5_note.txt"), "w") as f:
        f.write(note + "\n")
    print(note)


if __name__ == "__main__":
    main()
