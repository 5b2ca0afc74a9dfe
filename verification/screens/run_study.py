#!/usr/bin/python3
"""Near-mesh kinetics (issue 18 item 4): a three-class feed at 0.8, 0.95 and 1.1 S2 (equal mass
fractions) against the monosized feed of each class (the same expected total mass), each over R pour
seeds; per class the first-order rate constant k (1/s) of partition.csv (W(t) = W0 exp(-k t) fitted to
the class's mass not yet passed over the whole shaking run).

    run_study.py --sievedem BIN -o DIR [--full] [-R N] [--duration S] [-j N] [--report FILE] [--reuse]

Reduced (default, the ctest verification.screens): R = 2, a third of the spheres, 0.1 s of shaking:
checks the machinery, carries no physical verdict. --full: R = 8, the scenes' counts, 1.0 s of shaking.
Writes DIR/near_mesh.csv (per feed and class: mean, sd, se and Student-t 95 % interval of k),
DIR/near_mesh_replicas.csv (every run's k), DIR/near_mesh_tests.csv (mixture - mono per class, Welch;
"k falls as d -> S2", one-sided), DIR/near_mesh.png and the report (DIR/REPORT.md unless --report).
Refuses (exit 2) runs of different builds or run lengths in one report. Exit 1 when a run fails.
"""
import argparse
import concurrent.futures as cf
import csv
import datetime
import json
import math
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "thesis"))
import near_stats as ns  # noqa: E402
from make_report import PER_RUN  # noqa: E402  (the provenance fields that differ between runs of one build)

S2 = 0.0108  # m, the aperture while shaking (the scenes')
CLASSES = [0.80, 0.95, 1.10]  # d/S2
# feed name -> (scene, full count, class indices it holds); the mono counts keep the mixture's expected
# total mass (see the scenes' headers).
FEEDS = {
    "mix": ("near-mesh-mix.toml", 150, [0, 1, 2]),
    "mono-080": ("near-mesh-mono-080.toml", 227, [0]),
    "mono-095": ("near-mesh-mono-095.toml", 136, [1]),
    "mono-110": ("near-mesh-mono-110.toml", 87, [2]),
}


def die(msg, code=2):
    print(f"run_study.py: {msg}", file=sys.stderr)
    sys.exit(code)


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def run_one(bin_, feed, seed, a, out):
    scene, count, _ = FEEDS[feed]
    if a.reuse and os.path.exists(os.path.join(out, "summary.json")):
        return out, 0.0, ""
    n = max(3, round(count * a.scale))
    cmd = [bin_, "run", os.path.join(HERE, scene), "-o", out, "--overwrite", "--no-plot", "--progress", "none",
           "--set", f"pour.seed={seed}", "--set", f"pour.count={n}", "--set", f"run.duration={a.duration}",
           "--set", f"pour.max_time={a.pour_time}"]
    t0 = time.monotonic()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        return out, -1.0, f"{' '.join(cmd)} exited {p.returncode}:\n{p.stdout[-2000:]}"
    return out, time.monotonic() - t0, ""


def class_k(run_dir, feed):
    """k per class of one run from its partition.csv (the last time). A class of which nothing passed has
    k = 0 (W(t) = W0: partition.csv gives 0, or nan from a build before it did); nan with mass passed is
    refused."""
    rows = read_rows(os.path.join(run_dir, "partition.csv"))
    t_end = max(float(r["time [s]"]) for r in rows)
    rows = [r for r in rows if float(r["time [s]"]) == t_end]
    idx = FEEDS[feed][2]
    if len(rows) != len(idx):
        die(f"{run_dir}/partition.csv: {len(rows)} classes at t = {t_end} s, expected {len(idx)}")
    series = read_rows(os.path.join(run_dir, "series.csv"))
    ts = [float(r["time [s]"]) for r in series]
    mid = min(range(len(ts)), key=lambda i: abs(ts[i] - 0.5 * (ts[0] + ts[-1])))
    out = []
    for j, (r, ci) in enumerate(zip(rows, idx)):
        x = float(r["d_over_S2 [1]"])
        if abs(x - CLASSES[ci]) > 1e-9:
            die(f"{run_dir}/partition.csv: class d/S2 = {x}, expected {CLASSES[ci]}")
        k, se, passed = float(r["rate_constant [1/s]"]), float(r["rate_constant_std_error [1/s]"]), \
            float(r["passed_mass [kg]"])
        if math.isnan(k):
            if passed != 0.0:
                die(f"{run_dir}/partition.csv: class {x} S2 has mass passed ({passed} kg) but no rate constant")
            k, se = 0.0, 0.0
        # First-order check: the class's mass passed in the run's second half over its first half;
        # W0 exp(-k t) gives exp(-k T/2) (a stall gives ~0, an accelerating passage > 1).
        # (passed_mass_class_k, not holdup_class_k: the hold-up of a class that cannot pass still moves as
        # its spheres settle into and rise out of the apertures.)
        w = [float(q[f"passed_mass_class_{j + 1} [kg]"]) for q in (series[0], series[mid], series[-1])]
        halves = (w[2] - w[1]) / (w[1] - w[0]) if w[0] != w[1] else math.nan
        out.append({"class": ci, "d_over_S2": x, "k": k, "k_se": se, "halves": halves,
                    "passed_fraction": float(r["passed_fraction [1]"]), "time": t_end})
    return out


def one_build(run_dirs):
    """The provenance of every run (less its per-run fields and the scene file, which names the feed) and
    the simulated duration must be the same; refuses (exit 2) otherwise. Returns the build's description."""
    builds, lengths = {}, {}
    for d in run_dirs:
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        prov = s.get("provenance", {})
        ident = tuple(sorted((k, json.dumps(v)) for k, v in prov.items()
                             if k not in PER_RUN and k != "scene_file" and not isinstance(v, dict)))
        builds.setdefault(ident, []).append(d)
        lengths.setdefault(round(s["simulated_seconds"], 4), []).append(d)
    for what, g in (("builds", builds), ("run lengths (simulated seconds)", lengths)):
        if len(g) > 1:
            (ka, da), (kb, db) = list(g.items())[:2]
            die(f"the runs come from {len(g)} different {what}: {da[0]} ({dict(ka) if what == 'builds' else ka}) "
                f"and {db[0]} ({dict(kb) if what == 'builds' else kb}); rerun into a new output folder "
                f"(or without --reuse)")
    ident = next(iter(builds))
    return ", ".join(f"{k} {json.loads(v)}" for k, v in ident) or "no provenance in summary.json", \
        next(iter(lengths))


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow([f"{v:.10g}" if isinstance(v, float) else v for v in r])


def plot(path, table, title):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return "not drawn: matplotlib is missing (Debian's python3-matplotlib, scripts/install-deps.sh)"
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for feed, label, dx, m in (("mix", "three-class mixture", -0.006, "o"), ("mono", "monosized feed", 0.006, "s")):
        rows = [r for r in table if (r["feed"] == "mix") == (feed == "mix")]
        x = [r["x"] + dx for r in rows]
        y = [r["s"]["mean"] for r in rows]
        err = [[r["s"]["mean"] - r["s"]["lo"] for r in rows], [r["s"]["hi"] - r["s"]["mean"] for r in rows]]
        ax.errorbar(x, y, yerr=err, fmt=m, capsize=4, label=label)
    ax.axvline(1.0, color="grey", lw=0.8, ls="--")
    ax.axhline(0.0, color="grey", lw=0.5)
    ax.set_xlabel("d/S2 [1]")
    ax.set_ylabel("rate constant k [1/s]")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sievedem", required=True)
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--full", action="store_true")
    ap.add_argument("-R", "--replicas", type=int)
    ap.add_argument("--duration", type=float, help="s of shaking")
    ap.add_argument("-j", "--jobs", type=int, default=2)
    ap.add_argument("--report")
    ap.add_argument("--reuse", action="store_true", help="keep runs that finished (resume); builds still checked")
    a = ap.parse_args()
    a.replicas = a.replicas or (8 if a.full else 2)
    a.duration = a.duration or (1.0 if a.full else 0.1)
    a.scale = 1.0 if a.full else 1.0 / 3.0
    a.pour_time = 0.4 if a.full else 0.2
    if a.replicas < 2:
        die(f"-R {a.replicas}: at least 2 replicas (a standard deviation needs two)")
    if not (0.0 < a.duration <= 100.0):
        die(f"--duration {a.duration}: allowed (0, 100] s")
    bin_ = os.path.abspath(a.sievedem)
    if not os.access(bin_, os.X_OK):
        die(f"--sievedem {a.sievedem}: not an executable")
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    report = os.path.abspath(a.report) if a.report else os.path.join(out, "REPORT.md")

    t0 = time.monotonic()
    jobs = [(feed, seed, os.path.join(out, "runs", feed, f"seed-{seed}"))
            for feed in FEEDS for seed in range(1, a.replicas + 1)]
    with cf.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
        results = list(ex.map(lambda j: run_one(bin_, j[0], j[1], a, j[2]), jobs))
    failed = [msg for _, w, msg in results if w < 0]
    if failed:
        print("\n".join(failed), file=sys.stderr)
        die(f"{len(failed)} of {len(jobs)} runs failed (above)", 1)
    wall = time.monotonic() - t0
    build, run_length = one_build([j[2] for j in jobs])

    # Every run's k per class.
    ks = {}  # (feed, class) -> [k per seed, in seed order]
    halves = {}  # (feed, class) -> [mass passed in the second half over the first, per seed]
    rep_rows = []
    for feed, seed, d in jobs:
        for c in class_k(d, feed):
            ks.setdefault((feed, c["class"]), []).append(c["k"])
            rep_rows.append([feed, seed, c["class"] + 1, c["d_over_S2"], c["k"], c["k_se"], c["passed_fraction"],
                             c["time"], c["halves"]])
            halves.setdefault((feed, c["class"]), []).append(c["halves"])
    write_csv(os.path.join(out, "near_mesh_replicas.csv"),
              ["feed [text]", "seed [1]", "class [1]", "d_over_S2 [1]", "rate_constant [1/s]",
               "rate_constant_fit_std_error [1/s]", "passed_fraction [1]", "run_length [s]",
               "second_over_first_half_passed [1]"], rep_rows)

    table = []
    for (feed, ci), xs in ks.items():
        table.append({"feed": feed, "class": ci, "x": CLASSES[ci], "s": ns.summary(xs), "xs": xs})
    table.sort(key=lambda r: (r["feed"] != "mix", r["class"]))
    write_csv(os.path.join(out, "near_mesh.csv"),
              ["feed [text]", "class [1]", "d_over_S2 [1]", "replicas [1]", "run_length [s]", "k_mean [1/s]",
               "k_sd [1/s]", "k_se [1/s]", "k_ci95_low [1/s]", "k_ci95_high [1/s]"],
              [[r["feed"], r["class"] + 1, r["x"], r["s"]["n"], run_length, r["s"]["mean"], r["s"]["sd"],
                r["s"]["se"], r["s"]["lo"], r["s"]["hi"]] for r in table])

    # Mixture - mono per class (Welch), and k falling as d -> S2 (mixture: paired by seed; mono: Welch).
    tests = []
    mono_name = {0: "mono-080", 1: "mono-095", 2: "mono-110"}
    for ci in range(3):
        a_, b_ = ks[("mix", ci)], ks[(mono_name[ci], ci)]
        w = ns.welch(a_, b_)
        v = ns.mix_verdict(w)
        if all(x == 0.0 for x in a_ + b_):
            v = "none passes (k = 0 in both)"
        tests.append([f"mix - mono at {CLASSES[ci]:.2f} S2", "Welch two-sided", w["diff"], w["t"], w["dof"], w["p"], v])
    for i in range(2):
        hi, lo = CLASSES[i], CLASSES[i + 1]
        diffs = [p - q for p, q in zip(ks[("mix", i)], ks[("mix", i + 1)])]
        r = ns.one_sided_greater(diffs)
        tests.append([f"mix: k({hi:.2f} S2) - k({lo:.2f} S2) > 0", "paired t one-sided", r["mean"], r["t"], r["dof"],
                      r["p"], ns.trend_verdict(r)])
        r = ns.welch_greater(ks[(mono_name[i], i)], ks[(mono_name[i + 1], i + 1)])
        tests.append([f"mono: k({hi:.2f} S2) - k({lo:.2f} S2) > 0", "Welch one-sided", r["mean"], r["t"], r["dof"],
                      r["p"], ns.trend_verdict(r)])
    write_csv(os.path.join(out, "near_mesh_tests.csv"),
              ["test [text]", "method [text]", "difference [1/s]", "t [1]", "dof [1]", "p [1]", "verdict [text]"],
              tests)

    # The 1.1 S2 class cannot pass a rigid square aperture of side S2: any mass passed is a defect.
    big = [r for r in rep_rows if r[2] == 3 and (r[6] > 0.0 or r[4] != 0.0)]
    title = (f"near-mesh kinetics: k against d/S2, 95 % Student-t intervals\n"
             f"R = {a.replicas} pour seeds per feed, {run_length:g} s of shaking"
             f"{'' if a.full else ' (reduced CI run: no physical verdict)'}")
    png_note = plot(os.path.join(out, "near_mesh.png"), table, title)

    rel = "" if os.path.dirname(report) == out else "results"
    fig = os.path.join(rel, "near_mesh.png")
    cmd = " ".join(["verification/screens/run_study.py"] + [x for x in sys.argv[1:] if x != "--reuse"])
    walltxt = (f"wall time {wall:.0f} s for {len(jobs)} runs, {a.jobs} at a time" if not a.reuse else
               f"with --reuse: the finished runs of an earlier call kept (their wall time is not this call's)")
    now = datetime.datetime.now(datetime.timezone.utc)
    lines = [
        "# Near-mesh kinetics: rate constant against d/S2, mixture against monosized feeds",
        "",
        "Generated by `verification/screens/run_study.py` (do not edit by hand; issue 18 item 4).",
        "",
        f"- Command: `{cmd}` (from the repository root).",
        f"- Build: {build}. Generated {now:%Y-%m-%d %H:%M} UTC; {walltxt}.",
        f"- Runs: {'full study' if a.full else 'REDUCED (CI) run: a third of the spheres, too short to carry a verdict'}; "
        f"R = {a.replicas} pour seeds (1..{a.replicas}) per feed, {run_length:g} s of shaking each "
        f"(pour settling ≤ {a.pour_time} s), S2 = {S2 * 1e3:.1f} mm, the thesis's 4 × 4 closed mesh and Case 3 "
        f"motion. Mixture: {round(150 * a.scale)} spheres, equal mass fractions of 0.80, 0.95 and 1.10 S2; "
        f"monosized feeds of the same expected total mass ({', '.join(str(round(FEEDS[f][1] * a.scale)) for f in ('mono-080', 'mono-095', 'mono-110'))} spheres).",
        "- k: partition.csv's first-order rate constant, W(t) = W0 exp(−k t) fitted by least squares to the class's "
        "mass not yet passed over the whole shaking run; a class of which nothing passed has k = 0.",
        "",
        "## Rate constant per class (near_mesh.csv)",
        "",
        "| feed | d/S2 | R | mean k [1/s] | sd [1/s] | se [1/s] | 95 % interval [1/s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in table:
        s = r["s"]
        lines.append(f"| {r['feed']} | {r['x']:.2f} | {s['n']} | {s['mean']:.4g} | {s['sd']:.3g} | {s['se']:.3g} | "
                     f"[{s['lo']:.4g}, {s['hi']:.4g}] |")
    lines += ["", "Is the passage first order? The class's mass passed in the second half of the run over that in "
              "the first half (passed_mass_class_k of series.csv): W0 exp(−k t) gives exp(−k T/2) (T the run length). A ratio near 0 is a stall "
              "(the class stops passing: blinding of the apertures), one above 1 a passage that speeds up; "
              "either way k is then a fitted mean rate, not a first-order constant.", "",
              "| feed | d/S2 | observed ratio, mean of the seeds with a first-half loss | first order exp(−k̄ T/2) |",
              "|---|---|---|---|"]
    for r in table:
        h = [v for v in halves[(r["feed"], r["class"])] if math.isfinite(v)]
        hm = f"{sum(h) / len(h):.3g} ({len(h)} of {r['s']['n']})" if h else "— (nothing passed)"
        lines.append(f"| {r['feed']} | {r['x']:.2f} | {hm} | {math.exp(-r['s']['mean'] * run_length / 2):.3g} |")
    lines += ["", "## Tests at α = 0.05 (near_mesh_tests.csv)", "",
              "Mixture − mono: Welch's two-sided t-test per class (hindered: the mixture's k lower; helped: higher). "
              "k falls as d → S2: in the mixture the paired difference of one seed's two classes, one-sided "
              "(H1: mean > 0); between monosized feeds (independent runs) Welch's one-sided test.", "",
              "| test | method | difference [1/s] | t | dof | p | verdict |", "|---|---|---|---|---|---|---|"]
    for t in tests:
        lines.append(f"| {t[0]} | {t[1]} | {t[2]:.4g} | {t[3]:.3g} | {t[4]:.3g} | {t[5]:.3g} | {t[6]} |")
    lines += ["", "## The 1.1 S2 class", "",
              "Its diameter (11.88 mm) exceeds the side of the square aperture (10.8 mm), so it cannot pass a rigid "
              "mesh; the soft contact would need an overlap of 0.54 mm on each side (4.5 % of d), a force of "
              "~84 N against its weight of 0.01 N. "
              + ("In every run nothing of it passed: k = 0, as it must be." if not big else
                 f"DEFECT: {len(big)} runs report mass of it passed or a non-zero k: " +
                 "; ".join(f"{r[0]} seed {r[1]} passed fraction {r[6]:.3g}, k {r[4]:.3g} 1/s" for r in big[:5])),
              "", "## Figure", "",
              f"![k against d/S2]({fig}) {png_note}" if png_note else f"![k against d/S2]({fig})",
              f"({'full study' if a.full else 'reduced run'}: R = {a.replicas}, {run_length:g} s of shaking; in the "
              f"folder {rel or 'of the report'} with the CSV files.)", ""]
    if not a.full:
        lines.insert(2, "**Reduced run: the verdicts below exercise the machinery; with R = 2 and short runs "
                     "they carry no physical conclusion.**\n")
    with open(report, "w") as f:
        f.write("\n".join(lines))
    if rel:  # the report lives outside DIR: its figure and tables go beside it
        os.makedirs(os.path.join(os.path.dirname(report), rel), exist_ok=True)
        for n in ("near_mesh.csv", "near_mesh_tests.csv", "near_mesh_replicas.csv", "near_mesh.png"):
            if os.path.exists(os.path.join(out, n)):
                shutil.copy(os.path.join(out, n), os.path.join(os.path.dirname(report), rel, n))
    print(f"run_study.py: {len(jobs)} runs in {wall:.0f} s; wrote {out}/near_mesh.csv, near_mesh_replicas.csv, "
          f"near_mesh_tests.csv, near_mesh.png, and {report}")
    for t in tests:
        print(f"  {t[0]}: {t[6]} (p = {t[5]:.3g})")
    if big:
        print(f"run_study.py: DEFECT: the 1.1 S2 class passed in {len(big)} runs (see the report)", file=sys.stderr)


if __name__ == "__main__":
    main()
