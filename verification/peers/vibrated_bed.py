#!/usr/bin/env python3
"""Vibrated-bed statistics, sievedem against LAMMPS (issue 6, item 2(c)).

The bed: bench/thesis-bed-hooke.toml, the 611 acrylic spheres (d = 0.01 m) of
scenes/thesis-sieve-packing.csv on the closed 4 x 4 mesh of frozen bump spheres, vibrated in y
(v = vamp cos wt in sievedem, `fix move wiggle` y = A sin wt in LAMMPS), hooke/history = LAMMPS
`pair gran/hooke/history 1.55e5 NULL 1489.03 NULL 0.8 1`, velocity Verlet, dt = 5.375e-6 s,
periodic in x and z (cell 0.04 m), gravity -9.81 m/s^2 in y. The LAMMPS data file and input are
bench/vs-lammps's own (write_bed, lammps_input, motion: imported, not copied); this script only
adds a `dump custom` before its `run` and gives the bumps their initial velocity vamp in the data
file (fix move sets it from step 1 on only). Both codes start from the same positions and
velocities (checked: the step-0 snapshots agree to the dump's 12 digits).

The codes are the same physics to round-off but for one convention: sievedem moves the bumps by
v = vamp cos w(t - dt/2) (the velocity at the middle of the step their positions moved by), LAMMPS's
wiggle sets v = vamp cos wt at the step's end, a 0.2 % difference. With LAMMPS's bumps driven at
sievedem's convention (`fix move variable`), the trajectories agree for 400 steps to 5e-13 m (the
dump's 12 digits) and 2e-9 m/s (round-off growing), printed as the "identity check" (diagnostic). The runs are chaotic (trajectories part by
~0.2 mm within 10 ms), so beyond that only statistics can agree.

Start: sievedem first shakes the packing for --preshake (1.2 s, rounded up to a whole number of
periods that is a whole number of steps, so that the bumps' motion continues at phase 0): the bed
compacts for about a second after it starts shaking, its mean height falling ~8 mm. Then
--replicas (6) replicas, each both codes from the same start (the pre-shaken bed, velocities
perturbed by a relative 1e-9, seeded per replica; replica 0 unperturbed), for --duration (0.6 s),
the first --skip (0.1 s) discarded. Both codes write snapshots (id, position, velocity) at the
SAME steps, every --sample-steps = 186 steps (0.99975 ms). The period is 1523.67 steps, so a
sample advances the phase by 0.1221 cycle, an incommensurate stride: the phases cover the cycle
uniformly, and identically in both codes (same steps).

One analysis function (analyse) reads both codes' snapshots, on the same bin edges:
  mean height  h = <y_i> over all spheres and samples (centres; y = 0 is the bump centres' mean
               plane);
  profile      y bins of one diameter (0.01 m) from y = 0; per bin: n = mean number of spheres
               per sample (number density n/(0.04 * 0.04 * 0.01 m^3) in the CSV) and the granular
               temperature T = sum |v_i - <v>_bin,sample|^2 / (3 sum (n_bin,sample - 1)) (m^2/s^2):
               the mean velocity of the bin in that same sample is taken off (the bed's collective
               oscillation is flow, not temperature), with n - 1 degrees of freedom per sample (the
               unbiased estimator, so that sparse bins are not biased low);
  bed T        the same over all bins together (one number);
  contacts     spheres touching (centre distance < d, or < (d + d_bump)/2 with a bump at
               y = A sin wt), per sphere, every 4th sample (a diagnostic, not tested).
Error bars: each replica is one independent block: SE = std(replicas, ddof=1)/sqrt(R). Blocks
within one run are NOT used: this is a deep (34 layers), nearly jammed bed whose packing (its
layering, its compaction) keeps a memory longer than the run, so within-run block SEs have no
plateau and come out 1.5 to 2 times below the scatter between replicas; the script prints both
(the within-run block SEs for 5 ... 40 blocks beside the replicas' scatter) and the integrated
autocorrelation time of h. (A 2 s single run from one start, with 10 blocks, failed the
density-profile test at z = 7 for exactly this reason.)

Acceptance (exit 0 when all four pass, 1 otherwise), overall false-alarm rate --alpha = 1 % split
equally (Bonferroni) over the 4 tests, alpha = 0.0025 each. For each statistic
z = (s - l)/sqrt(se_s^2 + se_l^2); with R replicas per code the SEs are estimates, so under "same
physics" z is Student-t with the Welch-Satterthwaite dof
nu = (se_s^2 + se_l^2)^2 / (se_s^4/(R-1) + se_l^4/(R-1)) (5 ... 10 for R = 6), not normal:
  1  mean height:     |z| < t_nu(1 - alpha/2)               (4.0 at nu = 10, 5.6 at nu = 5);
  2  bed T:           the same;
  3  T profile:       every tested bin |z_k| < t_{nu_k}(1 - a'/2) with the Sidak per-bin level
                      a' = 1 - (1 - alpha)^(1/K), K tested bins (bins with n >= --min-n = 1 sphere
                      per sample in both codes and a degree of freedom in every replica).
                      Neighbouring bins are positively correlated, which only makes this max-|z|
                      rule more conservative. chi^2 = sum z_k^2 is printed beside it with its
                      expectation sum nu_k/(nu_k - 2) for independent bins (not tested: the bins'
                      correlation widens its spread by an unknown amount; a bed-wide shift is
                      caught by test 2 instead, whose replica SE carries all correlations);
  4  density profile: the same rule on n per bin, same bins.

  python3 verification/peers/vibrated_bed.py --sievedem PATH --out DIR [--duration S] [--skip S]
      [--replicas R] [--preshake S] [--sample-steps N] [--keep]

Writes DIR/profile.csv (and DIR/profile.png when matplotlib is there), DIR/summary.txt; the runs
go to DIR/runs (deleted unless --keep). Needs numpy and h5py (re-executes under /usr/bin/python3,
Debian's, when the current python3 lacks them) and /usr/bin/lmp.
"""
import argparse
import importlib.machinery
import importlib.util
import math
import os
import re
import shutil
import subprocess
import sys
import time

try:
    import numpy as np
    import h5py
except ImportError:
    if os.path.exists("/usr/bin/python3") and os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3") \
            and not os.environ.get("VIBRATED_BED_REEXEC"):
        os.environ["VIBRATED_BED_REEXEC"] = "1"
        os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
    sys.exit("vibrated_bed.py needs numpy and h5py")

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCENE = os.path.join(ROOT, "bench", "thesis-bed-hooke.toml")
PACKING = os.path.join(ROOT, "scenes", "thesis-sieve-packing.csv")
LMP = "/usr/bin/lmp"
DIAMETER = 0.01
AREA = 0.04 * 0.04


def load_vs_lammps():
    loader = importlib.machinery.SourceFileLoader("vs_lammps", os.path.join(ROOT, "bench", "vs-lammps"))
    spec = importlib.util.spec_from_loader("vs_lammps", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


# ---------------------------------------------------------------- statistics (standard library)

def _betacf(a, b, x):
    """Continued fraction of the regularized incomplete beta function (Numerical Recipes 6.4)."""
    tiny, qab, qap, qam = 1e-300, a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 400):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        de = d * c
        h *= de
        if abs(de - 1.0) < 1e-14:
            break
    return h


def betainc(a, b, x):
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    lbt = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log(1.0 - x)
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(lbt) * _betacf(a, b, x) / a
    return 1.0 - math.exp(lbt) * _betacf(b, a, 1.0 - x) / b


def t_two_sided_p(t, nu):
    """P(|T| > |t|) for Student's t with nu degrees of freedom."""
    return betainc(0.5 * nu, 0.5, nu / (nu + t * t))


def t_crit(alpha, nu):
    """|t| with two-sided tail probability alpha."""
    lo, hi = 0.0, 1e3
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if t_two_sided_p(mid, nu) > alpha:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def welch(m1, se1, m2, se2, b1, b2):
    """z, Welch-Satterthwaite dof."""
    v = se1 ** 2 + se2 ** 2
    if v <= 0:
        return float("inf") if m1 != m2 else 0.0, float("inf")
    den = se1 ** 4 / (b1 - 1) + se2 ** 4 / (b2 - 1)
    return (m1 - m2) / math.sqrt(v), (v * v / den) if den > 0 else float("inf")


def block_mean_se(values):
    v = np.asarray(values, float)
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v)))


def tau_int(x):
    """Integrated autocorrelation time in samples (Sokal's window, c = 5)."""
    x = np.asarray(x, float) - np.mean(x)
    n = len(x)
    f = np.fft.rfft(x, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    acf /= acf[0]
    tau = 1.0
    for m in range(1, n):
        tau = 1.0 + 2.0 * acf[1:m + 1].sum()
        if m >= 5 * tau:
            break
    return float(tau)


# ---------------------------------------------------------------- reading the codes' snapshots

def read_sievedem(h5path, dt, every):
    """{step: (y[N], v[N,3], x[N,3])}, spheres ordered by id; only steps that are multiples of every."""
    out = {}
    with h5py.File(h5path, "r") as f:
        g = f["snapshots"]
        for name in sorted(g):
            s = g[name]
            step = int(round(float(s.attrs["time"]) / dt))
            if step % every or step in out:
                continue
            assert s["position"].attrs["unit"] in (b"m", "m") and s["velocity"].attrs["unit"] in (b"m/s", "m/s")
            o = np.argsort(s["id"][:])
            x = s["position"][:][o]
            out[step] = (x[:, 1].copy(), s["velocity"][:][o], x)
    return out


def read_lammps_dump(path, every):
    """The same from a LAMMPS `dump custom` text file (read one snapshot at a time)."""
    out = {}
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
            a = np.array(" ".join(f.readline() for _ in range(n)).split(), float).reshape(n, len(cols))
            if step % every or step in out:
                continue
            a = a[np.argsort(a[:, cols.index("id")])]
            x = a[:, [cols.index("x"), cols.index("y"), cols.index("z")]]
            v = a[:, [cols.index("vx"), cols.index("vy"), cols.index("vz")]]
            out[step] = (x[:, 1].copy(), v, x)
    return out


# ---------------------------------------------------------------- the one analysis, both codes

def contacts_per_sphere(x, t, amp, omega, bump_d):
    """Spheres touching other spheres or bumps, per sphere (periodic in x and z, cell 0.04 m)."""
    n = len(x)
    d = x[:, None, :] - x[None, :, :]
    for ax in (0, 2):
        d[:, :, ax] -= 0.04 * np.round(d[:, :, ax] / 0.04)
    r2 = (d ** 2).sum(-1)
    pairs = (np.count_nonzero(r2 < DIAMETER ** 2) - n) / 2
    yb = amp * math.sin(omega * t)
    low = x[:, 1] < 0.5 * (DIAMETER + bump_d) + abs(amp) + 1e-9
    nb = 0
    if low.any():
        g = np.arange(4) * 0.01
        bx, bz = np.meshgrid(g, g, indexing="ij")
        b = np.stack([bx.ravel(), np.full(16, yb), bz.ravel()], 1)
        e = x[low][:, None, :] - b[None, :, :]
        for ax in (0, 2):
            e[:, :, ax] -= 0.04 * np.round(e[:, :, ax] / 0.04)
        nb = np.count_nonzero((e ** 2).sum(-1) < (0.5 * (DIAMETER + bump_d)) ** 2)
    return (2 * pairs + nb) / n


def analyse(snaps, edges, skip_steps, dt, amp, omega, bump_d, phase_bins=8):
    """One run's statistics from its snapshots {step: (y, v, x)} (the same function for both codes)."""
    steps = sorted(s for s in snaps if s >= skip_steps)
    nb = len(edges) - 1
    w = edges[1] - edges[0]
    S = len(steps)
    h = np.empty(S)
    cnt = np.zeros((S, nb))
    q = np.zeros((S, nb))
    dof = np.zeros((S, nb))
    contacts = []
    phase = np.empty(S, int)
    for j, st in enumerate(steps):
        y, v, x = snaps[st]
        h[j] = y.mean()
        k = np.clip(np.floor((y - edges[0]) / w).astype(int), 0, nb - 1)
        c = np.bincount(k, minlength=nb).astype(float)
        vbar = np.stack([np.bincount(k, v[:, a], minlength=nb) for a in range(3)], 1) / np.maximum(c, 1)[:, None]
        dev = v - vbar[k]
        cnt[j] = c
        q[j] = np.bincount(k, (dev ** 2).sum(1), minlength=nb)
        dof[j] = np.maximum(c - 1, 0)
        t = st * dt
        phase[j] = int(((omega * t) / (2 * math.pi) % 1.0) * phase_bins) % phase_bins
        if j % 4 == 0:
            contacts.append(contacts_per_sphere(x, t, amp, omega, bump_d))
    with np.errstate(invalid="ignore", divide="ignore"):
        T = q.sum(0) / (3 * dof.sum(0))
        Tbed = q.sum() / (3 * dof.sum())
    # within-run blocks: their SE, for the block-size plateau (and to show what they miss)
    plateau = {}
    for B in (5, 10, 20, 40):
        idx = np.array_split(np.arange(S), B)
        Hb = [h[i].mean() for i in idx]
        Tb = [q[i].sum() / (3 * dof[i].sum()) for i in idx]
        plateau[B] = (block_mean_se(Hb)[1], block_mean_se(Tb)[1])
    return {"samples": S, "t0": steps[0] * dt, "t1": steps[-1] * dt, "sample_s": (steps[1] - steps[0]) * dt,
            "h": float(h.mean()), "Tbed": float(Tbed), "T": T, "n": cnt.mean(0), "dof": dof.sum(0),
            "contacts": float(np.mean(contacts)),
            "phase_h": np.array([h[phase == p_].mean() if np.any(phase == p_) else np.nan for p_ in range(phase_bins)]),
            "tau": tau_int(h), "plateau": plateau, "h_series": h, "times": np.array(steps) * dt}


# ---------------------------------------------------------------- running the codes

def run_timed(cmd, cwd, log):
    t0 = time.time()
    with open(log, "w") as f:
        r = subprocess.run(cmd, cwd=cwd, stdout=f, stderr=subprocess.STDOUT, text=True,
                           env=dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="passive"))
    wall = time.time() - t0
    if r.returncode != 0:
        with open(log) as f:
            sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{f.read()[-3000:]}")
    return wall


def run_sievedem(sievedem, csv, folder, steps, dt, every, log):
    """sievedem shake for exactly `steps` steps, snapshots every `every` steps (0: none)."""
    interval = every * dt if every else steps * dt
    cmd = [sievedem, "shake", SCENE, "--from", csv, "-o", folder, "--set", f"run.duration={steps * dt!r}",
           "--set", f"output.interval={interval!r}", "--progress", "none", "--no-plot"]
    if every:
        cmd += ["--set", f"output.snapshot_interval={0.9 * interval!r}"]
    wall = run_timed(cmd, os.path.dirname(folder), log)
    import json
    with open(os.path.join(folder, "summary.json")) as f:
        done = json.load(f)["steps"]
    if done != steps:
        sys.exit(f"sievedem ran {done} steps, not {steps}")
    return wall


def lammps_bed(vs, rows, folder, steps, vamp, freq, dt, every, dump, midpoint=False):
    """bench/vs-lammps's data file and input for rows, with (this script's additions) the bumps' initial
    velocity vamp in the data file (fix move only sets it from step 1 on; sievedem's bumps start at vamp),
    a dump every `every` steps before the run, and optionally (midpoint) the bumps moved by `fix move
    variable` with y = A sin wt but v = vamp cos w(t - dt/2): sievedem's convention (the boundary velocity at
    the middle of the step the positions moved by), where wiggle sets v = vamp cos wt at the step's end."""
    os.makedirs(folder, exist_ok=True)
    csv, data, n = vs.write_bed(rows, 1, folder)
    with open(data) as f:
        head, vel = f.read().split("\nVelocities\n")
    lines = vel.split("\n")
    for i, line in enumerate(lines):
        p = line.split()
        if len(p) == 7 and int(p[0]) > n:
            lines[i] = f"{p[0]} 0 {vamp!r} 0 0 0 0"
    with open(data, "w") as f:
        f.write(head + "\nVelocities\n" + "\n".join(lines))
    inp = vs.lammps_input(data, steps, folder, vamp, freq)
    with open(inp) as f:
        text = f.read()
    m = re.search(r"^timestep ([-\d.e+]+)$", text, re.M)
    if not m or abs(float(m.group(1)) - dt) > 1e-15:
        sys.exit(f"the LAMMPS input's timestep ({m and m.group(1)}) is not sievedem's dt {dt}")
    if midpoint:
        amp = vamp / (2 * math.pi * freq)
        text, k = re.subn(r"^fix (\S+) bumps move wiggle .*$",
                          lambda mm: f"variable yb equal {amp!r}*sin(2*PI*{freq!r}*time)\n"
                                     f"variable vb equal {vamp!r}*cos(2*PI*{freq!r}*(time-0.5*{dt!r}))\n"
                                     f"fix {mm.group(1)} bumps move variable NULL v_yb NULL NULL v_vb NULL",
                          text, flags=re.M)
        assert k == 1
    add = (f"dump snap mobile custom {every} {dump} id x y z vx vy vz\n"
           f"dump_modify snap sort id format float %.12g\n")
    text, k = re.subn(r"^run (\d+)$", lambda mm: add + mm.group(0), text, flags=re.M)
    assert k == 1
    with open(inp, "w") as f:
        f.write(text)
    return csv, inp, n


def whole_periods(freq, dt, at_least):
    """Steps of the first multiple of the vibration period >= at_least s that is within 0.01 step of a
    whole number of steps (so that the next run, starting at phase 0, continues the bumps' motion)."""
    period = 1.0 / (freq * dt)
    k = max(1, int(at_least * freq))
    while abs(k * period - round(k * period)) > 0.01:
        k += 1
    return int(round(k * period)), k


def perturbed(rows, r):
    """Replica r's start: the rows with every sphere's velocity changed by a relative 1e-9 (seeded by r;
    replica 0 unchanged). Chaos makes the replicas independent within a few tens of ms."""
    if r == 0:
        return rows
    rng = np.random.default_rng(1000 + r)
    out = []
    for row in rows:
        row = list(row)
        for c in (5, 6, 7):
            row[c] *= 1.0 + 1e-9 * rng.standard_normal()
        out.append(row)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sievedem", required=True, help="the sievedem binary")
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--duration", type=float, default=0.6, help="simulated time per replica and code, s (default 0.6)")
    ap.add_argument("--skip", type=float, default=0.1, help="transient discarded per replica, s (default 0.1)")
    ap.add_argument("--replicas", type=int, default=6, help="independent replicas per code (default 6)")
    ap.add_argument("--preshake", type=float, default=1.2, help="sievedem shakes the packing this long (rounded "
                    "up to whole periods) before the replicas start from its end; 0: none (default 1.2)")
    ap.add_argument("--sample-steps", type=int, default=186, help="steps between snapshots (default 186)")
    ap.add_argument("--min-n", type=float, default=1.0, help="spheres per sample for a bin to be tested")
    ap.add_argument("--alpha", type=float, default=0.01, help="overall false-alarm rate (default 0.01)")
    ap.add_argument("--keep", action="store_true", help="keep the runs' files in OUT/runs")
    a = ap.parse_args()
    R = a.replicas
    if R < 3:
        sys.exit("--replicas must be at least 3")

    sievedem = os.path.abspath(a.sievedem)
    out = os.path.abspath(a.out)
    runs = os.path.join(out, "runs")
    shutil.rmtree(runs, ignore_errors=True)
    os.makedirs(runs)
    if not os.access(LMP, os.X_OK):
        subprocess.run([os.path.join(HERE, "ensure-lammps.sh")], check=True, stdout=subprocess.DEVNULL)

    vs = load_vs_lammps()
    # vs-lammps's motion() runs BUILD/sievedem info on the scene: give it our binary under that name.
    shim = os.path.join(runs, "bin")
    os.makedirs(shim)
    os.symlink(sievedem, os.path.join(shim, "sievedem"))
    vs.BUILD = shim
    vamp, freq = vs.motion()
    info = subprocess.run([sievedem, "info", SCENE], check=True, text=True, capture_output=True).stdout
    dt = float(re.search(r"time step: dt = ([-\d.e+]+) s", info).group(1))
    bump_d = float(re.search(r"bump diameter db2 = ([-\d.e+]+) m", info).group(1))
    omega = 2 * math.pi * freq
    amp = vamp / omega
    every = a.sample_steps
    steps = int(round(a.duration / (every * dt))) * every
    skip_steps = int(math.ceil(a.skip / (every * dt))) * every
    print(f"vibrated bed: {SCENE}\n  vamp {vamp} m/s, f {freq} Hz (A = {amp:.4g} m, Gamma = {amp * omega ** 2 / 9.81:.3g}), "
          f"dt {dt} s, bump d {bump_d:.6g} m\n  {R} replicas x {steps} steps = {steps * dt:.4f} s per code, samples "
          f"every {every} steps ({every * dt * 1e3:.5f} ms = {every * dt * freq:.4f} periods), first "
          f"{skip_steps * dt:.4f} s of each discarded", flush=True)

    rows = vs.read_packing(PACKING)
    if a.preshake > 0:
        # The bed compacts for about a second after it starts shaking (its mean height falls ~8 mm):
        # sievedem shakes it for a whole number of periods first, and the replicas start from that.
        pre, k = whole_periods(freq, dt, a.preshake)
        pcsv, _, _ = lammps_bed(vs, rows, os.path.join(runs, "pre"), 1, vamp, freq, dt, 1, "none")
        wall_p = run_sievedem(sievedem, pcsv, os.path.join(runs, "pre", "sievedem"), pre, dt, 0,
                              os.path.join(runs, "pre.log"))
        rows = vs.read_packing(os.path.join(runs, "pre", "sievedem", "final.csv"))
        print(f"  pre-shake (sievedem, {k} periods = {pre} steps = {pre * dt:.4f} s): {wall_p:.1f} s wall", flush=True)

    # Same physics? Both codes from that start for 400 steps with LAMMPS's bumps at sievedem's velocity
    # convention (midpoint): the trajectories must agree to round-off until chaos amplifies it.
    idn, ide = 400, 20
    icsv, iinp, _ = lammps_bed(vs, rows, os.path.join(runs, "id"), idn, vamp, freq, dt, ide,
                               os.path.join(runs, "id", "lammps.dump"), midpoint=True)
    run_sievedem(sievedem, icsv, os.path.join(runs, "id", "sievedem"), idn, dt, ide, os.path.join(runs, "id.log"))
    run_timed([LMP, "-in", iinp, "-log", "none", "-nocite"], runs, os.path.join(runs, "id", "lammps.log"))
    IS = read_sievedem(os.path.join(runs, "id", "sievedem", "run.h5"), dt, ide)
    IL = read_lammps_dump(os.path.join(runs, "id", "lammps.dump"), ide)
    idiff = [(k, float(np.abs(IS[k][2] - IL[k][2]).max()), float(np.abs(IS[k][1] - IL[k][1]).max()))
             for k in sorted(set(IS) & set(IL))]
    print("  identity check, LAMMPS bumps at v = vamp cos w(t - dt/2) (sievedem's convention; diagnostic): "
          "max |x_s - x_l|, |v_s - v_l| at step " +
          ", ".join(f"{k}: {dx:.0e} m, {dv:.0e} m/s" for k, dx, dv in idiff if k in (0, 100, 200, 300, 400)), flush=True)

    ytop = max(r_[3] for r_ in rows)
    edges = DIAMETER * np.arange(int(math.ceil((ytop + 0.1) / DIAMETER)) + 1)
    res = {"sievedem": [], "LAMMPS": []}
    wall = {"sievedem": [], "LAMMPS": []}
    part = []
    for r in range(R):
        folder = os.path.join(runs, f"rep{r}")
        dump = os.path.join(folder, "lammps.dump")
        csv, inp, n = lammps_bed(vs, perturbed(rows, r), folder, steps, vamp, freq, dt, every, dump)
        sdir = os.path.join(folder, "sievedem")
        wall["sievedem"].append(run_sievedem(sievedem, csv, sdir, steps, dt, every, os.path.join(folder, "sievedem.log")))
        wall["LAMMPS"].append(run_timed([LMP, "-in", inp, "-log", "none", "-nocite"], folder,
                                        os.path.join(folder, "lammps.log")))
        S = read_sievedem(os.path.join(sdir, "run.h5"), dt, every)
        L = read_lammps_dump(dump, every)
        common = sorted(set(S) & set(L))
        missing = set(range(0, steps + 1, every)) - set(common)
        if missing:
            print(f"  note: {len(missing)} sample steps missing from one code ({sorted(missing)[:5]} ...)")
        d0, dv0 = np.abs(S[0][2] - L[0][2]).max(), np.abs(S[0][1] - L[0][1]).max()
        if d0 > 1e-9 or dv0 > 1e-9 or len(S[0][0]) != n or len(L[0][0]) != n:
            sys.exit(f"replica {r}: the two codes do not start from the same bed ({d0:.2g} m, {dv0:.2g} m/s)")
        part.append([float(np.abs(S[k][0] - L[k][0]).max()) for k in (every * 10, every * 50)])
        rs_ = analyse({k: S[k] for k in common}, edges, skip_steps, dt, amp, omega, bump_d)
        rl_ = analyse({k: L[k] for k in common}, edges, skip_steps, dt, amp, omega, bump_d)
        res["sievedem"].append(rs_)
        res["LAMMPS"].append(rl_)
        del S, L
        print(f"  replica {r}: sievedem {wall['sievedem'][-1]:.1f} s, LAMMPS {wall['LAMMPS'][-1]:.1f} s wall; "
              f"h = {rs_['h']:.5f} / {rl_['h']:.5f} m, bed T = {rs_['Tbed']:.3e} / {rl_['Tbed']:.3e} m^2/s^2; "
              f"max |y_s - y_l| {part[-1][0]:.1e} m at {10 * every * dt * 1e3:.0f} ms, {part[-1][1]:.1e} m at "
              f"{50 * every * dt * 1e3:.0f} ms", flush=True)
        if not a.keep:
            shutil.rmtree(folder, ignore_errors=True)

    rs, rl = res["sievedem"], res["LAMMPS"]
    alpha = a.alpha / 4
    r0 = rs[0]
    print(f"\n  each replica averages {r0['t0']:.4f} ... {r0['t1']:.4f} s ({r0['samples']} samples); error bars: "
          f"SE = std over the {R} replicas / sqrt({R})")
    print(f"  integrated autocorrelation time of h within a run: sievedem {np.mean([x['tau'] for x in rs]):.0f}, "
          f"LAMMPS {np.mean([x['tau'] for x in rl]):.0f} samples (mean over replicas)")
    print("  within-run blocks against replicas, SE of h (m) and of bed T (m^2/s^2); within-run: the mean over the "
          "replicas of one run's block SE, replicas: std over replicas (one run's scatter):")
    print("    blocks   block [s]   SE h sievedem   SE h LAMMPS   SE T sievedem   SE T LAMMPS")
    for B in sorted(r0["plateau"]):
        ps = [np.mean([x["plateau"][B][c] for x in rs]) for c in (0, 1)]
        pl = [np.mean([x["plateau"][B][c] for x in rl]) for c in (0, 1)]
        print(f"    {B:6d}   {r0['samples'] / B * r0['sample_s']:9.4f}   {ps[0]:13.3e}   {pl[0]:11.3e}   "
              f"{ps[1]:13.3e}   {pl[1]:11.3e}")
    sd = lambda lst, key: float(np.std([x[key] for x in lst], ddof=1))
    print(f"    replicas  {r0['t1'] - r0['t0']:8.4f}   {sd(rs, 'h'):13.3e}   {sd(rl, 'h'):11.3e}   "
          f"{sd(rs, 'Tbed'):13.3e}   {sd(rl, 'Tbed'):11.3e}")

    def stat(lst, key):
        v = np.array([x[key] for x in lst], float)
        return v.mean(0), v.std(0, ddof=1) / math.sqrt(len(v))

    tests = []

    def scalar_test(name, unit, key):
        s_, l_ = stat(rs, key), stat(rl, key)
        z, nu = welch(s_[0], s_[1], l_[0], l_[1], R, R)
        c = t_crit(alpha, nu)
        ok = abs(z) < c
        tests.append((name, ok))
        print(f"  {name:<12s} sievedem {s_[0]:.6g} +- {s_[1]:.2g} {unit}, LAMMPS {l_[0]:.6g} +- {l_[1]:.2g} {unit}: "
              f"diff {s_[0] - l_[0]:+.3g} ({100 * (s_[0] - l_[0]) / l_[0]:+.2f} %), z = {z:+.2f}, nu = {nu:.1f}, "
              f"|z| < {c:.2f}: {'ok' if ok else 'FAIL'}")
        return s_, l_, z

    print()
    hS, hL, hz = scalar_test("mean height", "m", "h")
    tS, tL, tz = scalar_test("bed T", "m^2/s^2", "Tbed")
    cS, cL = stat(rs, "contacts"), stat(rl, "contacts")
    zc, _ = welch(cS[0], cS[1], cL[0], cL[1], R, R)
    print(f"  contacts     sievedem {cS[0]:.4f} +- {cS[1]:.2g}, LAMMPS {cL[0]:.4f} +- {cL[1]:.2g} per sphere: "
          f"z = {zc:+.2f} (diagnostic)")

    Ts, Tse_s = stat(rs, "T")
    Tl, Tse_l = stat(rl, "T")
    ns, nse_s = stat(rs, "n")
    nl, nse_l = stat(rl, "n")
    dmin = np.minimum(np.min([x["dof"] for x in rs], 0), np.min([x["dof"] for x in rl], 0))
    test = (ns >= a.min_n) & (nl >= a.min_n) & (dmin > 0)
    K = int(test.sum())
    a_bin = 1 - (1 - alpha) ** (1.0 / max(K, 1))
    nbins = len(ns)
    zT, zn, cT, cn, nuT = (np.full(nbins, np.nan) for _ in range(5))
    for k in range(nbins):
        if test[k]:
            zT[k], nuT[k] = welch(Ts[k], Tse_s[k], Tl[k], Tse_l[k], R, R)
            cT[k] = t_crit(a_bin, nuT[k])
            zn[k], nun = welch(ns[k], nse_s[k], nl[k], nse_l[k], R, R)
            cn[k] = t_crit(a_bin, nun)
    centres = 0.5 * (edges[:-1] + edges[1:])
    shown = (ns > 0.01) | (nl > 0.01)
    print(f"\n  profile: bins of {DIAMETER} m from y = {edges[0]:.2f} m; tested (*): the {K} bins with n >= {a.min_n:g} "
          f"spheres per sample in both codes")
    print("    y [m]  n sievedem     n LAMMPS      z_n   T sievedem [m2/s2]    T LAMMPS [m2/s2]     z_T")
    fmt = lambda m, s_: f"{m:9.3e} +- {s_:7.1e}" if np.isfinite(m) else f"{'-':>20s}"
    for k in range(nbins):
        if not shown[k]:
            continue
        print(f"  {'*' if test[k] else ' '} {centres[k]:.3f}  {ns[k]:5.2f}+-{nse_s[k]:4.2f}  {nl[k]:5.2f}+-{nse_l[k]:4.2f}  "
              f"{zn[k]:+6.2f}  {fmt(Ts[k], Tse_s[k])}  {fmt(Tl[k], Tse_l[k])}  {zT[k]:+6.2f}")
    okT = bool(np.all(np.abs(zT[test]) < cT[test])) if K else False
    okn = bool(np.all(np.abs(zn[test]) < cn[test])) if K else False
    chi2 = float(np.sum(zT[test] ** 2))
    chi2_exp = float(np.sum(np.where(nuT[test] > 2, nuT[test] / (nuT[test] - 2), np.nan)))
    kT = int(np.nanargmax(np.abs(np.where(test, zT, np.nan)))) if K else 0
    kn = int(np.nanargmax(np.abs(np.where(test, zn, np.nan)))) if K else 0
    print(f"\n  T profile:       max |z| = {abs(zT[kT]):.2f} at y = {centres[kT]:.3f} m (limit {cT[kT]:.2f} at the Sidak "
          f"per-bin level {a_bin:.2g}); {int(np.sum(np.abs(zT[test]) > 3))} of {K} bins beyond 3; chi^2 = {chi2:.1f} "
          f"over {K} bins (expected {chi2_exp:.1f} for independent bins): {'ok' if okT else 'FAIL'}")
    print(f"  density profile: max |z| = {abs(zn[kn]):.2f} at y = {centres[kn]:.3f} m (limit {cn[kn]:.2f}); "
          f"{int(np.sum(np.abs(zn[test]) > 3))} of {K} bins beyond 3: {'ok' if okn else 'FAIL'}")
    tests += [("T profile", okT), ("density profile", okn)]
    phS, phSe = stat(rs, "phase_h")
    phL, phLe = stat(rl, "phase_h")
    print("  mean height by vibration phase (wt mod 2pi, 8 bins; diagnostic), sievedem - LAMMPS [um]: " +
          " ".join(f"{1e6 * (x - y):+.0f}+-{1e6 * math.hypot(u, w):.0f}" for x, y, u, w in zip(phS, phL, phSe, phLe)))

    os.makedirs(out, exist_ok=True)
    vol = AREA * DIAMETER
    with open(os.path.join(out, "profile.csv"), "w") as f:
        f.write("y_lo [m],y_hi [m],y_centre [m],tested [1],n_sievedem [1],n_sievedem_se [1],n_lammps [1],n_lammps_se [1],"
                "number_density_sievedem [1/m^3],number_density_lammps [1/m^3],T_sievedem [m^2/s^2],T_sievedem_se [m^2/s^2],"
                "T_lammps [m^2/s^2],T_lammps_se [m^2/s^2],z_n [1],z_T [1]\n")
        for k in range(nbins):
            if shown[k]:
                f.write(",".join(str(x) for x in (edges[k], edges[k + 1], centres[k], int(test[k]), ns[k], nse_s[k],
                                                  nl[k], nse_l[k], ns[k] / vol, nl[k] / vol, Ts[k], Tse_s[k], Tl[k],
                                                  Tse_l[k], zn[k], zT[k])) + "\n")
    verdict = all(ok for _, ok in tests)
    ws, wl = sum(wall["sievedem"]), sum(wall["LAMMPS"])
    with open(os.path.join(out, "summary.txt"), "w") as f:
        f.write(f"replicas {R}, {steps * dt!r} s each, averaged {r0['t0']!r} ... {r0['t1']!r} s\n")
        f.write(f"mean height sievedem {hS[0]!r} +- {hS[1]!r} m, LAMMPS {hL[0]!r} +- {hL[1]!r} m, z {hz!r}\n")
        f.write(f"bed T sievedem {tS[0]!r} +- {tS[1]!r}, LAMMPS {tL[0]!r} +- {tL[1]!r} m^2/s^2, z {tz!r}\n")
        f.write(f"T profile max|z| {abs(zT[kT])!r} limit {cT[kT]!r}, chi2 {chi2!r} over {K} bins (expected {chi2_exp!r})\n")
        f.write(f"density profile max|z| {abs(zn[kn])!r} limit {cn[kn]!r}\n")
        f.write(f"wall sievedem {ws:.2f} s, LAMMPS {wl:.2f} s (all replicas)\n")
        f.write("tests: " + ", ".join(f"{nm} {'ok' if ok else 'FAIL'}" for nm, ok in tests) + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 3, figsize=(13, 5))
        ax[1].sharey(ax[0])
        sel = shown
        for lab, T, se_, nn, nse, lst, st_ in (("sievedem", Ts, Tse_s, ns, nse_s, rs, "o-"),
                                               ("LAMMPS", Tl, Tse_l, nl, nse_l, rl, "s--")):
            ax[0].errorbar(T[sel], centres[sel], xerr=se_[sel], fmt=st_, ms=3, label=lab)
            ax[1].errorbar(nn[sel] / vol, centres[sel], xerr=nse[sel] / vol, fmt=st_, ms=3, label=lab)
            for i_, x in enumerate(lst):
                ax[2].plot(x["times"], x["h_series"], lw=0.5, color="C0" if lab == "sievedem" else "C1",
                           label=lab if i_ == 0 else None)
        ax[0].set_xscale("log")
        ax[0].set_xlabel("granular temperature T [m$^2$/s$^2$]")
        ax[0].set_ylabel("y [m]")
        ax[1].set_xlabel("number density [1/m$^3$]")
        ax[2].set_xlabel("t [s]")
        ax[2].set_ylabel("mean height of the centres [m]")
        for x_ in ax:
            x_.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(out, "profile.png"), dpi=110)
    except ImportError:
        pass
    if not a.keep:
        shutil.rmtree(runs, ignore_errors=True)
    print(f"\n  wall: sievedem {ws:.1f} s, LAMMPS {wl:.1f} s over the {R} replicas; wrote {os.path.join(out, 'profile.csv')}")
    print("vibrated bed: " + ("PASS" if verdict else "FAIL") + " (" +
          ", ".join(f"{nm} {'ok' if ok else 'FAIL'}" for nm, ok in tests) + ")")
    return 0 if verdict else 1


if __name__ == "__main__":
    sys.exit(main())
