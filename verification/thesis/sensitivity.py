#!/usr/bin/python3
"""Sensitivity of the default case's flow rate to the time step and the stiffness (issue 16 item 4).

    sensitivity.py SWEEP_DIR [-o FIG_DIR]

SWEEP_DIR is the output of `sievedem sweep scenes/sweeps/sensitivity.toml`: the default case
(thesis-sieve.toml) at n = t_c/dt ∈ {10 … 300} with K1 = 1.55e5 N/m and at K1 × 4, × 16 with n = 25, each
over the same independently poured packings (pour.seed). Every setting is compared with its
reference pair by pair on the same packing (paired t over seeds, thesis_stats.paired): the time step
against n = 300 (the finest), the stiffness against K1 × 1 at the same n. For each comparison: the mean
difference of q with its 95 % interval, relative to the reference's mean, the resolution reached (the
interval's half-width relative to q_ref) and the seeds that would resolve a 5 % change at 80 % power.
Beside each setting: the overlap statistics of summary.json per contact kind (largest, 99th
percentile, time with a contact deeper than 1 % of σ) — the thesis's rule is about 1 % of σ.

Writes FIG_DIR/sensitivity.md (tables, tests, the choice of n and K1 with its reason),
FIG_DIR/sensitivity.csv (one row per setting) and FIG_DIR/sensitivity.png; refuses (exit 2) a sweep
whose complete cases come from different builds or simulated durations.
"""
import argparse
import csv
import json
import math
import os
import sys
from collections import defaultdict

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy import stats as st

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from thesis_common import read_index, mean_sd  # noqa: E402
from thesis_stats import paired, ALPHA  # noqa: E402
from make_report import one_build  # noqa: E402

KINDS = ("sphere_sphere", "sphere_bump", "sphere_wall")
RESOLVE = 0.05   # the issue's target: resolve a 5 % change of q
POWER = 0.80     # for the seeds-needed estimate


def seeds_needed(sd_d, q_ref):
    """Pairs R for a two-sided paired t-test at ALPHA to detect a change RESOLVE·q_ref with power POWER:
    the smallest R with (t_{1−α/2,R−1} + t_{POWER,R−1})·sd_d/√R ≤ RESOLVE·q_ref (sd_d: the observed sd of
    the paired differences)."""
    if not (math.isfinite(sd_d) and math.isfinite(q_ref)) or q_ref <= 0:
        return math.nan
    delta = RESOLVE * q_ref
    for r in range(2, 100000):
        if (st.t.ppf(1 - ALPHA / 2, r - 1) + st.t.ppf(POWER, r - 1)) * sd_d / math.sqrt(r) <= delta:
            return r
    return math.inf


def trend(qs, x):
    """The within-packing trend of q against x, pooled over every setting of a series: q_sk − mean_k q_sk
    regressed on x_k − mean_k x_k over the seeds s that have every setting k (seed means removed, so the
    packing-to-packing spread drops out as in a paired test). Returns (slope, ci_low, ci_high, p, seeds);
    Student's t with S·K − S − 1 degrees of freedom (one mean per seed and the slope estimated)."""
    ks = list(range(len(qs)))
    seeds = sorted(set.intersection(*(set(d) for d in qs))) if qs else []
    if len(seeds) < 2 or len(ks) < 2:
        return (math.nan,) * 4 + (len(seeds),)
    xs = np.array(x, float)
    dx, dy = [], []
    for sd in seeds:
        y = np.array([qs[k][sd] for k in ks])
        dx.extend(xs - xs.mean())
        dy.extend(y - y.mean())
    dx, dy = np.array(dx), np.array(dy)
    b = float(dx @ dy / (dx @ dx))
    dof = len(dy) - len(seeds) - 1
    if dof < 1:
        return (b, math.nan, math.nan, math.nan, len(seeds))
    se = math.sqrt(float(((dy - b * dx) ** 2).sum()) / dof / float(dx @ dx))
    h = st.t.ppf(1 - ALPHA / 2, dof) * se
    return (b, b - h, b + h, float(2 * st.t.sf(abs(b) / se, dof)) if se > 0 else 0.0, len(seeds))


def overlaps(sweep_dir, name):
    p = os.path.join(sweep_dir, "cases", name, "summary.json")
    if not os.path.exists(p):
        return {}
    with open(p) as f:
        s = json.load(f)
    out = {}
    for k in KINDS:
        for what in ("overlap_max_", "overlap_p99_", "overlap_time_above_1pct_"):
            v = s.get(what + k)
            out[what + k] = float(v) if isinstance(v, (int, float)) else math.nan
    return out


def stop_reason(sweep_dir, name):
    log = os.path.join(sweep_dir, "cases", name, "sweep.log")
    if not os.path.exists(log):
        return "no log (not run yet?)"
    errs = [ln.strip() for ln in open(log, errors="replace") if ln.startswith("error:")]
    return errs[-1] if errs else "no error line"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_dir")
    ap.add_argument("--restitution", type=float, default=0.9,
                    help="e of the scene's material (thesis-sieve.toml: 0.9), for the restitution error bound")
    ap.add_argument("-o", "--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
    a = ap.parse_args()
    every = read_index(a.sweep_dir)
    done = [r for r in every if r["status"] == "complete"]
    if not done:
        print(f"sensitivity.py: {a.sweep_dir}: no complete case", file=sys.stderr)
        sys.exit(2)
    # One build and one run length (dt differs by design here, so one_build sees one setting at a time).
    build = None
    by_dt = defaultdict(list)
    for r in done:
        by_dt[r["dt"]].append(r)
    for rs in by_dt.values():
        b = one_build(a.sweep_dir, rs)
        if build is not None and b != build:
            print(f"sensitivity.py: {a.sweep_dir}: cases from different builds: {build} and {b}", file=sys.stderr)
            sys.exit(2)
        build = b
    # A run ends at the first step end at or past run.duration, so durations differ by up to one dt.
    durations = [r["simulated_seconds"] for r in done]
    if max(durations) - min(durations) > max(r["dt"] for r in done):
        print(f"sensitivity.py: {a.sweep_dir}: cases of different simulated durations "
              f"{min(durations):g} … {max(durations):g} s", file=sys.stderr)
        sys.exit(2)
    duration = min(durations)

    k1_base = min(r["K1"] for r in done)
    setting = lambda r: (int(round(r["n"])), round(r["K1"] / k1_base, 3))  # noqa: E731
    q = defaultdict(dict)       # setting -> seed -> q
    ov = defaultdict(list)      # setting -> [overlap dicts]
    dt = {}
    wall = defaultdict(list)
    for r in done:
        s = setting(r)
        q[s][int(r["seed"])] = r["flow_rate"]
        ov[s].append(overlaps(a.sweep_dir, r["name"]))
        dt[s] = r["dt"]
        wall[s].append(r["wall_seconds"])
    stopped = defaultdict(list)
    missing = sum(r["status"] == "missing" for r in every)  # not run (yet): neither data nor a fault
    for r in every:
        if r["status"] not in ("complete", "missing"):
            stopped[setting(r)].append((r["name"], stop_reason(a.sweep_dir, r["name"])))
    settings = sorted(set(q) | set(stopped), key=lambda s: (s[1], s[0]))
    n_ref = max(s[0] for s in q if s[1] == 1.0)

    def compare(s, ref):
        seeds = sorted(set(q[s]) & set(q[ref]))
        d = [q[s][k] - q[ref][k] for k in seeds]
        qr = float(np.mean([q[ref][k] for k in seeds])) if seeds else math.nan
        t = paired(d, name=f"paired t, q({s[0]}, ×{s[1]:g}) − q({ref[0]}, ×{ref[1]:g})")
        sd_d = float(np.std(d, ddof=1)) if len(d) > 1 else math.nan
        rho = (float(np.corrcoef([q[s][k] for k in seeds], [q[ref][k] for k in seeds])[0, 1])
               if len(seeds) > 2 else math.nan)
        verdict = ("changes q" if t.verdict != "unresolved" else "no change resolved")
        return dict(ref=ref, seeds=len(seeds), q_ref=qr, diff=t.effect, lo=t.ci_low, hi=t.ci_high, p=t.p,
                    rel=t.effect / qr, rel_lo=t.ci_low / qr, rel_hi=t.ci_high / qr,
                    resolution=(t.ci_high - t.ci_low) / 2 / qr, need=seeds_needed(sd_d, qr), rho=rho,
                    verdict=verdict)

    rows = []
    for s in settings:
        m, sd, k = mean_sd(list(q[s].values())) if s in q else (math.nan, math.nan, 0)
        o = {key: max((x.get(key, math.nan) for x in ov[s]), default=math.nan) for key in
             ([f"overlap_max_{kk}" for kk in KINDS] + [f"overlap_p99_{kk}" for kk in KINDS])}
        o.update({f"overlap_time_above_1pct_{kk}": float(np.mean([x.get(f"overlap_time_above_1pct_{kk}", math.nan)
                                                                   for x in ov[s]])) if ov[s] else math.nan
                  for kk in KINDS})
        ref = (n_ref, 1.0) if s[1] == 1.0 else (s[0], 1.0)
        c = compare(s, ref) if s != ref and s in q and ref in q else None
        rows.append(dict(n=s[0], k1x=s[1], dt=dt.get(s, math.nan), q=m, sd=sd, k=k, stopped=len(stopped[s]),
                         wall=float(np.mean(wall[s])) if wall[s] else math.nan, cmp=c, **o))

    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "sensitivity.csv"), "w", newline="") as f:
        w = csv.writer(f)
        head = ["n [1]", "K1_factor [1]", "dt [s]", "replicas [1]", "stopped [1]", "flow_rate_mean [1/s]",
                "flow_rate_sd [1/s]", "reference_n [1]", "reference_K1_factor [1]", "paired_diff [1/s]",
                "paired_diff_ci_low [1/s]", "paired_diff_ci_high [1/s]", "p_value [1]", "resolution [1]",
                "seeds_for_5pct [1]"]
        head += [f"overlap_max_{k} [1]" for k in KINDS] + [f"overlap_p99_{k} [1]" for k in KINDS]
        head += [f"overlap_time_above_1pct_{k} [s]" for k in KINDS] + ["wall_seconds [s]"]
        w.writerow(head)
        for r in rows:
            c = r["cmp"] or {}
            w.writerow([r["n"], r["k1x"], f"{r['dt']:.6g}", r["k"], r["stopped"], f"{r['q']:.6g}", f"{r['sd']:.6g}",
                        c.get("ref", ("", ""))[0], c.get("ref", ("", ""))[1],
                        *(f"{c[x]:.6g}" if c else "nan" for x in ("diff", "lo", "hi", "p", "resolution", "need"))]
                       + [f"{r[f'overlap_max_{k}']:.6g}" for k in KINDS] + [f"{r[f'overlap_p99_{k}']:.6g}" for k in KINDS]
                       + [f"{r[f'overlap_time_above_1pct_{k}']:.6g}" for k in KINDS] + [f"{r['wall']:.4g}"])

    L = []
    L.append("# Sensitivity of the default case to the time step and the stiffness (issue 16 item 4)\n")
    L.append(f"Generated by `verification/thesis/sensitivity.py` from `{os.path.basename(os.path.abspath(a.sweep_dir))}` "
             f"(`sievedem sweep scenes/sweeps/sensitivity.toml -j 2 -o DIR`). Build: {build}. "
             f"{duration:g} s of shaking per run from independently poured packings (pour.seed), the same "
             f"packings at every setting; q = −dm_t/dt fitted as in the study (sweep index `flow_rate`). "
             f"Each setting is compared with its reference on the same packings (paired t, two-sided, α = {ALPHA}): "
             f"n against n = {n_ref}, K1 × f against K1 × 1 at the same n.\n")
    if missing:
        L.append(f"**Partial**: {missing} of {len(every)} cases not run yet; the tables use the complete ones.\n")
    L.append("| n | K1 | dt [s] | runs | q [1/s] (mean ± sd) | vs | Δq [1/s] (95 % CI) | Δq/q_ref (95 % CI) | p | ρ pair | resolution | seeds for 5 % | max / p99 overlap sphere–sphere | sphere–bump | sphere–wall | time > 1 % σ (bump) [s] | wall [s] |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        c = r["cmp"]
        runs = f"{r['k']}" + (f" (+{r['stopped']} stopped)" if r["stopped"] else "")
        ovs = " | ".join(f"{r[f'overlap_max_{k}']:.3g} / {r[f'overlap_p99_{k}']:.3g}" for k in KINDS)
        if c:
            cc = (f"n {c['ref'][0]}, ×{c['ref'][1]:g} | {c['diff']:+.3g} ({c['lo']:+.3g} … {c['hi']:+.3g}) | "
                  f"{100*c['rel']:+.1f} % ({100*c['rel_lo']:+.1f} … {100*c['rel_hi']:+.1f} %) | {c['p']:.2g} | "
                  f"{c['rho']:+.2f} | ±{100*c['resolution']:.1f} % | {c['need']}")
        else:
            cc = "reference | | | | | | "
        L.append(f"| {r['n']} | ×{r['k1x']:g} | {r['dt']:.3g} | {runs} | {r['q']:.3g} ± {r['sd']:.2g} | {cc} | {ovs} | "
                 f"{r['overlap_time_above_1pct_sphere_bump']:.3g} | {r['wall']:.3g} |")
    L.append("")
    L.append("Overlaps are fractions of σ (sphere–sphere: of the smaller sphere), the largest over the setting's "
             "runs of each run's maximum and 99th percentile over contact-steps; the time above 1 % σ is the "
             "runs' mean; a p99 is the upper edge of its quarter-octave histogram bin (src/run/watchdog.hpp: an upper bound within 19 %). ρ pair: the correlation of q over seeds between the setting and its reference (how much "
             "pairing on one packing removes; the bed is chaotic, so trajectories decorrelate). Resolution: the "
             "half-width of the 95 % interval of Δq relative to q_ref. Seeds for 5 %: pairs for a paired t-test at "
             f"α = {ALPHA} to detect a 5 % change with {POWER:.0%} power, from the observed sd of the differences.\n")
    for s in settings:
        for name, reason in stopped[s]:
            L.append(f"- Stopped: {name}: {reason}")
    if any(stopped.values()):
        L.append("")

    # The choice: the coarsest n whose q is not resolved from n_ref's and whose whole interval lies
    # within ±10 % of it (the size of the study's effects), and whose overlaps satisfy the stiffness rule;
    # the stiffness: the softest K1 whose p99 overlap of every kind is at most 1 % of σ (the thesis's rule,
    # applied to the 99th percentile so that rare impacts do not decide it), if K1 × f changes q
    # unresolvably.
    # Trends pooled over every setting of a series (more power than any one pair).
    L.append("## Trends over all settings (seed means removed)\n")
    qbar = float(np.mean([v for s_ in q for v in q[s_].values()]))
    n_series = sorted(s_ for s_ in q if s_[1] == 1.0)
    k_series = sorted((s_ for s_ in q if s_[0] == min((x[0] for x in q if x[1] != 1.0), default=-1)),
                      key=lambda s_: s_[1])
    for label, series, xk, unit in (("time step", n_series, [math.log10(s_[0]) for s_ in n_series], "per decade of n"),
                                    ("stiffness", k_series, [math.log2(s_[1]) for s_ in k_series], "per doubling of K1")):
        b, lo, hi, p, ns = trend([q[s_] for s_ in series], xk)
        verdict = "no trend resolved" if not (p < ALPHA) else ("q rises" if b > 0 else "q falls")
        L.append(f"- {label} ({', '.join(f'{s_[0]}/×{s_[1]:g}' for s_ in series)}; {ns} packings with every setting): "
                 f"dq = {b:+.3g} 1/s {unit} (95 % CI {lo:+.3g} … {hi:+.3g}), {100*b/qbar:+.1f} % of the mean q "
                 f"({100*lo/qbar:+.1f} … {100*hi/qbar:+.1f} %), p = {p:.2g}: {verdict}.")
    L.append("")

    L.append("## Choice of n and K1\n")
    # Time step. Two requirements: the step's own accuracy on one collision (the restitution error bound
    # of src/integrate/fixed_step.hpp, |Δe|/e <= (ω1·dt)²/4·(1 + 1/e²) with ω1·dt = π(1+e)/(2n), for the
    # sphere–sphere contact, the shortest) at most 1 %, and no resolved change of q against n_ref at
    # this one and every finer n. Equivalence (the whole interval within ±10 % of q_ref, the size of the
    # study's effects) is reported, not required: with a chaotic bed it needs ~R·(CI/10 %)² pairs.
    e = a.restitution
    def e_err(n):
        w = math.pi * (1 + e) / (2 * n)
        return w * w / 4 * (1 + 1 / (e * e))
    base = sorted((r for r in rows if r["k1x"] == 1.0), key=lambda r: -r["n"])
    chosen = n_ref
    for r in base:
        c = r["cmp"]
        if r["n"] != n_ref and (c is None or c["verdict"] != "no change resolved" or r["stopped"]):
            break
        if e_err(r["n"]) <= 0.01:
            chosen = r["n"]
    rc = next(r for r in base if r["n"] == chosen)
    c = rc["cmp"]
    equiv = c and abs(c["rel_lo"]) <= 0.10 and abs(c["rel_hi"]) <= 0.10
    L.append(f"- Time step: **n = {chosen}** (dt = {rc['dt']:.3g} s), the coarsest n whose predicted restitution error "
             f"on a sphere–sphere collision is ≤ 1 % ({100*e_err(chosen):.2f} % at e = {e:g}; n = "
             + ", ".join(f"{r['n']}: {100*e_err(r['n']):.2g} %" for r in base if r["n"] != chosen) +
             f") and at which, as at every finer n, q shows no resolved change against n = {n_ref}"
             + (f" (Δq/q = {100*c['rel']:+.1f} %, 95 % CI {100*c['rel_lo']:+.1f} … {100*c['rel_hi']:+.1f} %)" if c else "")
             + (". Its interval lies within ±10 %: equivalence shown." if equiv else
                f". Equivalence within ±10 % is **not** shown at this resolution: the 95 % interval is wider; "
                f"{c['need'] if c else '?'} pairs would resolve a 5 % change.") )
    # Stiffness: the softest K1 whose 99th-percentile overlap of every contact kind is within 1 % of σ
    # (the thesis's rule, on the p99 so that a rare impact does not decide it) and whose stiffer
    # neighbours change q unresolvably.
    stiff = sorted([r for r in rows if r["n"] == min((x["n"] for x in rows if x["k1x"] != 1.0), default=-1)],
                   key=lambda r: r["k1x"])
    for r in stiff:
        p99 = max(r[f"overlap_p99_{k}"] for k in KINDS)
        mx = max(r[f"overlap_max_{k}"] for k in KINDS)
        c = r["cmp"] if r["k1x"] != 1.0 else None
        eff = (f"Δq/q = {100*c['rel']:+.1f} % ({100*c['rel_lo']:+.1f} … {100*c['rel_hi']:+.1f} %), {c['verdict']}"
               if c else "reference")
        L.append(f"- K1 × {r['k1x']:g} (n = {r['n']}): largest p99 overlap {100*p99:.2f} % of σ, largest overlap "
                 f"{100*mx:.2f} %, wall {r['wall']:.3g} s per run; {eff}.")
    soft = next((r for r in stiff if max(r[f"overlap_p99_{k}"] for k in KINDS) <= 0.01
                 and all(x["cmp"] is None or x["cmp"]["verdict"] == "no change resolved" for x in stiff
                         if x["k1x"] > r["k1x"])), None)
    if soft:
        L.append(f"- Stiffness: **K1 × {soft['k1x']:g}**, the softest whose 99th-percentile overlap of every contact "
                 "kind is within 1 % of σ (the thesis's rule) and above which no stiffer K1 changes q resolvably.")
    else:
        L.append("- Stiffness: no K1 of the series meets the 1 % rule with an unresolved effect of stiffening.")
    L.append("")
    text = "\n".join(L) + "\n"
    with open(os.path.join(a.out, "sensitivity.md"), "w") as f:
        f.write(text)
    print(text)

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.6))
    ns = sorted(r["n"] for r in rows if r["k1x"] == 1.0)
    for seed in sorted({k for s in q for k in q[s]}):
        xs = [n for n in ns if seed in q.get((n, 1.0), {})]
        ax[0].plot(xs, [q[(n, 1.0)][seed] for n in xs], color="0.8", lw=0.8)
    for r in rows:
        if r["k1x"] != 1.0 or r["k"] < 2:
            continue
        h = st.t.ppf(0.975, r["k"] - 1) * r["sd"] / math.sqrt(r["k"])
        ax[0].errorbar(r["n"], r["q"], yerr=h, fmt="o", color="C0", capsize=3)
    ax[0].set_xscale("log")
    ax[0].set_xlabel("n = t_c/dt [1]")
    ax[0].set_ylabel("flow rate q [1/s]")
    ax[0].set_title("time step (K1 × 1): mean, 95 % CI; grey: each packing")
    for r in stiff:
        if r["k"] < 2:
            continue
        h = st.t.ppf(0.975, r["k"] - 1) * r["sd"] / math.sqrt(r["k"])
        ax[1].errorbar(r["k1x"], r["q"], yerr=h, fmt="s", color="C1", capsize=3)
    ax[1].set_xscale("log")
    ax[1].set_xlabel("K1 / 1.55e5 N/m [1]")
    ax[1].set_ylabel("flow rate q [1/s]")
    ax[1].set_title(f"stiffness (n = {stiff[0]['n'] if stiff else '?'})")
    for j, k in enumerate(KINDS):
        ax[2].plot([r["k1x"] for r in stiff], [100 * r[f"overlap_p99_{k}"] for r in stiff], "o-", color=f"C{j}",
                   label=f"p99, {k}")
        ax[2].plot([r["k1x"] for r in stiff], [100 * r[f"overlap_max_{k}"] for r in stiff], "x:", color=f"C{j}",
                   label=f"max, {k}")
    ax[2].axhline(1.0, color="k", lw=0.8)
    ax[2].set_xscale("log")
    ax[2].set_yscale("log")
    ax[2].set_xlabel("K1 / 1.55e5 N/m [1]")
    ax[2].set_ylabel("overlap [% of σ]")
    ax[2].set_title(f"overlaps against stiffness (n = {stiff[0]['n'] if stiff else '?'}); line: 1 % of σ")
    ax[2].legend(fontsize=7)
    nrep = max(r["k"] for r in rows)
    fig.suptitle(f"Default case: sensitivity to dt and K1 — {duration:g} s of shaking, up to {nrep} packings per setting")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "sensitivity.png"), dpi=110)


if __name__ == "__main__":
    main()
