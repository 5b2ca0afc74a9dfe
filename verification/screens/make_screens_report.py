#!/usr/bin/python3
"""The screens report (issue 18 item 6): one generated verification/screens/REPORT.md with its figures
and tables, from one build folder:

    make_screens_report.py --build BUILD -o DIR [--report FILE] [--reduced] [-j N] [--reuse]
                           [--near-replicas N] [--partition-replicas N] [--partition-duration S]
                           [--inclined-seeds N]

  1. the partition curve T(d/S2) at three times from verification/screens/partition.toml (eight classes,
     d/S2 = 0.5 … 1.2) over R pour seeds: mean passed fraction per class with a Student-t 95 % interval;
  2. the rate constant k against d/S2: the near-mesh study, run by run_study.py (its report's tables
     are merged here; not duplicated);
  3. the geometric passage probability with its Monte Carlo check: verify_mesh_passage (--full unless
     --reduced) and plot_mesh_passage.py, Gaudin's (1 − d/a)² beside it;
  4. the screening efficiency of the inclined, fed screen against inclination: scenes/sweeps/inclined.toml
     with the feed.seed axis widened to N seeds, summarised by inclined.py.

BUILD is one build folder: BUILD/sievedem and BUILD/verification/mesh_passage/verify_mesh_passage.
The runs go to DIR; the report (DIR/REPORT.md unless --report) and, when it lies outside DIR, a copy of
its figures and CSVs in results/ beside it. Refuses (exit 2) sievedem runs of more than one build
(summary.json provenance, less its per-run fields) or, within one part, of more than one run length, as
run_study.py and verification/thesis/make_report.py do. Exit 1 when a run or a check fails.
"""
import argparse
import concurrent.futures as cf
import csv
import datetime
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "thesis"))
import near_stats as ns  # noqa: E402
from make_report import PER_RUN  # noqa: E402  (the provenance fields that differ between runs of one build)

S2 = 0.0108  # m, the aperture while shaking (partition.toml's, the near-mesh scenes', inclined-screen.toml's)


def die(msg, code=2):
    print(f"make_screens_report.py: {msg}", file=sys.stderr)
    sys.exit(code)


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow([f"{v:.10g}" if isinstance(v, float) else v for v in r])


def build_of(summary_path):
    """The build identity of one run: its summary.json provenance less the per-run fields and the scene
    file (which names the feed), and its simulated duration."""
    with open(summary_path) as f:
        s = json.load(f)
    prov = s.get("provenance", {})
    ident = tuple(sorted((k, json.dumps(v)) for k, v in prov.items()
                         if k not in PER_RUN and k != "scene_file" and not isinstance(v, dict)))
    return ident, round(float(s["simulated_seconds"]), 4)


def one_build(parts):
    """parts: {part name: [summary.json paths]}. Every run of every part must come from one build, and the
    runs of one part must have one run length; refuses (exit 2) otherwise. Returns (the build's
    description, {part: run length in s})."""
    builds, lengths = {}, {}
    for part, paths in parts.items():
        per = {}
        for p in paths:
            ident, length = build_of(p)
            builds.setdefault(ident, []).append(p)
            per.setdefault(length, []).append(p)
        if len(per) > 1:
            (la, pa), (lb, pb) = list(per.items())[:2]
            die(f"{part}: the runs have {len(per)} different run lengths: {pa[0]} ({la} s) and {pb[0]} ({lb} s); "
                f"rerun into a new output folder (or without --reuse)")
        if not per:
            die(f"{part}: no runs")
        lengths[part] = next(iter(per))
    if len(builds) > 1:
        (ka, pa), (kb, pb) = list(builds.items())[:2]
        die(f"the runs come from {len(builds)} different builds: {pa[0]} ({dict(ka)}) and {pb[0]} ({dict(kb)}); "
            f"rerun every part with one build into a new output folder (or without --reuse)")
    ident = next(iter(builds))
    return ", ".join(f"{k} {json.loads(v)}" for k, v in ident) or "no provenance in summary.json", lengths


def run(cmd, log):
    """Runs cmd, its output to log; exit 1 with the log's tail when it fails."""
    with open(log, "w") as f:
        p = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        with open(log) as f:
            tail = f.read()[-3000:]
        die(f"{' '.join(cmd)} exited {p.returncode} (log {log}):\n{tail}", 2 if p.returncode == 2 else 1)


def plt_or_none():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        return plt
    except ImportError:
        die("matplotlib is missing (Debian's python3-matplotlib, scripts/install-deps.sh): the report needs its figures")


# ---------------------------------------------------------------------------------------------------
# 1. The partition curve.

def partition_runs(bin_, a, out):
    scene = os.path.join(HERE, "partition.toml")
    d = a.partition_duration
    times = [d / 4, d / 2, d]  # s of shaking: the curve's times
    jobs = []
    for seed in range(1, a.partition_replicas + 1):
        o = os.path.join(out, "partition", f"seed-{seed}")
        jobs.append((seed, o))

    def one(job):
        seed, o = job
        if a.reuse and os.path.exists(os.path.join(o, "summary.json")):
            return
        os.makedirs(o, exist_ok=True)
        cmd = [bin_, "run", scene, "-o", o, "--overwrite", "--no-plot", "--progress", "none",
               "--set", f"pour.seed={seed}", "--set", f"run.duration={d}",
               "--set", "output.partition_times=[" + ", ".join(f"{t:.10g}" for t in times) + "]"]
        run(cmd, o + ".log")

    return jobs, one, times


def partition_table(jobs, times):
    """Per partition time and class: the passed fraction over the seeds (mean, Student-t 95 % interval),
    the class's rate constant, and per seed the cut size d50 and imperfection of summary.json."""
    per = {}  # (time index, class) -> [passed fraction per seed]
    ks = {}  # class -> [k per seed]
    x_of = {}
    reps = []
    cuts = []
    for seed, d in jobs:
        rows = read_rows(os.path.join(d, "partition.csv"))
        tvals = sorted({float(r["time [s]"]) for r in rows})
        if len(tvals) != len(times):
            die(f"{d}/partition.csv: {len(tvals)} times, expected {len(times)} ({times} s)")
        for r in rows:
            ti = tvals.index(float(r["time [s]"]))
            c = int(r["class [1]"])
            x = float(r["d_over_S2 [1]"])
            f = float(r["passed_fraction [1]"])
            if not math.isfinite(f):
                die(f"{d}/partition.csv: class {c} (d/S2 = {x:.3g}) has no passed fraction (an empty class: "
                    f"raise pour.count)")
            per.setdefault((ti, c), []).append(f)
            x_of[c] = x
            k = float(r["rate_constant [1/s]"])
            if ti == len(times) - 1:
                ks.setdefault(c, []).append(k)
            reps.append([seed, float(r["time [s]"]), c, x, f, k])
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        cuts.append((seed, s.get("cut_size_d50"), s.get("imperfection"), s.get("d50_over_S2")))
    table = []
    for (ti, c), fs in sorted(per.items()):
        table.append({"ti": ti, "t": times[ti], "class": c, "x": x_of[c], "s": ns.summary(fs)})
    return table, ks, x_of, reps, cuts


def partition_plot(path, table, times, R, length):
    plt = plt_or_none()
    fig, ax = plt.subplots(figsize=(6.4, 4.3))
    for ti, (t, m) in enumerate(zip(times, ("o", "s", "^"))):
        rows = [r for r in table if r["ti"] == ti]
        x = [r["x"] + (ti - 1) * 0.008 for r in rows]
        y = [r["s"]["mean"] for r in rows]
        err = [[r["s"]["mean"] - max(0.0, r["s"]["lo"]) for r in rows], [r["s"]["hi"] - r["s"]["mean"] for r in rows]]
        ax.errorbar(x, y, yerr=err, fmt=m + "-", capsize=3, label=f"after {t:g} s of shaking")
    ax.axvline(1.0, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("d/S2 [1]")
    ax.set_ylabel("fraction of the class's mass passed, T [1]")
    ax.set_ylim(bottom=0.0)
    ax.set_title(f"partition curve, 8 classes, equal mass fractions, S2 = {S2 * 1e3:.1f} mm\n"
                 f"R = {R} pour seeds, {length:g} s of shaking; mean and Student-t 95 % interval", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------------
# 4. The inclined screen.

def inclined_sweep_file(out, seeds):
    """scenes/sweeps/inclined.toml with its feed.seed axis widened to 1..seeds (the scene path made
    absolute); refuses if the sweep file no longer has that axis."""
    src = os.path.join(ROOT, "scenes", "sweeps", "inclined.toml")
    with open(src) as f:
        text = f.read()
    text, n = re.subn(r'scene = "\.\./inclined-screen\.toml"',
                      f'scene = "{os.path.join(ROOT, "scenes", "inclined-screen.toml")}"', text)
    text, m = re.subn(r'(key = "feed\.seed"\nname = "seed"\nvalues = )\[[^\]]*\]',
                      lambda g: g.group(1) + "[" + ", ".join(str(k) for k in range(1, seeds + 1)) + "]", text)
    if n != 1 or m != 1:
        die(f"{src}: expected one scene line and one feed.seed axis (found {n}, {m}); update inclined_sweep_file()")
    path = os.path.join(out, "inclined-seeds.toml")
    with open(path, "w") as f:
        f.write(text)
    return path


def inclined_plot(path, rows, length, window):
    plt = plt_or_none()
    fig, ax = plt.subplots(figsize=(6.4, 4.3))
    amps = sorted({r["velocity_amplitude [toml]"] for r in rows})
    for i, (amp, m) in enumerate(zip(amps, ("o", "s", "^", "v"))):
        rs = sorted((r for r in rows if r["velocity_amplitude [toml]"] == amp), key=lambda r: float(r["inclination [deg]"]))
        x = [float(r["inclination [deg]"]) + (i - 0.5) * 0.4 for r in rs]
        y = [float(r["E_under_mean [1]"]) for r in rs]
        err = [[yy - float(r["E_under_lo95 [1]"]) for yy, r in zip(y, rs)],
               [float(r["E_under_hi95 [1]"]) - yy for yy, r in zip(y, rs)]]
        v = [float(q) for q in amp.strip("[]").split(",")]
        ax.errorbar(x, y, yerr=err, fmt=m + "-", capsize=3,
                    label=f"velocity amplitude along {v[0]:g}, normal {v[1]:g} m/s")
    R = int(rows[0]["replicas [1]"])
    ax.set_xlabel("deck inclination θ [deg]")
    ax.set_ylabel("undersize efficiency E_u [1]")
    ax.set_title(f"inclined, fed screen (scenes/inclined-screen.toml): E_u against inclination\n"
                 f"R = {R} feed seeds, {length:g} s runs, window [{window:g} s, {length:g} s]; "
                 f"mean and Student-t 95 % interval", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------------

def demote(md, drop_title=True):
    """run_study.py's report as a section of this one: its title and provenance lines dropped (this
    report states them once), its headings one level down, its figure links made relative to results/."""
    lines = md.split("\n")
    out = []
    for i, ln in enumerate(lines):
        if drop_title and i == 0 and ln.startswith("# "):
            continue
        if ln.startswith("Generated by `verification/screens/run_study.py`") or ln.startswith("- Command:") \
                or ln.startswith("- Build:"):
            continue
        if ln.startswith("#"):
            ln = "#" + ln
        out.append(ln)
    return "\n".join(out).strip("\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", required=True, help="the build folder (BUILD/sievedem, BUILD/verification/mesh_passage/…)")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--report")
    ap.add_argument("--reduced", action="store_true", help="short runs, few replicas: the machinery only")
    ap.add_argument("-j", "--jobs", type=int, default=2)
    ap.add_argument("--reuse", action="store_true", help="keep finished runs (resume); builds still checked")
    ap.add_argument("--near-replicas", type=int)
    ap.add_argument("--partition-replicas", type=int)
    ap.add_argument("--partition-duration", type=float, help="s of shaking")
    ap.add_argument("--inclined-seeds", type=int)
    a = ap.parse_args()
    full = not a.reduced
    a.near_replicas = a.near_replicas or (8 if full else 2)
    a.partition_replicas = a.partition_replicas or (4 if full else 2)
    a.partition_duration = a.partition_duration or (1.0 if full else 0.1)
    a.inclined_seeds = a.inclined_seeds or (8 if full else 2)
    for name, v, lo, hi in (("--near-replicas", a.near_replicas, 2, 100), ("--partition-replicas", a.partition_replicas, 2, 100),
                            ("--inclined-seeds", a.inclined_seeds, 2, 100), ("-j", a.jobs, 1, 64)):
        if not (lo <= v <= hi):
            die(f"{name} {v}: allowed {lo} … {hi} (an interval needs 2 replicas)")
    if not (0.0 < a.partition_duration <= 100.0):
        die(f"--partition-duration {a.partition_duration}: allowed (0, 100] s")
    build = os.path.abspath(a.build)
    bin_ = os.path.join(build, "sievedem")
    mp_bin = os.path.join(build, "verification", "mesh_passage", "verify_mesh_passage")
    for b in (bin_, mp_bin):
        if not os.access(b, os.X_OK):
            die(f"--build {a.build}: {b} is not an executable (build the project there first)")
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    report = os.path.abspath(a.report) if a.report else os.path.join(out, "REPORT.md")
    rel = "results"  # the figures and CSVs beside the report, wherever it lies
    t0 = time.monotonic()

    # 3. runs on its own (one core) while the others share the rest.
    mp_out = os.path.join(out, "mesh_passage")
    os.makedirs(mp_out, exist_ok=True)
    mp_log = open(os.path.join(out, "mesh_passage.log"), "w")
    mp = None
    if not (a.reuse and os.path.exists(os.path.join(mp_out, "mesh_passage.csv"))):
        mp = subprocess.Popen([mp_bin, "--out", mp_out] + (["--full"] if full else []), stdout=mp_log,
                              stderr=subprocess.STDOUT)
    jobs = a.jobs  # the drops take one core beside these (the OS shares)

    # 2. The near-mesh study (run_study.py writes its own tables, figure and section).
    near = os.path.join(out, "near_mesh")
    cmd = [sys.executable, os.path.join(HERE, "run_study.py"), "--sievedem", bin_, "-o", near, "-R", str(a.near_replicas),
           "-j", str(jobs), "--report", os.path.join(near, "REPORT.md")] + (["--full"] if full else []) + \
        (["--reuse"] if a.reuse else [])
    run(cmd, os.path.join(out, "near_mesh.log"))

    # 1. The partition curve.
    pjobs, one, ptimes = partition_runs(bin_, a, out)
    with cf.ThreadPoolExecutor(max_workers=jobs) as ex:
        list(ex.map(one, pjobs))

    # 4. The inclined screen.
    sweep_file = inclined_sweep_file(out, a.inclined_seeds)
    sweep_out = os.path.join(out, "inclined")
    sweep_cmd = [bin_, "sweep", sweep_file, "-o", sweep_out, "-j", str(jobs)]
    if not full:
        sweep_cmd += ["--set", "run.duration=0.4", "--set", "feed.window_start=0.2"]
    run(sweep_cmd, os.path.join(out, "inclined.log"))
    inc_csv = os.path.join(out, "inclined.csv")
    run([sys.executable, os.path.join(HERE, "inclined.py"), sweep_out, "--csv", inc_csv], os.path.join(out, "inclined_py.log"))

    if mp:
        rc = mp.wait()
        mp_log.close()
        if rc != 0:
            with open(os.path.join(out, "mesh_passage.log")) as f:
                die(f"{mp_bin} exited {rc} (a failed check: its table below):\n{f.read()[-3000:]}", 1)
    run([sys.executable, os.path.join(ROOT, "verification", "mesh_passage", "plot_mesh_passage.py"), mp_out],
        os.path.join(out, "mesh_passage_plot.log"))
    wall = time.monotonic() - t0

    # One build, one run length per part.
    near_runs = []
    for root, _, files in os.walk(os.path.join(near, "runs")):
        if "summary.json" in files:
            near_runs.append(os.path.join(root, "summary.json"))
    inc_runs = [os.path.join(sweep_out, "cases", c, "summary.json") for c in sorted(os.listdir(os.path.join(sweep_out, "cases")))]
    for p in inc_runs:
        if not os.path.isfile(p):
            die(f"{p}: missing (a case did not finish)", 1)
    build_desc, lengths = one_build({"near-mesh study": near_runs,
                                     "partition curve": [os.path.join(d, "summary.json") for _, d in pjobs],
                                     "inclined sweep": inc_runs})

    # Tables and figures.
    table, ks, x_of, reps, cuts = partition_table(pjobs, ptimes)
    write_csv(os.path.join(out, "partition_curve.csv"),
              ["time [s]", "class [1]", "d_over_S2 [1]", "replicas [1]", "run_length [s]", "passed_fraction_mean [1]",
               "passed_fraction_sd [1]", "passed_fraction_ci95_low [1]", "passed_fraction_ci95_high [1]"],
              [[r["t"], r["class"], r["x"], r["s"]["n"], lengths["partition curve"], r["s"]["mean"], r["s"]["sd"],
                r["s"]["lo"], r["s"]["hi"]] for r in table])
    write_csv(os.path.join(out, "partition_replicas.csv"),
              ["seed [1]", "time [s]", "class [1]", "d_over_S2 [1]", "passed_fraction [1]", "rate_constant [1/s]"], reps)
    partition_plot(os.path.join(out, "partition_curve.png"), table, ptimes, a.partition_replicas, lengths["partition curve"])
    inc_rows = read_rows(inc_csv)
    window = float(inc_rows[0]["window_start [s]"])
    inclined_plot(os.path.join(out, "inclined.png"), inc_rows, lengths["inclined sweep"], window)
    mp_rows = read_rows(os.path.join(mp_out, "mesh_passage.csv"))
    with open(os.path.join(near, "REPORT.md")) as f:
        near_md = f.read()

    # The report.
    now = datetime.datetime.now(datetime.timezone.utc)
    argv = [x for x in sys.argv[1:] if x != "--reuse"]
    cmdline = " ".join(["verification/screens/make_screens_report.py"] + argv)
    walltxt = (f"wall time {wall:.0f} s on {a.jobs} parallel jobs" if not a.reuse else
               f"with --reuse: finished runs of an earlier call kept ({wall:.0f} s in this call)")
    fig = (lambda n: os.path.join(rel, n))
    L = ["# Screens: partition curve, near-mesh kinetics, passage probability, inclined screen", "",
         "Generated by `verification/screens/make_screens_report.py` (do not edit by hand; issue 18 item 6).", ""]
    if not full:
        L += ["**Reduced run: short runs and few replicas exercise the machinery; no physical conclusion.**", ""]
    L += [f"- Command: `{cmdline}` (from the repository root, after building `{a.build}`).",
          f"- Build: {build_desc} (every sievedem run's summary.json; `verify_mesh_passage` from the same build "
          f"folder). Generated {now:%Y-%m-%d %H:%M} UTC; {walltxt}.",
          f"- Run lengths: partition curve {lengths['partition curve']:g} s of shaking × {a.partition_replicas} pour seeds; "
          f"near-mesh study {lengths['near-mesh study']:g} s × {a.near_replicas} pour seeds per feed; inclined sweep "
          f"{lengths['inclined sweep']:g} s × {a.inclined_seeds} feed seeds per cell; passage probability "
          f"{mp_rows[0]['drops [1]']} single-sphere drops per point.", "",
          "## 1. Partition curve", "",
          f"`verification/screens/partition.toml`: 200 acrylic spheres in eight classes d/S2 = 0.5, 0.6, …, 1.2 "
          f"(S2 = {S2 * 1e3:.1f} mm), equal mass fractions, on the thesis's closed 4 × 4 mesh with Case 3's motion. "
          f"T = the class's mass passed over its mass at the start of shaking (partition.csv), at "
          f"{', '.join(f'{t:g}' for t in ptimes)} s of shaking; mean over R = {a.partition_replicas} pour seeds with "
          f"its Student-t 95 % interval (the interval's lower end drawn at 0 where it falls below). The classes "
          f"above d/S2 = 1 cannot pass a rigid mesh (S2 is the largest sphere that fits between the four bumps "
          f"of an aperture): T must be 0 there. The class at d = S2 touches the four bumps at once when centred "
          f"in an aperture and passes with no overlap at all, so it may pass (slowly: few positions let it).", "",
          f"![partition curve]({fig('partition_curve.png')})",
          f"(R = {a.partition_replicas} pour seeds, {lengths['partition curve']:g} s of shaking; "
          f"`partition_curve.csv`, `partition_replicas.csv`.)", "",
          "| d/S2 | " + " | ".join(f"T at {t:g} s (95 % CI)" for t in ptimes) + " | k [1/s], mean (95 % CI) |",
          "|---|" + "---|" * len(ptimes) + "---|"]
    defects = []
    for c in sorted(x_of):
        cells = []
        for ti in range(len(ptimes)):
            s = next(r["s"] for r in table if r["ti"] == ti and r["class"] == c)
            cells.append(f"{s['mean']:.3f} [{s['lo']:.3f}, {s['hi']:.3f}]")
            if x_of[c] > 1.0 + 1e-6 and s["mean"] > 0:  # d = S2 itself passes with zero overlap
                defects.append(f"d/S2 = {x_of[c]:.2f} passed (T = {s['mean']:.3g} at {ptimes[ti]:g} s)")
        kfin = [k for k in ks[c] if math.isfinite(k)]
        kt = f"{ns.summary(kfin)['mean']:.3g} [{ns.summary(kfin)['lo']:.3g}, {ns.summary(kfin)['hi']:.3g}]" \
            if len(kfin) >= 2 else "—"
        L.append(f"| {x_of[c]:.2f} | " + " | ".join(cells) + f" | {kt} |")
    d50 = [c[3] for c in cuts if c[3] is not None]
    imp = [c[2] for c in cuts if c[2] is not None]
    L += ["", f"Cut size d50/S2 at the end (summary.json, T = 1/2 linear between class means): "
          + (f"{', '.join(f'{v:.3f}' for v in d50)} ({len(d50)} of {len(cuts)} seeds)" if d50 else
             f"not reached in any of the {len(cuts)} seeds (no class passed half its mass)")
          + "; imperfection (d75 − d25)/(2 d50): "
          + (f"{', '.join(f'{v:.3f}' for v in imp)}" if imp else "undefined without d50") + ".",
          "", ("Defect: " + "; ".join(defects)) if defects else
          "No class above d/S2 = 1 passed in any seed, as the geometry requires.", ""]

    L += ["## 2. Rate constant against d/S2 (the near-mesh study, run_study.py)", "",
          f"`run_study.py{' --full' if full else ''} -R {a.near_replicas}` (README.md here), merged: {lengths['near-mesh study']:g} s of "
          f"shaking, R = {a.near_replicas} pour seeds per feed; its figure at the end of this section.", "",
          demote(near_md).replace("](near_mesh.png)", "](" + fig("near_mesh.png") + ")")
          .replace("in the folder of the report", "in the folder results"), ""]

    L += ["## 3. Geometric passage probability and its Monte Carlo check", "",
          "verification/mesh_passage (README.md there): the probability that one sphere falling vertically at a "
          "uniformly random position onto the still bump mesh passes without touching a bump, derived (union of "
          "discs of radius (d + db)/2 about the bump centres), checked by 10⁶ geometric Monte Carlo points and by "
          f"{mp_rows[0]['drops [1]']} DEM drops per point (each run until the sphere is below the bump plane or "
          "touches), with the 99.9 % Wilson interval; Gaudin's (1 − d/a)² for a square aperture a = S2 beside it "
          "(a different hole: it agrees only as d → S2, where P → (S2/S)²(1 − d/S2)²). verify_mesh_passage exits 1 "
          "when a point fails; it passed.", "",
          f"![passage probability]({fig('mesh_passage.png')})",
          f"({mp_rows[0]['drops [1]']} drops per point, {len(mp_rows)} points; `mesh_passage.csv`.)", "",
          "| lattice | d/S2 | P derived | P geometric MC | P DEM | 99.9 % interval | Gaudin (1 − d/S2)² |",
          "|---|---|---|---|---|---|---|"]
    for r in mp_rows:
        L.append(f"| {r['lattice [text]']} | {float(r['d_over_S2 [1]']):.3f} | {float(r['p_theory [1]']):.4f} | "
                 f"{float(r['p_geometric_mc [1]']):.4f} | {float(r['p_dem [1]']):.4f} | {float(r['ci999_low [1]']):.4f} – "
                 f"{float(r['ci999_high [1]']):.4f} | {float(r['p_gaudin [1]']):.4f} |")

    L += ["", "## 4. Screening efficiency against inclination", "",
          "`scenes/sweeps/inclined.toml` (README.md here) with its feed.seed axis widened to "
          f"1 … {a.inclined_seeds} (`inclined-seeds.toml` in the output folder), summarised by `inclined.py`: "
          f"E_u = undersize mass passed / undersize mass fed over the window [{window:g} s, "
          f"{lengths['inclined sweep']:g} s]; out/fed = (passed + discharged) / fed over the window (1 at steady "
          "state).", "",
          f"![efficiency against inclination]({fig('inclined.png')})",
          f"(R = {a.inclined_seeds} feed seeds per cell, {lengths['inclined sweep']:g} s runs; `inclined.csv`.)", "",
          "| θ [deg] | amplitudes (along, normal) [m/s] | R | out/fed (95 % CI) | E_u (95 % CI) | E oversize (mean) |",
          "|---|---|---|---|---|---|"]
    for r in sorted(inc_rows, key=lambda r: (float(r["inclination [deg]"]), r["velocity_amplitude [toml]"])):
        v = [float(q) for q in r["velocity_amplitude [toml]"].strip("[]").split(",")]
        ov = r.get("E_class_2_mean [1]", "nan")
        L.append(f"| {float(r['inclination [deg]']):g} | ({v[0]:g}, {v[1]:g}) | {r['replicas [1]']} | "
                 f"{float(r['out_over_fed_mean [1]']):.3f} [{float(r['out_over_fed_lo95 [1]']):.3f}, "
                 f"{float(r['out_over_fed_hi95 [1]']):.3f}] | {float(r['E_under_mean [1]']):.3f} "
                 f"[{float(r['E_under_lo95 [1]']):.3f}, {float(r['E_under_hi95 [1]']):.3f}] | {float(ov):.3g} |")
    L.append("")
    with open(report, "w") as f:
        f.write("\n".join(L))
    if True:
        dst = os.path.join(os.path.dirname(report), rel)
        os.makedirs(dst, exist_ok=True)
        for src in (os.path.join(out, "partition_curve.csv"), os.path.join(out, "partition_replicas.csv"),
                    os.path.join(out, "partition_curve.png"), os.path.join(near, "near_mesh.csv"),
                    os.path.join(near, "near_mesh_tests.csv"), os.path.join(near, "near_mesh_replicas.csv"),
                    os.path.join(near, "near_mesh.png"), os.path.join(mp_out, "mesh_passage.csv"),
                    os.path.join(mp_out, "mesh_passage.png"), inc_csv, os.path.join(out, "inclined.png")):
            shutil.copy(src, os.path.join(dst, os.path.basename(src)))
    print(f"make_screens_report.py: wrote {report} ({wall:.0f} s)")
    if defects:
        die("DEFECT: " + "; ".join(defects), 1)


if __name__ == "__main__":
    main()
