#!/usr/bin/python3
"""Writes verification/thesis/REPORT.md: does sievedem agree with the conclusions of the thesis's
sections 3.2, 3.3 and 4.2? Disagreement is a finding, not a failure (the script exits 0 whenever the
inputs could be read).

    make_report.py --matrix SWEEP_DIR [--case5 SWEEP_DIR] [--case1 RUN_OR_SWEEP_DIR] [--dt SWEEP_DIR]
                   [--figures DIR] [-o REPORT.md] [--note TEXT]

--case5 and --case1 (sweeps with replicas) must come from the matrix's build: the report refuses
(exit 2) to mix builds.

Flow rate q: the index's flow_rate, −dm_t/dt by least squares from t = 0 until the hold-up halves (the whole run when it does not)
(see `sievedem sweep`). Normal vibration energy per unit mass, in units of g σ: E_n = v_2²/(gσ) = α² Vn²;
tangential: E_t = α² (3 − Vn²) (eqs 3-0-3..3-0-10).
"""
import argparse
import datetime
import json
import math
import os
import statistics
import subprocess
import sys
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from thesis_common import read_index, read_csv, num, mean_sd  # noqa: E402
import thesis_stats as ts  # noqa: E402

SIGMA = 0.01
S2S = [0.0104, 0.0108, 0.0112]
ALPHAS = [0.25, 0.5, 1.0]
VN2S = [0.0, 1.0, 2.0, 3.0]
MUS = [0.03, 0.8]


def key(r):
    return (round(r["mu"], 6), round(r["S2"], 6), round(r["alpha"], 6), round(r["vn2"], 6))


# Provenance fields that differ between runs of one build (when, where, how it was called).
PER_RUN = {"started_utc", "date", "time", "host", "command_line", "pid",
           "working_directory"}  # src/io/provenance.hpp writes started_utc, host, command_line


def one_build(sweep_dir, rows, check_settings=True):
    """Refuses (exit 2) a matrix whose complete cases come from different builds or settings: every case's
    summary.json "provenance" (less its per-run fields) must be the same, and so must dt and the
    simulated duration. Returns a one-line description of the build for the report."""
    builds = defaultdict(list)
    for r in rows:
        p = os.path.join(sweep_dir, "cases", r["name"], "summary.json")
        prov = {}
        if os.path.exists(p):
            with open(p) as f:
                prov = json.load(f).get("provenance", {})
        ident = tuple(sorted((k, json.dumps(v, sort_keys=True)) for k, v in prov.items()
                             if k not in PER_RUN and not isinstance(v, dict)))
        builds[ident].append(r["name"])
    settings = defaultdict(list)
    for r in rows:
        settings[(r["dt"], round(r["simulated_seconds"], 6)) if check_settings else ()].append(r["name"])
    for what, groups in (("builds", builds), ("settings (dt, simulated duration)", settings)):
        if len(groups) > 1:
            (a_, ca), (b_, cb) = list(groups.items())[:2]
            print(f"make_report.py: {sweep_dir}: the complete cases come from {len(groups)} different {what}: "
                     f"{ca[0]} ({dict(a_) if what == 'builds' else a_}) and {cb[0]} "
                     f"({dict(b_) if what == 'builds' else b_}); rerun the study with one build "
                     f"(remove the cases of the other, or use a new output folder)", file=sys.stderr)
            sys.exit(2)
    ident = next(iter(builds)) if builds else ()
    return ", ".join(f"{k} {json.loads(v)}" for k, v in ident) or "no provenance recorded in summary.json"


# What names a build across studies of different scenes (scene_file differs between them).
BUILD_KEYS = ("version", "commit", "build_type", "compiler", "target")


def build_of(sweep_dir, rows):
    """The build of a sweep's first complete case, as BUILD_KEYS (one_build has checked the rest agree)."""
    for r in rows:
        p = os.path.join(sweep_dir, "cases", r["name"], "summary.json")
        if os.path.exists(p):
            with open(p) as f:
                prov = json.load(f).get("provenance", {})
            return ", ".join(f"{k} {prov[k]}" for k in BUILD_KEYS if k in prov)
    return "no provenance recorded"


def shown_argv():
    """This script's command line, the text of each --note/--finding shortened to "…" (they are printed
    in full below it)."""
    out, skip = [os.path.basename(sys.argv[0])], False
    for x in sys.argv[1:]:
        out.append("…" if skip else x)
        skip = x in ("--note", "--finding")
    return " ".join(out)


def smean(xs):
    xs = list(xs)
    return statistics.mean(xs) if xs else math.nan


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--matrix", required=True)
    ap.add_argument("--dt", help="an older single-seed dt study (dt-sensitivity*.toml); the replicated one is "
                    "figures/sensitivity.md, quoted when present")
    ap.add_argument("--case5", help="the Case 5 sweep (its runs must be the matrix's build)")
    ap.add_argument("--case1", help="the Case 1 run or sweep with replicas (the matrix's build)")
    ap.add_argument("--figures", default=os.path.join(here, "figures"))
    ap.add_argument("-o", "--out", default=os.path.join(here, "REPORT.md"))
    ap.add_argument("--note", action="append", default=[], help="a line for 'What was run'")
    ap.add_argument("--finding", action="append", default=[], help="a line for 'Reading of the results'")
    a = ap.parse_args()
    rel = lambda p: os.path.relpath(p, os.path.dirname(os.path.abspath(a.out)))

    rows = [r for r in read_index(a.matrix) if r["status"] == "complete"]
    build = one_build(a.matrix, rows)
    for what, d in (("Case 5", a.case5), ("Case 1", a.case1)):
        if d and (os.path.exists(os.path.join(d, "index.csv")) or os.path.exists(os.path.join(d, "index.h5"))):
            other = [r for r in read_index(d) if r["status"] == "complete"]
            one_build(d, other, check_settings=False)  # one build within it, too
            b = build_of(d, other)
            if other and b != build_of(a.matrix, rows):
                print(f"make_report.py: {what} ({d}) comes from another build than the matrix ({a.matrix}): "
                      f"{b} against {build_of(a.matrix, rows)}; rerun it with the matrix's build", file=sys.stderr)
                sys.exit(2)
    reps = defaultdict(list)  # cell → q of each complete replica
    for r in rows:
        reps[key(r)].append(r["flow_rate"])
    q = {k: statistics.mean(v) for k, v in reps.items()}
    nrep = {k: len(v) for k, v in reps.items()}
    # One run's spread about its cell mean, pooled over the cells with ≥ 2 replicas (σ_r: what more
    # replicas average away); NaN with one replica per cell.
    ss = sum((x - q[k]) ** 2 for k, v in reps.items() for x in v if len(v) > 1)
    dof = sum(len(v) - 1 for v in reps.values() if len(v) > 1)
    sigma_r = math.sqrt(ss / dof) if dof > 0 else math.nan
    R = min(nrep.values()) if nrep else 0

    def se(k):  # standard error of a cell's mean q
        return sigma_r / math.sqrt(nrep[k]) if k in nrep else math.nan
    durations = sorted({round(r["simulated_seconds"], 3) for r in rows})
    walls = [r["wall_seconds"] for r in rows]
    L = []
    w = L.append
    w("# sievedem against the thesis's conclusions (Yung 1996, sections 3.2, 3.3, 4.2)\n")
    w("Generated by `verification/thesis/make_report.py`; numbers from the runs named below. A disagreement is "
      "a finding about this code (or about the thesis), not a test failure.\n")
    w("## What was run\n")
    w(f"- Matrix (Cases 2–5): `sievedem sweep scenes/sweeps/thesis-matrix.toml` with {len(q)} of 72 cells complete ({len(rows)} complete runs), "
      f"{', '.join(f'{d:g}' for d in durations)} s of shaking per case (the thesis ran its curves for several seconds), "
      f"n = 25 steps per collision (dt = {rows[0]['dt']:.3g} s; the thesis: 1.77e-6 s), "
      f"{R} independently poured packing(s) per cell (replicas; min over cells), "
      f"one run's spread about its cell mean σ_r = {sigma_r:.3g} 1/s (pooled over {dof} degrees of freedom). "
      f"Every verdict below is a test against no effect at α = {ts.ALPHA} (two-sided): **agrees** / **disagrees** when "
      f"the effect is significant in / against the thesis's direction, **unresolved** otherwise, with the replicas "
      f"that would resolve it. "
      f"Wall time per case on this shared 2-core machine: median {statistics.median(walls):.0f} s "
      f"(range {min(walls):.0f}–{max(walls):.0f} s, two cases at a time).")
    w(f"- Build: {build_of(a.matrix, rows)} (every run of the matrix, Case 5 and Case 1 checked to be this build). Generated {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC from "
      f"`{shown_argv()}`.")
    for n in a.note:
        w(f"- {n}")
    w("")

    # Realization spread (from the dt study at the matrix's n), to judge differences.
    spread = None
    if a.dt and os.path.exists(os.path.join(a.dt, "index.csv")):
        drows = [r for r in read_index(a.dt) if r["status"] == "complete"]
        at25 = [r["flow_rate"] for r in drows if r.get("rule") == "safe" and round(r["n"]) == 25]
        m, sd, k = mean_sd(at25)
        if k > 1:
            spread = sd
            w(f"Statistical spread: the default scene (μ = 0.8, S2 = 1.08σ, α = 0.5, Vn² = 3) at n = 25 gives "
              f"q = {m:.3g} ± {sd:.2g} 1/s (mean ± sd of {k} realizations, time-step study below); "
              f"differences between single matrix cases smaller than about {2 * sd:.2g} 1/s (2 sd) are within noise.\n")

    def fmt_q(k):
        v = q.get(k, math.nan)
        return f"{v:.2f}" if math.isfinite(v) else "—"

    # 1. Aperture.
    w("## 1. The flow rate grows with the aperture S2 (3.3.1, 4.2)\n")
    mono = tot = 0
    lines = []
    for mu in MUS:
        for al in ALPHAS:
            for v in VN2S:
                vals = [q.get((mu, s, al, v), math.nan) for s in S2S]
                if not all(math.isfinite(x) for x in vals):
                    continue
                tot += 1
                ok = vals[0] < vals[1] < vals[2]
                mono += ok
    means = {(mu, s): mean_sd([q[k] for k in q if k[0] == mu and k[1] == s])[0] for mu in MUS for s in S2S}
    if tot:
        w(f"q(1.04σ) < q(1.08σ) < q(1.12σ) holds in {mono} of {tot} (μ, α, Vn²) groups. Mean q over α and Vn²:")
        for mu in MUS:
            w(f"- μ = {mu}: " + ", ".join(f"S2 = {s / SIGMA:.2f}σ: {means[(mu, s)]:.2f}/s" for s in S2S))
        diffs = [q[(mu, S2S[2], al, v)] - q[(mu, S2S[0], al, v)] for mu in MUS for al in ALPHAS for v in VN2S
                 if (mu, S2S[2], al, v) in q and (mu, S2S[0], al, v) in q]
        t = ts.paired(diffs, "q(1.12σ) − q(1.04σ), paired t")
        k, n, p_sign = ts.sign_test(diffs)
        if t.verdict == "unresolved" and len(diffs) > 1:
            t.replicas_needed = ts.replicas_to_resolve(statistics.stdev(diffs), len(diffs), t.effect, sigma_r, max(R, 1))
        w(f"\nTest: {t.line('1/s')}. Sign test: positive in {k} of {n} groups, p = {p_sign:.2g}. "
          f"(A strict three-way order holds by chance in 1 of 6 groups under no effect, so the count above is "
          f"description, not the test.)\n")
        w(f"Verdict: **{t.verdict}**.\n")
    else:
        w("Not enough complete cases.\n")

    # 2. Smooth vs rough.
    w("## 2. Smooth spheres (μ = 0.03) flow faster than rough ones (μ = 0.8) (3.3.1, Figure A3.4e–h)\n")
    pairs = [(q[(0.03, s, al, v)], q[(0.8, s, al, v)]) for s in S2S for al in ALPHAS for v in VN2S
             if (0.03, s, al, v) in q and (0.8, s, al, v) in q]
    if pairs:
        faster = sum(a_ > b_ for a_, b_ in pairs)
        ratios = [a_ / b_ for a_, b_ in pairs if b_ > 0]
        w(f"q(μ = 0.03) > q(μ = 0.8) in {faster} of {len(pairs)} pairs with equal (S2, α, Vn²); median ratio "
          f"q(0.03)/q(0.8) = {statistics.median(ratios):.2f}" + (f" (range {min(ratios):.2f}–{max(ratios):.2f})" if ratios else "") + ".")
        w("At α = 1, S2 = 1.08σ (Figure A3.4e–h): " + "; ".join(
            f"Vn² = {v:g}: {fmt_q((0.03, 0.0108, 1.0, v))} vs {fmt_q((0.8, 0.0108, 1.0, v))}" for v in VN2S) + " (1/s).")
        t = ts.paired([a_ - b_ for a_, b_ in pairs], "q(μ = 0.03) − q(μ = 0.8), paired t")
        if t.verdict == "unresolved" and len(pairs) > 1:
            t.replicas_needed = ts.replicas_to_resolve(statistics.stdev([a_ - b_ for a_, b_ in pairs]), len(pairs),
                                                       t.effect, sigma_r, max(R, 1))
        w(f"\nTest: {t.line('1/s')}.\n")
        w(f"Verdict: **{t.verdict}**.\n")

    # 3. Normal energy dominates.
    w("## 3. The normal vibration energy dominates the flow rate (3.3.3, 4.2)\n")
    w("Within each (μ, S2), Spearman rank correlation of q with the normal energy E_n = α²Vn² and with the "
      "tangential energy E_t = α²(3 − Vn²) over the 12 (α, Vn²) cases; and the relative change of q when the split "
      "Vn² changes at fixed total energy (fixed α) against the change when α changes at fixed Vn².\n")
    w("| μ | S2/σ | ρ(q, E_n) [95 % CI], p | ρ(q, E_t) [95 % CI], p | range over Vn² at fixed α / mean q | range over α at fixed Vn² / mean q |")
    w("|---|---|---|---|---|---|")
    dom_d = []  # per group |ρ_n| − |ρ_t|: > 0 where the normal share orders q better than the tangential
    dom = ngr = 0
    for mu in MUS:
        for s in S2S:
            ks = [(mu, s, al, v) for al in ALPHAS for v in VN2S if (mu, s, al, v) in q]
            if len(ks) < 6:
                continue
            qs = [q[k] for k in ks]
            tn = ts.permutation_correlation([k[2] ** 2 * k[3] for k in ks], qs, name="ρ(q, E_n)")
            tt = ts.permutation_correlation([k[2] ** 2 * (3 - k[3]) for k in ks], qs, name="ρ(q, E_t)")
            rn, rt = tn.effect, tt.effect
            dom_d.append(abs(rn) - abs(rt))
            mq = statistics.mean(qs)
            rv = smean([max(q[(mu, s, al, v)] for v in VN2S) - min(q[(mu, s, al, v)] for v in VN2S)
                                  for al in ALPHAS if all((mu, s, al, v) in q for v in VN2S)]) / mq
            ra = smean([max(q[(mu, s, al, v)] for al in ALPHAS) - min(q[(mu, s, al, v)] for al in ALPHAS)
                                  for v in VN2S if all((mu, s, al, v) in q for al in ALPHAS)]) / mq
            ngr += 1
            dom += bool(abs(rn) > abs(rt) and rv > ra)
            w(f"| {mu} | {s / SIGMA:.2f} | {rn:+.2f} [{tn.ci_low:+.2f}, {tn.ci_high:+.2f}], {tn.p:.2g} | "
              f"{rt:+.2f} [{tt.ci_low:+.2f}, {tt.ci_high:+.2f}], {tt.p:.2g} | {rv:.2f} | {ra:.2f} |")
    if ngr:
        t = ts.paired(dom_d, "|ρ(q, E_n)| − |ρ(q, E_t)|, paired t")
        w(f"\nThe normal share matters more than the total (|ρ_n| > |ρ_t| and the Vn² range exceeds the α range) in "
          f"{dom} of {ngr} (μ, S2) groups (description). Test over the groups: {t.line()}. "
          "A ρ whose permutation p is ≥ 0.05 is not distinguishable from 0 in its group. The sign of ρ(q, E_n) says "
          "whether more normal energy helps (+) or hinders (−) sieving on the whole.\n")
        w(f"Verdict: **{t.verdict}**.\n")

    # 4. Limit energy.
    w("## 4. A limit energy: normal energy helps up to it and hinders beyond it; larger for larger μ, smaller for larger S2 (3.3.3, 4.2)\n")
    w("E_n* = the normal energy α²Vn² (units gσ) of the largest q among the 9 cases with Vn² > 0 (the 3 Vn² = 0 cases "
      "have E_n = 0 and set the baseline). A limit energy in the thesis's sense shows as an E_n* strictly inside the "
      "range (0.25 … 3 excluded at the top: 3 is the largest E_n) with q falling on both sides.\n")
    w("| μ | S2/σ | E_n* | q at E_n* | q at the largest E_n (α = 1, Vn² = 3) | mean q at E_n = 0 | interior peak |")
    w("|---|---|---|---|---|---|---|")
    estar = {}
    interior = 0
    for mu in MUS:
        for s in S2S:
            ks = [(mu, s, al, v) for al in ALPHAS for v in VN2S[1:] if (mu, s, al, v) in q]
            if len(ks) < 6:
                continue
            by_e = defaultdict(list)
            for k in ks:
                by_e[round(k[2] ** 2 * k[3], 6)].append(q[k])
            es = sorted(by_e)
            qe = [statistics.mean(by_e[e]) for e in es]
            i = max(range(len(es)), key=lambda j: qe[j])
            estar[(mu, s)] = es[i]
            inside = 0 < i < len(es) - 1
            interior += inside
            q0 = smean([q[(mu, s, al, 0.0)] for al in ALPHAS if (mu, s, al, 0.0) in q])
            w(f"| {mu} | {s / SIGMA:.2f} | {es[i]:g} | {qe[i]:.2f} | {qe[-1]:.2f} | {q0:.2f} | {'yes' if inside else 'no'} |")
    curves = []
    for mu in MUS:
        for s in S2S:
            by_e = defaultdict(list)
            for al in ALPHAS:
                for v in VN2S[1:]:
                    if (mu, s, al, v) in q:
                        by_e[round(al ** 2 * v, 6)].append(q[(mu, s, al, v)])
            if len(by_e) >= 6:
                es = sorted(by_e)
                curves.append((es, [statistics.mean(by_e[e]) for e in es]))
    peak = ts.permutation_peak(curves, name="curvature of q(E_n), permutation test")
    if estar:
        w(f"\nAn interior peak (a limit energy) appears in {interior} of {len(estar)} (μ, S2) groups (description: "
          f"with no effect the largest of 9 levels lands inside the range 7 times in 9).")
        w(f"Test of a limit energy — q(E_n) bending down over the groups against levels exchanged at random: "
          f"{peak.line()}.")
        cmp_mu = [(estar[(0.8, s)], estar[(0.03, s)]) for s in S2S if (0.8, s) in estar and (0.03, s) in estar]
        gt = sum(a_ > b_ for a_, b_ in cmp_mu)
        ge = sum(a_ >= b_ for a_, b_ in cmp_mu)
        w(f"Larger for larger μ: E_n*(0.8) > E_n*(0.03) at {gt} of {len(cmp_mu)} apertures (≥ at {ge}).")
        dec = []
        for mu in MUS:
            e = [estar.get((mu, s)) for s in S2S]
            if None not in e:
                dec.append(e[0] >= e[1] >= e[2] and e[0] > e[2])
                w(f"Smaller for larger S2, μ = {mu}: E_n* = " + ", ".join(f"{x:g}" for x in e) + f" for S2 = 1.04, 1.08, 1.12σ: "
                  f"{'decreasing' if dec[-1] else 'not decreasing'}.")
        sub = ("unresolved (the position of a peak can be compared only once a peak is established)"
               if peak.verdict != "agrees" else
               "unresolved (3 apertures give 3 paired position differences, below what decides at α = 0.05 "
               "unless all agree with no spread)")
        w(f"\nVerdict — limit energy exists: **{peak.verdict}**; larger for larger μ: {sub}; smaller for larger "
          f"S2: {sub}.\n")
    w("The thesis's specific observations, case by case (q in 1/s):\n")
    obs = []

    def o(text, cond, detail, ks=()):
        # An observation is an order of cells; each adjacent gap is resolved only beyond 2 standard errors
        # of the difference of two cell means, 2·√(se_a² + se_b²) (unknown with one replica per cell).
        noise = ""
        if ks and math.isfinite(sigma_r):
            vals = sorted((q[k], se(k)) for k in ks if k in q)
            small = sum(b[0] - a_[0] < 2 * math.hypot(a_[1], b[1]) for a_, b in zip(vals, vals[1:]))
            if small:
                noise = f"; {small} of {len(vals) - 1} gaps within 2 se: unresolved"
        elif ks:
            noise = "; one replica per cell: gaps not tested"
        obs.append(f"- {text}: {'yes' if cond else 'no'} ({detail}{noise})")

    def g(mu, s, al, v):
        return q.get((mu, s, al, v), math.nan)

    for s in (0.0104, 0.0108):
        a0, a1_, a2_, a3 = (g(0.8, s, 1.0, v) for v in VN2S)
        o(f"μ = 0.8, α = 1, S2 = {s / SIGMA:.2f}σ (A3.8a,b): q(Vn²=1) > q(0) > q(2), q(3)", a1_ > a0 > max(a2_, a3),
          f"{a0:.2f}, {a1_:.2f}, {a2_:.2f}, {a3:.2f} for Vn² = 0..3", [(0.8, s, 1.0, v) for v in VN2S])
    a0, a1_, a2_, a3 = (g(0.8, 0.0112, 1.0, v) for v in VN2S)
    o("μ = 0.8, α = 1, S2 = 1.12σ (A3.8c): q(Vn²=1) < q(0)", a1_ < a0, f"{a0:.2f}, {a1_:.2f}, {a2_:.2f}, {a3:.2f}",
      [(0.8, 0.0112, 1.0, v) for v in VN2S[:2]])
    a0, a1_, a2_, a3 = (g(0.03, 0.0108, 1.0, v) for v in VN2S)
    o("μ = 0.03, α = 1 (A3.7a–c, S2 = 1.08σ shown): the larger Vn², the slower", a0 > a1_ > a2_ > a3,
      f"{a0:.2f}, {a1_:.2f}, {a2_:.2f}, {a3:.2f}", [(0.03, 0.0108, 1.0, v) for v in VN2S])
    a0, a1_, a2_, a3 = (g(0.03, 0.0108, 0.5, v) for v in VN2S)
    o("μ = 0.03, α = 0.5 (A3.7d): q(3) > q(2) > q(1), q(0)", a3 > a2_ > max(a1_, a0), f"{a0:.2f}, {a1_:.2f}, {a2_:.2f}, {a3:.2f}",
      [(0.03, 0.0108, 0.5, v) for v in VN2S])
    for v in (2.0, 3.0):
        x = [g(0.8, 0.0108, al, v) for al in ALPHAS]
        o(f"μ = 0.8, S2 = 1.08σ, Vn² = {v:g} (A3.6c,d): q(α=0.5) > q(0.25) > q(1)", x[1] > x[0] > x[2],
          f"{x[0]:.2f}, {x[1]:.2f}, {x[2]:.2f} for α = 0.25, 0.5, 1", [(0.8, 0.0108, al, v) for al in ALPHAS])
    for v in (1.0, 2.0, 3.0):
        x = [g(0.03, 0.0108, al, v) for al in ALPHAS]
        o(f"μ = 0.03, S2 = 1.08σ, Vn² = {v:g} (A3.5b–d): the smaller α, the faster", x[0] > x[1] > x[2],
          f"{x[0]:.2f}, {x[1]:.2f}, {x[2]:.2f}", [(0.03, 0.0108, al, v) for al in ALPHAS])
    L.extend(obs)
    yes = sum(1 for s in obs if ": yes (" in s)
    resolved = sum(1 for s in obs if ": yes (" in s and "unresolved" not in s and "not tested" not in s)
    w(f"\n{yes} of {len(obs)} specific observations hold as orders of the cell means; {resolved} of them with "
      f"every gap beyond 2 standard errors (the others are orders the noise alone could give).\n")

    w("## Figures and table\n")
    for f in ("A3.3", "A3.4", "A3.4e-h", "A3.5", "A3.6", "A3.7", "A3.8"):
        p = os.path.join(a.figures, f + ".png")
        if os.path.exists(p):
            w(f"- Figure {f}: [{rel(p)}]({rel(p)})")
    tab = os.path.join(a.figures, "matrix_flow_rates.md")
    if os.path.exists(tab):
        w("\n" + open(tab).read())
    note = os.path.join(a.figures, "case5_note.txt")
    if os.path.exists(note):
        w("## Case 5: measured against the Richman–Wang prediction (Figures A3.9–A3.13)\n")
        w(open(note).read().strip() + "\n")
        t5 = os.path.join(a.figures, "case5.md")
        if os.path.exists(t5):
            w(open(t5).read() + "\n")
        c5 = os.path.join(a.figures, "case5_cells.csv")
        if os.path.exists(c5):
            cl = read_csv(c5)
            off = [c for c in cl if num(c["p"]) < ts.ALPHA]
            w(f"The thesis (3.4): \"the plots from the simulations do not compare well with those from the theoretical "
              f"predictions\" (its Table 3.6: μ = 0.8, Vn² = 3, the cells above; its figure captions A3.9–A3.13 list "
              f"Vn² = 0…3 instead, which Table 3.6 contradicts). Test per cell: ln(measured/predicted) = 0 by Student's t "
              f"over the replicas at α = {ts.ALPHA}. The ratio differs from 1 in {len(off)} of {len(cl)} cells "
              f"(measured/predicted {min(num(c['ratio_geometric_mean']) for c in cl):.3g} … "
              f"{max(num(c['ratio_geometric_mean']) for c in cl):.3g}). Verdict on the thesis's statement: "
              f"**{'agrees' if len(off) == len(cl) else ('unresolved' if not off else 'agrees in part')}**"
              f"{'' if len(off) == len(cl) else f' ({len(cl) - len(off)} cell(s) not resolved from 1)'}.\n")

    # Overlaps against the thesis's own rule (about 1 % of the diameter), per contact kind and α.
    w("## Overlaps (the thesis's rule: about 1 % of σ)\n")
    w("Per α over the matrix's complete runs (summary.json; fractions of the flowing sphere's diameter; p99: the "
      "upper edge of the quarter-octave bin holding the 99th percentile of the contacts' overlaps over the run; time: "
      "seconds of the run with some contact above 1 % of σ):\n")
    w("| μ | α | runs | sphere–sphere max | p99 (median over runs) | sphere–bump max | p99 (median) | time above 1 % (median) [s] |")
    w("|---|---|---|---|---|---|---|---|")
    ov = defaultdict(list)
    worst_p99 = worst_max = 0.0
    for r in rows:
        pth = os.path.join(a.matrix, "cases", r["name"], "summary.json")
        if os.path.exists(pth):
            with open(pth) as f:
                sj = json.load(f)
            ov[(round(r["mu"], 6), round(r["alpha"], 6))].append(sj)
    for (mu, al), js in sorted(ov.items()):
        g_ = lambda k: [float(j.get(k, math.nan)) for j in js]
        tab = [max(g_("overlap_max_sphere_sphere")), statistics.median(g_("overlap_p99_sphere_sphere")),
               max(g_("overlap_max_sphere_bump")), statistics.median(g_("overlap_p99_sphere_bump"))]
        tabv = statistics.median([max(x, y) for x, y in zip(g_("overlap_time_above_1pct_sphere_sphere"),
                                                             g_("overlap_time_above_1pct_sphere_bump"))])
        w(f"| {mu} | {al:g} | {len(js)} | " + " | ".join(f"{100 * x:.2f} %" for x in tab) + f" | {tabv:.3g} |")
        worst_p99 = max(worst_p99, tab[1], tab[3])
        worst_max = max(worst_max, tab[0], tab[2])
    if ov:
        w(f"\nAgainst the 1 % rule: the median run's 99th percentile is at most {100 * worst_p99:.2f} % of σ in every "
          f"(μ, α) group{' (within the rule)' if worst_p99 <= 0.01 else ' (beyond the rule)'}; the largest single overlap "
          f"is {100 * worst_max:.2f} % (the rule, read as a bound on every contact, {'holds' if worst_max <= 0.01 else 'does not hold'}; "
          "a bed landing on the mesh at α = 1 makes the largest ones).")
    w("")

    # Time step and stiffness: the replicated study (issue 16 item 4) when its table is committed; the older
    # single-seed dt study's table only when --dt was given.
    sens = os.path.join(here, "figures", "sensitivity.md")
    if os.path.exists(sens):
        w("## Time step and stiffness (the default case; its own study and build, named in it)\n")
        w("From `verification/thesis/sensitivity.py` on `scenes/sweeps/sensitivity.toml` (issue 16 item 4), which "
          "chose this study's n = 25 and K1 = 1.55e5 N/m; quoted as committed, not rerun here:\n")
        w(open(sens).read())
        p = os.path.join(here, "figures", "sensitivity.png")
        if os.path.exists(p):
            w(f"\n![time step and stiffness]({rel(p)})\n")
    md = os.path.join(a.figures, "dt_sensitivity.md")
    if a.dt and os.path.exists(md):
        w("## Time-step sensitivity, single seeds (default scene)\n")
        w(open(md).read())
        p = os.path.join(a.figures, "dt_sensitivity.png")
        if os.path.exists(p):
            w(f"\n![dt sensitivity]({rel(p)})\n")

    # Case 1.
    if a.case1:
        w("## Case 1: depth profiles on a plane floor (3.2, Figures 3.1, 3.2)\n")
        w("Thesis: the granular temperature is highest at the vibrating floor and decreases upwards; the solid "
          "fraction peaks somewhere in the middle of the depth.\n")
        res = subprocess.run([sys.executable, os.path.join(here, "plot_profiles.py"), a.case1, "-o", a.figures],
                             capture_output=True, text=True)
        w("```\n" + (res.stdout + res.stderr).strip() + "\n```\n")
        pc = os.path.join(a.figures, "case1_profiles.csv")
        if res.returncode == 0 and os.path.exists(pc):
            pr = [r for r in read_csv(pc) if num(r["solid_fraction"]) > 0.01]
            y = [num(r["y_over_sigma"]) for r in pr]
            W = [num(r["W"]) for r in pr]
            nu = [num(r["solid_fraction"]) for r in pr]
            kW = max(range(len(W)), key=lambda i: W[i])
            kn = max(range(len(nu)), key=lambda i: nu[i])
            lowest = kW <= 1
            mid = 0.15 * (y[-1] - y[0]) < y[kn] - y[0] < 0.85 * (y[-1] - y[0])
            dec = sum(W[i + 1] <= W[i] for i in range(kW, len(W) - 1)) / max(1, len(W) - 1 - kW)
            kmin = min(range(len(W)), key=lambda i: W[i])
            shape = (f"W peaks at y/σ = {y[kW]:.1f} (W = {W[kW]:.2f}) in the mean profile; above the peak W falls in "
                     f"{100 * dec:.0f} % of the zone steps, to its minimum {W[kmin]:.3f} at y/σ = {y[kmin]:.1f}, and "
                     f"rises again to {W[-1]:.2f} in the dilute top of the bed (description)")
            reps_csv = os.path.join(a.figures, "case1_replicas.csv")
            if os.path.exists(reps_csv):
                br = read_csv(reps_csv)
                # Per bed d = W(lowest occupied zone) − the largest W above it: > 0 where the floor is the hottest
                # zone. Taking the max over the zones above biases d low, against the thesis (conservative).
                tW = ts.paired([num(r["W_floor"]) - num(r["W_max_above"]) for r in br],
                               "W(floor zone) − largest W above it per bed, t")
                # Per bed the ν peak's height as a fraction of the occupied bed, f = (y_peak − y_floor)/(y_top −
                # y_floor); "inside" as the thesis draws it (Figure 3.2): 0.15 < f < 0.85, both margins tested.
                fr = [(num(r["y_nu_peak"]) - num(r["y_floor"])) / (num(r["y_top"]) - num(r["y_floor"])) for r in br]
                lo_ = ts.paired([f - 0.15 for f in fr], "f − 0.15 per bed, t")
                hi_ = ts.paired([0.85 - f for f in fr], "0.85 − f per bed, t")
                v_nu = ("disagrees" if "disagrees" in (lo_.verdict, hi_.verdict) else
                        "agrees" if lo_.verdict == hi_.verdict == "agrees" else "unresolved")
                w(f"- Temperature highest at the floor, over {len(br)} independently poured beds: {tW.line()}. "
                  f"{shape}. Verdict: **{tW.verdict}**"
                  f"{' (the decrease upwards is not monotone: a temperature rise at the free surface the thesis does not report)' if dec <= 0.7 and tW.verdict == 'agrees' else ''}.")
                w(f"- Solid fraction peaks inside the bed: the peak's height as a fraction of the occupied bed, "
                  f"f = " + ", ".join(f"{f:.2f}" for f in fr) + f" (mean ν peak {nu[kn]:.2f} at y/σ = {y[kn]:.1f} of a "
                  f"bed {y[-1]:.1f}σ high); tests of 0.15 < f < 0.85: {lo_.line()}; {hi_.line()}. Verdict: **{v_nu}**.")
            else:
                w(f"- Temperature highest at the floor: {'yes' if lowest else 'no'} ({shape}); one bed, not tested. "
                  f"Verdict: **unresolved** (run the replicas: scenes/sweeps/thesis-case1.toml).")
                w(f"- Solid fraction peaks inside the bed: {'yes' if mid else 'no'} (ν = {nu[kn]:.2f} at y/σ = {y[kn]:.1f} "
                  f"of a bed {y[-1]:.1f}σ high); one bed, not tested. Verdict: **unresolved**.")
            p = os.path.join(a.figures, "case1_profiles.png")
            w(f"\n![Case 1 profiles]({rel(p)})\n")

    if a.finding:
        w("## Reading of the results\n")
        for f_ in a.finding:
            w(f"- {f_}")
        w("")
    w("## What is left\n")
    if R < 5:
        w(f"- {R} replica(s) per cell: the study asks for ≥ 5 (`replicas = 5` in the sweep file).")
    if len(q) < 72:
        w(f"- {72 - len(q)} of 72 cells have no complete replica (listed in the table above).")
    short = sorted({r["name"].rsplit("_seed-", 1)[0] for r in read_index(a.matrix) if r["status"] != "complete"})
    if short:
        w(f"- {len(short)} cell(s) lost replicas to the numerical watchdog or a failure: " + ", ".join(short[:12])
          + (" …" if len(short) > 12 else "") + " (each run's sweep.log gives the reason).")
    w("- The unresolved verdicts above say how many replicas per cell would resolve them; rerunning the sweep with a larger "
      "`replicas` into the same folder runs only the new replicas (each complete case whose recipe is unchanged is "
      "kept).")
    with open(a.out, "w") as f:
        f.write("\n".join(L) + "\n")
    print("wrote", a.out)


if __name__ == "__main__":
    main()
