#!/usr/bin/env python3
"""The sieving rate of the thesis's default case, sievedem against LAMMPS (issue 16).

The case: scenes/thesis-sieve.toml (611 spheres, d = 0.01 m, on the 4 x 4 rectangular mesh of pitch
0.01 m; shaken at S2 = 0.0108 m, bumps of diameter sqrt(2) S - S2 = 0.003342 m; motion alpha = 0.5,
Vn2 = 3, Gamma = 30: purely normal, v_y = 0.3836 cos(2 pi 122.1 t) m/s) with the peer codes' law,
hooke/history, and the material exactly as bench/thesis-bed-hooke.toml gives it (= LAMMPS `pair
gran/hooke/history 1.55e5 NULL 1489.03 NULL 0.8 1`), dt = 5.375e-6 s, skin 0.001 m.

Replicas: R independent packings (default 8), poured by sievedem (`sievedem sweep` with `replicas`:
pour.seed = 1 ... R, the scene's [pour] of scenes/thesis-sieve.toml, aperture 0.009 m: the closed
mesh), with the hooke law. Each packing is then shaken for --duration (1.0 s) on the open mesh
(S2 = 0.0108 m) by BOTH codes from the same positions and velocities:

  sievedem  the sweep's case (`sievedem run` of the scene, run.packing = the replica's pour), output
            every 0.01 s; the series' mass_holdup_remaining m_t(t) = sum V_i/(A sigma) over the
            spheres that have not passed, a sphere passing (and being removed) once its centre is
            below floor_y + u_y(t) - d (src/run/simulation.cpp, remove_passed: floor_y = 0, the
            bumps' centre plane, u_y = (vamp/w) sin wt their displacement), checked after every step;
  LAMMPS    bench/vs-lammps's data file and input (write_bed, lammps_input, motion: imported, via
            vibrated_bed.py's lammps_bed, which adds the bumps' initial velocity vamp in the data
            file and, by default, drives the bumps at sievedem's velocity convention v = vamp
            cos w(t - dt/2), with which the two codes are the same dynamics to round-off; --wiggle:
            `fix move wiggle` as is, v at the step's end, a 0.2 % difference in the bump velocity),
            the bumps' diameter for S2 = 0.0108 m, and (this script's additions) the same passage
            criterion: a region y < -d that moves with the bumps (`move NULL v_yfl NULL`, the floor's
            u_y(t) = A sin wt) and `fix evaporate` deleting every sphere in it every --evaporate-steps
            (10) steps (LAMMPS's pre_exchange at step n sees the positions of step n at t = n dt,
            sievedem removes after the step to t = n dt: the same test); the hold-up is counted from
            a dump of the spheres at the steps of sievedem's outputs (round(k 0.01/dt), checked
            against sievedem's series times) by the same criterion applied to the dumped positions,
            a sphere once past it (or deleted) never counted again: m_t = N_remaining pi d^2/(6 A),
            A = 0.04^2 m^2. Why not delete every step: `fix evaporate 1` forces a neighbour rebuild
            every step (3.4 x the run's cost). In the 10 steps (54 us) before its deletion a passed
            sphere cannot touch the mesh (its top is d/2 below the floor, the bumps reach db2/2 =
            1.7 mm below it) and moves away from the bed; a sphere seen past the criterion in one
            dump and above it in a later one ("returns") is counted as passed and reported.

q [1/s]: ONE function (flow_fit, a transcription of src/study/flow_fit.cpp linear_region_rate) for
both codes' hold-up series: -slope of the least-squares line of m_t(t) from t = 0 to the first sample
with m_t <= m_t(0)/2 (both included), or over the whole run when it never halves (1 s of this case
passes ~20 %). Checked against the C++ fit itself: the sweep's index.csv flow_rate (the same fit in
C++ on the same series.csv) must equal the Python q on sievedem's series to 1e-12 relative (the two
sum in the same order; the CSV's 17 digits round-trip), else exit 2.

Test (two-sided, family-wise false-alarm rate --alpha = 5 %, Bonferroni: alpha/2 for each of the two
tests, so that "same physics" fails with probability <= alpha):
  Welch    t = (mean_s - mean_l)/sqrt(sd_s^2/R + sd_l^2/R), Welch-Satterthwaite dof; the replicas are
           independent pours, so their spread is the whole error of each code's mean;
  paired   d_r = q_s,r - q_l,r per packing, t = mean(d)/(sd(d)/sqrt(R)), R - 1 dof: the packing's own
           part of the spread (how many spheres sit in the apertures when the mesh opens) cancels;
PASS (exit 0) when neither is significant; exit 1 when one is; exit 2 on bad input or a failed
self-check. A seed whose sievedem pour or run fails (a pour can, see run()) is left out, loudly (the
output, summary.txt), and the test runs on the other replicas (at least 3). Printed and in summary.txt: each code's mean, sd, se of q, both tests' p, the 95 %
intervals of the difference, and the resolution: the smallest true difference each test would
detect with 80 % power at its level, (t_{1 - a/2, nu} + t_{0.8, nu}) se (the usual t approximation
to the noncentral t power).

  /usr/bin/python3 verification/peers/sieving_rate.py --sievedem PATH --out DIR [--replicas R]
      [--first-seed S] [--duration S] [--alpha A] [--wiggle] [--evaporate-steps N] [--keep]

Writes DIR/sieving_rate.csv (a row per replica and code: replica [1], seed [1], code [text],
q [1/s], t_half [s] (nan when the hold-up never halves), holdup_start [1], holdup_end [1],
passed [1], fit_t1 [s], fit_samples [1], wall [s]) and DIR/summary.txt; the runs go to DIR/runs
(deleted unless --keep). Runs one simulation process at a time, each on one thread.
"""
import argparse
import csv
import importlib.util
import math
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
HOOKE_SCENE = os.path.join(ROOT, "bench", "thesis-bed-hooke.toml")
THESIS_SCENE = os.path.join(ROOT, "scenes", "thesis-sieve.toml")
LMP = "/usr/bin/lmp"
DIAMETER = 0.01      # m, the spheres' (scenes/thesis-sieve.toml [pour])
PITCH = 0.01         # m
APERTURE = 0.0108    # m, S2 while shaking
POUR_APERTURE = 0.009  # m, S2 while pouring (the closed mesh)
AREA = 0.04 * 0.04   # m^2, the 4 x 4 cell
INTERVAL = 0.01      # s between hold-up samples (sievedem's output.interval)
NO_DROP = 1e-12      # flow_fit.cpp's kNoDrop: a drop below this is rounding (m_t scale; a sphere is 0.033)


# ---------------------------------------------------------------- the one fit, both codes

def lsq_slope(t, y, first, last):
    """core/least_squares.hpp: slope of the least-squares line through points first..last (inclusive),
    centred sums, in the same order as the C++ (so that the two agree to the last bits)."""
    n = float(last - first + 1)
    tm = ym = 0.0
    for j in range(first, last + 1):
        tm += t[j]
        ym += y[j]
    tm /= n
    ym /= n
    sty = stt = 0.0
    for j in range(first, last + 1):
        sty += (t[j] - tm) * (y[j] - ym)
        stt += (t[j] - tm) * (t[j] - tm)
    return sty / stt if stt != 0 else float("nan")


def flow_fit(t, m):
    """src/study/flow_fit.cpp linear_region_rate: -> (q [1/s], t1 [s], samples). The least-squares slope
    of m(t) from the first sample to the first one with m <= m(0)/2 (both included, at least two
    samples), or over the whole series; q = -slope; exactly 0 when m never falls by more than NO_DROP;
    NaN with fewer than 2 samples."""
    n = min(len(t), len(m))
    if n < 2:
        return float("nan"), float("nan"), 0
    dropped = m[0] - m[n - 1] > NO_DROP
    last = n - 1
    for i in range(n):
        if m[i] <= 0.5 * m[0]:
            last = max(i, 1)
            break
    q = -lsq_slope(t, m, 0, last) if dropped else 0.0
    return q, t[last], last + 1


def time_to_fraction(t, m, fraction):
    """flow_fit.cpp time_to_fraction: the first time m(t) <= fraction m(0), linear between samples; NaN if never."""
    if not m:
        return float("nan")
    target = fraction * m[0]
    if m[0] <= target:
        return t[0]
    for i in range(1, min(len(t), len(m))):
        if m[i] <= target:
            a, b = m[i - 1], m[i]
            return t[i] if a == b else t[i - 1] + (t[i] - t[i - 1]) * (a - target) / (a - b)
    return float("nan")


# ---------------------------------------------------------------- statistics

def t_quantile(p, nu):
    from scipy import stats
    return float(stats.t.ppf(p, nu))


def t_sf2(t, nu):
    """Two-sided p of Student's t."""
    from scipy import stats
    return float(2.0 * stats.t.sf(abs(t), nu))


def mean_sd_se(x):
    n = len(x)
    m = sum(x) / n
    sd = math.sqrt(sum((v - m) ** 2 for v in x) / (n - 1)) if n > 1 else float("nan")
    return m, sd, sd / math.sqrt(n)


def welch_test(a, b, level=0.05, power=0.8, ci=0.95):
    """Welch's two-sample t of mean(a) - mean(b): dict diff, se, t, nu, p, ci_lo, ci_hi (the `ci` interval),
    significant (p < level), resolution (the true difference found with probability `power` at `level`:
    (t_{1-level/2} + t_{power}) se)."""
    ma, sa, ea = mean_sd_se(a)
    mb, sb, eb = mean_sd_se(b)
    se = math.sqrt(ea * ea + eb * eb)
    diff = ma - mb
    if se == 0:
        t, nu, p = (0.0 if diff == 0 else math.copysign(float("inf"), diff)), float("inf"), (1.0 if diff == 0 else 0.0)
    else:
        t = diff / se
        nu = (ea ** 2 + eb ** 2) ** 2 / (ea ** 4 / (len(a) - 1) + eb ** 4 / (len(b) - 1))
        p = t_sf2(t, nu)
    h = t_quantile(0.5 + 0.5 * ci, nu) * se if se > 0 else 0.0
    res = (t_quantile(1 - 0.5 * level, nu) + t_quantile(power, nu)) * se if se > 0 else 0.0
    return {"diff": diff, "se": se, "t": t, "nu": nu, "p": p, "ci_lo": diff - h, "ci_hi": diff + h,
            "significant": p < level, "resolution": res}


def paired_test(a, b, level=0.05, power=0.8, ci=0.95):
    """Paired t of d = a - b (same packing): the same dict, nu = R - 1. A |d| below 1e-9 |a| is round-off
    (two codes that are the same dynamics to round-off for a short run) and counts as 0, so that
    round-off does not make a t of its own."""
    d = [0.0 if abs(x - y) < 1e-9 * abs(x) else x - y for x, y in zip(a, b)]
    m, sd, se = mean_sd_se(d)
    nu = len(d) - 1
    if se == 0:
        t, p = (0.0 if m == 0 else math.copysign(float("inf"), m)), (1.0 if m == 0 else 0.0)
    else:
        t = m / se
        p = t_sf2(t, nu)
    h = t_quantile(0.5 + 0.5 * ci, nu) * se
    res = (t_quantile(1 - 0.5 * level, nu) + t_quantile(power, nu)) * se
    return {"diff": m, "sd": sd, "se": se, "t": t, "nu": nu, "p": p, "ci_lo": m - h, "ci_hi": m + h,
            "significant": p < level, "resolution": res, "d": d}


# ---------------------------------------------------------------- the scene and the runs

class BadInput(Exception):
    pass


def load_module(name, path):
    from importlib.machinery import SourceFileLoader
    loader = SourceFileLoader(name, path)
    spec = importlib.util.spec_from_loader(name, loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


def pour_table():
    """scenes/thesis-sieve.toml's [pour] table, as text (checked: 611 spheres of 0.01 m at aperture 0.009 m)."""
    with open(THESIS_SCENE) as f:
        text = f.read()
    m = re.search(r"^\[pour\]\n(.*?)(?=^\[)", text, re.M | re.S)
    if not m:
        raise BadInput(f"no [pour] table in {THESIS_SCENE}")
    body = m.group(1)
    get = lambda k: re.search(rf"^{k}\s*=\s*([^#\n]+)", body, re.M).group(1).strip()
    if int(get("count")) != 611 or float(get("diameter")) != DIAMETER or float(get("aperture")) != POUR_APERTURE:
        raise BadInput(f"{THESIS_SCENE} [pour] is not the case this script checks (611 spheres, d 0.01 m, "
                       f"aperture 0.009 m)")
    return "[pour]\n" + body


def write_scene(folder, duration):
    """bench/thesis-bed-hooke.toml with the thesis scene's [pour], the open mesh (S2 = 0.0108 m), no fixed
    procedure (pour when poured, shake from run.packing when run) and output every 0.01 s."""
    with open(HOOKE_SCENE) as f:
        text = f.read()
    subs = [(r"^aperture = 0\.009\b.*$", f"aperture = {APERTURE!r}"),
            (r"^procedure = \"shake\"\n", ""),
            (r"^packing = .*$", f"packing = {os.path.join(ROOT, 'scenes', 'thesis-sieve-packing.csv')!r}".replace("'", '"')),
            (r"^duration = .*$", f"duration = {duration!r}")]
    for pat, rep in subs:
        text, k = re.subn(pat, rep, text, flags=re.M)
        if k != 1:
            raise BadInput(f"{HOOKE_SCENE}: expected one line matching {pat!r}, found {k}")
    if "[output]" in text or "[pour]" in text:
        raise BadInput(f"{HOOKE_SCENE} has its own [output] or [pour]: this script would shadow it")
    text += "\n" + pour_table() + f"\n[output]\ninterval = {INTERVAL!r}\ncheckpoint_interval = 0.0\nsnapshot_interval = 0.0\n"
    path = os.path.join(folder, "sieving-hooke.toml")
    with open(path, "w") as f:
        f.write(text)
    return path


def run_logged(cmd, log, cwd=None):
    t0 = time.time()
    with open(log, "w") as f:
        r = subprocess.run(cmd, cwd=cwd, stdout=f, stderr=subprocess.STDOUT, text=True,
                           env=dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="passive"))
    wall = time.time() - t0
    if r.returncode != 0:
        with open(log) as f:
            raise BadInput(f"failed ({r.returncode}): {' '.join(cmd)}\n{f.read()[-3000:]}")
    return wall


def read_series(path):
    """sievedem's series.csv -> (time [s], mass_holdup_remaining [1], particles_remaining [1])."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    it, im, ip = (head.index(c) for c in ("time [s]", "mass_holdup_remaining [1]", "particles_remaining [1]"))
    body = [r for r in rows[1:] if r]
    return [float(r[it]) for r in body], [float(r[im]) for r in body], [float(r[ip]) for r in body]


def read_index(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def lammps_case(vb, vs, rows, folder, steps, vamp, freq, dt, dump, midpoint, evaporate_steps=10):
    """The LAMMPS data file and input of one replica (vibrated_bed.lammps_bed: bench/vs-lammps's), with
    the passage criterion and the hold-up dump added."""
    csv_, inp, n = vb.lammps_bed(vs, rows, folder, steps, vamp, freq, dt, 1, dump, midpoint=midpoint)
    with open(inp) as f:
        text = f.read()
    amp = vamp / (2 * math.pi * freq)
    per = INTERVAL / dt  # steps per output interval (1860.47): outputs at round(k per), sievedem's steps
    add = (f"# sieving_rate.py: a sphere passes once its centre is a diameter below the floor y = A sin wt\n"
           f"variable yfl equal {amp!r}*sin(2*PI*{freq!r}*time)\n"
           f"region below block INF INF INF {-DIAMETER!r} INF INF move NULL v_yfl NULL units box\n"
           f"fix pass mobile evaporate {evaporate_steps} 1000000 below 16\n"
           f"variable nout equal round((round(step/{per!r})+1)*{per!r})\n"
           f"dump hold mobile custom 1 {dump} id y\n"
           f"dump_modify hold every v_nout first yes sort id format float %.17g\n")
    text, k = re.subn(r"^dump snap .*\n^dump_modify snap .*\n", add, text, flags=re.M)
    if k != 1:
        raise BadInput("vibrated_bed.lammps_bed's input has no `dump snap` + `dump_modify snap` to replace")
    with open(inp, "w") as f:
        f.write(text)
    return inp, n


def read_holdup_dump(path, dt, amp, omega, n0):
    """LAMMPS dump of the spheres (ids 1..n0) -> (times [s], remaining counts, returns): a sphere is
    passed once its centre is below the floor's A sin wt - d in a dump, or once it is missing (deleted
    by the evaporation, whose region is that criterion); a passed sphere is never counted again
    (returns: how often one was seen above the criterion again)."""
    times, counts = [], []
    passed = set()
    returns = 0
    everyone = set(range(1, n0 + 1))
    with open(path) as f:
        while True:
            line = f.readline()
            if not line:
                break
            if not line.startswith("ITEM: TIMESTEP"):
                continue
            step = int(f.readline())
            f.readline()
            n = int(f.readline())
            for _ in range(4):
                f.readline()
            cols = f.readline().split()[2:]
            iid, iy = cols.index("id"), cols.index("y")
            present = {}
            for _ in range(n):
                p = f.readline().split()
                present[int(p[iid])] = float(p[iy])
            if times and step * dt <= times[-1]:
                continue  # a repeated step (dump_modify first yes at a step that is also an output)
            t = step * dt
            crit = amp * math.sin(omega * t) - DIAMETER
            if not set(present) <= everyone:
                raise BadInput(f"{path}: step {step}: ids outside 1..{n0}")
            passed |= everyone - set(present)
            remaining = 0
            for i, y in present.items():
                if y < crit:
                    passed.add(i)
                elif i in passed:
                    returns += 1
                else:
                    remaining += 1
            times.append(t)
            counts.append(remaining)
    return times, counts, returns


# ---------------------------------------------------------------- main

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sievedem", required=True, help="the sievedem binary")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--replicas", type=int, default=8, help="packings (pour seeds 1..R), default 8")
    ap.add_argument("--first-seed", type=int, default=1, help="the first pour seed (default 1)")
    ap.add_argument("--duration", type=float, default=1.0, help="s of shaking per replica and code (default 1.0)")
    ap.add_argument("--alpha", type=float, default=0.05, help="family-wise two-sided level of the two tests (0.05)")
    ap.add_argument("--wiggle", action="store_true", help="LAMMPS bumps by `fix move wiggle` (v at the step's end) "
                    "instead of sievedem's midpoint velocity convention")
    ap.add_argument("--evaporate-steps", type=int, default=10, help="LAMMPS deletes passed spheres every N steps (10)")
    ap.add_argument("--keep", action="store_true", help="keep DIR/runs")
    a = ap.parse_args(argv)
    try:
        return run(a)
    except BadInput as e:
        print(f"sieving rate: bad input: {e}", file=sys.stderr)
        return 2


def run(a):
    R = a.replicas
    if R < 3:
        raise BadInput("--replicas must be at least 3 (a spread and a paired sd need them)")
    if not (a.duration > 0) or not (0 < a.alpha < 1) or a.evaporate_steps < 1:
        raise BadInput("--duration must be > 0, 0 < --alpha < 1, --evaporate-steps >= 1")
    sievedem = os.path.abspath(a.sievedem)
    if not os.access(sievedem, os.X_OK):
        raise BadInput(f"{sievedem}: not an executable")
    if not os.access(LMP, os.X_OK):
        if subprocess.run([os.path.join(HERE, "ensure-lammps.sh")], stdout=subprocess.DEVNULL).returncode != 0 \
                or not os.access(LMP, os.X_OK):
            raise BadInput(f"no LAMMPS at {LMP} (ensure-lammps.sh failed)")
    out = os.path.abspath(a.out)
    runs = os.path.join(out, "runs")
    shutil.rmtree(runs, ignore_errors=True)
    os.makedirs(runs)
    t_start = time.time()

    vb = load_module("vibrated_bed", os.path.join(HERE, "vibrated_bed.py"))
    vs = vb.load_vs_lammps()
    shim = os.path.join(runs, "bin")  # vs-lammps's motion() runs BUILD/sievedem info
    os.makedirs(shim)
    os.symlink(sievedem, os.path.join(shim, "sievedem"))
    vs.BUILD = shim
    vamp, freq = vs.motion()
    scene = write_scene(runs, a.duration)
    info = subprocess.run([sievedem, "info", scene], check=True, text=True, capture_output=True).stdout
    dt = float(re.search(r"time step: dt = ([-\d.e+]+) s", info).group(1))
    bump_info = float(re.search(r"bump diameter db2 = ([-\d.e+]+) m", info).group(1))
    bump_d = math.sqrt(2.0) * PITCH - APERTURE
    mo = re.search(r"sieve motion: vamp \[([-\d.e+]+), ([-\d.e+]+), ([-\d.e+]+)\] m/s, frequency \[([-\d.e+]+), "
                   r"([-\d.e+]+), ([-\d.e+]+)\] Hz", info)
    if abs(bump_info - bump_d) > 1e-8 or float(mo.group(2)) != vamp or float(mo.group(5)) != freq \
            or float(mo.group(1)) != 0 or float(mo.group(3)) != 0:
        raise BadInput(f"the scene's sieve is not the case: bump {bump_info} m (expected {bump_d}), motion {mo.group(0)}")
    if dt != 5.375e-6:
        raise BadInput(f"dt {dt} s, not 5.375e-6 s")
    vs.BUMP_D = bump_d  # write_bed's bumps: the open mesh's (vs-lammps's own constant is the closed one's)
    omega = 2 * math.pi * freq
    amp = vamp / omega
    steps = int(round(a.duration / dt))
    unit = math.pi * DIAMETER ** 2 / (6 * AREA)  # m_t of one sphere
    print(f"sieving rate: {scene}\n  hooke/history, dt {dt} s, S2 {APERTURE} m (bump d {bump_d:.6g} m), vamp "
          f"{vamp} m/s, f {freq} Hz (A = {amp:.4g} m, Gamma = {amp * omega ** 2 / 9.81:.3g}); {R} packings (pour "
          f"seeds {a.first_seed}..{a.first_seed + R - 1}, aperture {POUR_APERTURE} m), each shaken {a.duration} s ({steps} steps) by both codes; "
          f"LAMMPS bumps: {'fix move wiggle' if a.wiggle else 'sievedem midpoint velocity (fix move variable)'}",
          flush=True)

    # sievedem: the pours and the shakes, as one sweep (one process at a time, one thread each).
    sweep = os.path.join(runs, "sieving-sweep.toml")
    with open(sweep, "w") as f:
        f.write(f'scene = "{os.path.basename(scene)}"\nname = "peers-sieving"\nreplicas = {R}\nreplica_seed = {a.first_seed}\n')
    sw = os.path.join(runs, "sweep")
    # A pour could fail (sievedem 60cb94f, fixed in 07cd6b4: two random centres closer than 0.9 x the pour's smallest starting
    # diameter, 0.05 x d, overlap beyond the watchdog's limit at step 1; seeds 19, 25, 42 of 1..48 do): the
    # sweep then exits 1 with that case "not complete". Such a seed is left out, said so in the output
    # and summary.txt, and the test runs on the rest (the failure depends on the random initial
    # centres only, not on how the settled packing sieves); fewer than 3 left: exit 2.
    t0 = time.time()
    with open(os.path.join(runs, "sweep.log"), "w") as f:
        rc = subprocess.run([sievedem, "sweep", sweep, "-o", sw, "-j", "1", "--progress", "none"], stdout=f,
                            stderr=subprocess.STDOUT, text=True,
                            env=dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="passive")).returncode
    wall_sweep = time.time() - t0
    if not os.path.exists(os.path.join(sw, "index.csv")):
        raise BadInput(f"the sweep wrote no index (exit {rc}); see {runs}/sweep.log")
    index = {int(r["seed [toml]"]): r for r in read_index(os.path.join(sw, "index.csv"))}
    wanted = list(range(a.first_seed, a.first_seed + R))
    if sorted(index) != wanted:
        raise BadInput(f"the sweep's seeds are {sorted(index)}, not {wanted}")
    failed = [s for s in wanted if index[s]["status [text]"] != "complete"]
    seeds = [s for s in wanted if s not in failed]
    failure_note = ""
    if failed:
        why = []
        for s in failed:
            log = os.path.join(sw, "packings", f"seed-{s}.partial", "sweep.log")
            if not os.path.exists(log):
                log = os.path.join(sw, "cases", f"seed-{s}", "sweep.log")
            text = open(log).read() if os.path.exists(log) else ""
            m = re.search(r"^error: (.{0,160})", text, re.M)
            why.append(f"seed {s}: {m.group(1) if m else 'see ' + log}")
        failure_note = (f"left out, the sievedem pour or run failed (sweep exit {rc}): " + "; ".join(why))
        print("  NOTE: " + failure_note, flush=True)
    if rc != 0 and not failed:
        raise BadInput(f"the sweep exited {rc} with every case complete; see {runs}/sweep.log")
    if len(seeds) < 3:
        raise BadInput(f"only {len(seeds)} replicas completed")
    pour_wall = []
    for s in seeds:
        m = re.search(r"([\d.]+) s wall", open(os.path.join(sw, "packings", f"seed-{s}", "sweep.log")).read())
        pour_wall.append(float(m.group(1)) if m else float("nan"))
    print(f"  sievedem sweep (pours + shakes): {wall_sweep:.1f} s wall", flush=True)

    rows_out = []
    q = {"sievedem": [], "LAMMPS": []}
    wall = {"sievedem": [], "LAMMPS": []}
    max_fit_dev = 0.0
    returns = 0
    for k, s in enumerate(seeds):
        case = os.path.join(sw, "cases", f"seed-{s}")
        ts_, ms_, ps_ = read_series(os.path.join(case, "series.csv"))
        if len(ts_) < 2 or ps_[0] != 611:
            raise BadInput(f"{case}/series.csv: {len(ts_)} rows, {ps_[0] if ps_ else 0} spheres at the start")
        if abs(ms_[0] - 611 * unit) > 1e-12 * ms_[0]:
            raise BadInput(f"sievedem's m_t(0) {ms_[0]!r} is not 611 pi d^2/(6A) = {611 * unit!r}")
        qs, t1s, ns_ = flow_fit(ts_, ms_)
        q_cpp = float(index[s]["flow_rate [1/s]"])
        dev = abs(qs - q_cpp) / max(abs(q_cpp), 1e-300)
        max_fit_dev = max(max_fit_dev, dev)
        # Same formula, same summation order, the same 17-digit series: only the C++ compiler's
        # contractions (FMA) could part them, by a few ulps.
        if dev > 1e-12:
            raise BadInput(f"seed {s}: the Python fit {qs!r} is not the C++ fit {q_cpp!r} on sievedem's series")
        th_cpp, th_py = float(index[s]["t_half [s]"]), time_to_fraction(ts_, ms_, 0.5)
        if not (math.isnan(th_cpp) and math.isnan(th_py)) and not abs(th_cpp - th_py) <= 1e-12:
            raise BadInput(f"seed {s}: t_half {th_py!r} is not the C++'s {th_cpp!r}")
        ws = float(index[s]["wall_seconds [s]"])

        packing = os.path.join(sw, "packings", f"seed-{s}", "packing.csv")
        rows = vs.read_packing(packing)
        folder = os.path.join(runs, f"lammps-{s}")
        dump = os.path.join(folder, "holdup.dump")
        inp, n = lammps_case(vb, vs, rows, folder, steps, vamp, freq, dt, dump, not a.wiggle, a.evaporate_steps)
        if n != 611:
            raise BadInput(f"{packing}: {n} spheres")
        wl = run_logged([LMP, "-in", inp, "-log", "none", "-nocite"], os.path.join(folder, "lammps.log"), cwd=folder)
        tl, nl, back = read_holdup_dump(dump, dt, amp, omega, n)
        returns += back
        ml = [k * unit for k in nl]
        if len(tl) != len(ts_) or max(abs(x - y) for x, y in zip(tl, ts_)) > 0.01 * dt:
            raise BadInput(f"seed {s}: LAMMPS's hold-up times ({len(tl)}: {tl[:3]} ...) are not sievedem's "
                           f"({len(ts_)}: {ts_[:3]} ...)")
        if nl[0] != 611:
            raise BadInput(f"seed {s}: LAMMPS starts with {nl[0]} spheres")
        ql, t1l, nsl = flow_fit(tl, ml)
        for code, t_, m_, qq, t1, ns, w in (("sievedem", ts_, ms_, qs, t1s, ns_, ws),
                                            ("LAMMPS", tl, ml, ql, t1l, nsl, wl)):
            q[code].append(qq)
            wall[code].append(w)
            rows_out.append([k + 1, s, code, qq, time_to_fraction(t_, m_, 0.5), m_[0], m_[-1],
                             int(round((m_[0] - m_[-1]) / unit)), t1, ns, w])
        print(f"  seed {s}: q = {qs:.4f} (sievedem) / {ql:.4f} (LAMMPS) 1/s, passed {rows_out[-2][7]} / "
              f"{rows_out[-1][7]} of 611; wall: pour {pour_wall[k]:.1f} s, sievedem {ws:.1f} s, LAMMPS {wl:.1f} s",
              flush=True)

    level = a.alpha / 2  # Bonferroni over the two tests
    W = welch_test(q["sievedem"], q["LAMMPS"], level)
    P = paired_test(q["sievedem"], q["LAMMPS"], level)
    stats = {c: mean_sd_se(q[c]) for c in q}
    verdict = not W["significant"] and not P["significant"]
    lines = [f"replicas {len(seeds)} of {R} (pour seeds {' '.join(map(str, seeds))}), {a.duration!r} s of shaking each, hold-up every {INTERVAL} s; "
             f"LAMMPS bumps: {'wiggle' if a.wiggle else 'midpoint'}"]
    for c in ("sievedem", "LAMMPS"):
        m, sd, se = stats[c]
        lines.append(f"{c}: q mean {m:.5f} 1/s, sd {sd:.5f}, se {se:.5f}")
    lines.append(f"Welch: diff (sievedem - LAMMPS) {W['diff']:+.5f} 1/s, se {W['se']:.5f}, t {W['t']:+.3f}, nu "
                 f"{W['nu']:.1f}, p {W['p']:.3f} (level {level:g}); 95 % CI [{W['ci_lo']:+.5f}, {W['ci_hi']:+.5f}] 1/s; "
                 f"resolution (80 % power) {W['resolution']:.5f} 1/s ({100 * W['resolution'] / stats['LAMMPS'][0]:.1f} %)")
    lines.append(f"paired: mean d {P['diff']:+.5f} 1/s, sd {P['sd']:.5f}, se {P['se']:.5f}, t {P['t']:+.3f}, nu "
                 f"{P['nu']}, p {P['p']:.3f} (level {level:g}); 95 % CI [{P['ci_lo']:+.5f}, {P['ci_hi']:+.5f}] 1/s; "
                 f"resolution (80 % power) {P['resolution']:.5f} 1/s ({100 * P['resolution'] / stats['LAMMPS'][0]:.1f} %)")
    lines.append("per-packing d [1/s]: " + " ".join(f"{x:+.4f}" for x in P["d"]))
    lines.append(f"Python fit against the C++ fit (index.csv flow_rate) on sievedem's series: max relative "
                 f"difference {max_fit_dev:.1e}")
    if failure_note:
        lines.append(failure_note)
    lines.append(f"LAMMPS: passed spheres seen above the criterion again (counted as passed): {returns}")
    lines.append(f"wall: pours {sum(pour_wall):.1f} s, sievedem shakes {sum(wall['sievedem']):.1f} s, LAMMPS "
                 f"{sum(wall['LAMMPS']):.1f} s, sweep total {wall_sweep:.1f} s, all {time.time() - t_start:.1f} s")
    lines.append("verdict: " + ("PASS" if verdict else "FAIL") + f" (family-wise two-sided level {a.alpha:g})")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "sieving_rate.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["replica [1]", "seed [1]", "code [text]", "q [1/s]", "t_half [s]", "holdup_start [1]",
                    "holdup_end [1]", "passed [1]", "fit_t1 [s]", "fit_samples [1]", "wall [s]"])
        for r in rows_out:
            w.writerow([repr(v) if isinstance(v, float) else v for v in r])
    with open(os.path.join(out, "summary.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n  " + "\n  ".join(lines[1:-1]))
    if not a.keep:
        shutil.rmtree(runs, ignore_errors=True)
    print("sieving rate: " + ("PASS" if verdict else "FAIL") + f"; wrote {out}/sieving_rate.csv, summary.txt")
    return 0 if verdict else 1


if __name__ == "__main__":
    sys.exit(main())
