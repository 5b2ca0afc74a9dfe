#!/usr/bin/python3
"""Case 1 (thesis section 3.2, Figures 3.1 and 3.2): long-term depth profiles of the dimensionless
granular temperature W = sqrt(T/(sigma g)) and of the solid fraction on a vibrating plane floor.

    plot_profiles.py RUN_OR_SWEEP_DIR [-o FIG_DIR] [--skip SECONDS] [--blocks B]

RUN_OR_SWEEP_DIR is the output of `sievedem run scenes/thesis-case1-profiles.toml` (one bed) or of
`sievedem sweep scenes/sweeps/thesis-case1.toml` (replicas: independently poured beds). The long-term profile is
the thesis's (3-2-1) (run.h5 read with python/sievedem): T(Y) = sum_t sum_i m_i (v_i - u)^2 / (3 sum_t sum_i m_i), i.e. the short-term rows
of run.h5 /profiles (one per output interval) averaged with the zone's mass (solid fraction) as
weight, after an initial transient of --skip seconds. Error bars: the rows are cut into B consecutive
blocks, each block gives its own weighted profile, and the bar is the standard error of the B block
values (sd/sqrt(B)). With a sweep of R replicas each bed gives its own long-term profile and the bar
is the standard error between the beds (sd/sqrt(R)): blocks of one run underestimate it, the bed
keeping the memory of its packing longer than a run (verification/peers/README.md); the profile drawn
is the mean over the beds. Writes FIG_DIR/case1_profiles.png, FIG_DIR/case1_profiles.csv, with
replicas FIG_DIR/case1_replicas.csv (per bed: where W and the solid fraction peak, W at the floor
and the largest W above it, the bed's top), and prints where T and the solid fraction peak.
"""
import argparse
import math
import os
import sys
import tomllib
import warnings

import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir, "python"))
import sievedem  # noqa: E402


def scene_sigma_g(scene_text):
    """σ (the pour's diameter, m) and |g| (m/s²) of the scene the run file holds."""
    scene = tomllib.loads(scene_text or "")
    g = math.sqrt(sum(c * c for c in scene.get("gravity", [0.0, 0.0, 0.0])))
    sigma = scene.get("pour", {}).get("diameter")
    if not sigma or not g:
        sys.exit("plot_profiles.py: the run's scene has no [pour] diameter or no gravity")
    return float(sigma), g

warnings.filterwarnings("ignore", category=RuntimeWarning)


def weighted_profiles(nu, T, rows):
    w = nu[rows]
    wsum = w.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        Tm = np.where(wsum > 0, (w * T[rows]).sum(axis=0) / wsum, np.nan)
    return nu[rows].mean(axis=0), Tm


def run_profile(run_dir, skip, blocks):
    """One run's long-term profile: (yc, nu, T, nu_se, T_se, t0, t1, sigma, g), the standard errors
    from `blocks` consecutive blocks of its rows."""
    try:
        run = sievedem.load_run(run_dir, allow_incomplete=True)  # complete rows of a running run too
    except sievedem.LoadError as error:
        sys.exit(f"plot_profiles.py: {error}")
    p = run.profiles
    sigma, g = scene_sigma_g(run.scene)  # W with the scene's |g|, not 9.81 whatever it is
    if p is None:
        sys.exit(f"plot_profiles.py: {run_dir}/run.h5 has no /profiles (the scene sets no output.zones)")
    t = p["time"]
    lo, up = p["zone_lower"], p["zone_upper"]
    nu = p["solid_fraction"]
    T = np.nan_to_num(p["granular_temperature"], nan=0.0)
    rows = np.where(t >= skip)[0]
    if len(rows) < blocks:
        sys.exit(f"plot_profiles.py: {run_dir}: only {len(rows)} profile rows after {skip} s: run longer or lower --skip")
    # Height above the floor in diameters: the zones start at the floor's rest height (Case 1: phase 0,
    # so also its mean), as profiles_long_term.csv's Y.
    yc = (0.5 * (lo + up) - lo[0]) / sigma
    nu_m, T_m = weighted_profiles(nu, T, rows)
    bnu, bT = zip(*(weighted_profiles(nu, T, b) for b in np.array_split(rows, blocks)))
    se = lambda x: np.nanstd(np.array(x), axis=0, ddof=1) / math.sqrt(blocks)
    return yc, nu_m, T_m, se(bnu), se(bT), t[rows[0]], t[-1], sigma, g


def peaks(yc, nu, W):
    """Per bed: y/σ of the W and ν peaks over the occupied zones (ν > 0.01), W at the lowest occupied
    zone and the largest W above it, and the top of the occupied bed."""
    occ = np.where(nu > 0.01)[0]
    kW = occ[int(np.nanargmax(W[occ]))]
    kn = occ[int(np.nanargmax(nu[occ]))]
    above = occ[1:]
    return dict(y_W_peak=yc[kW], y_nu_peak=yc[kn], W_floor=W[occ[0]],
                W_max_above=float(np.nanmax(W[above])) if len(above) else math.nan,
                nu_peak=nu[kn], y_floor=yc[occ[0]], y_top=yc[occ[-1]])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("-o", "--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
    ap.add_argument("--skip", type=float, default=0.2, help="initial transient left out, s")
    ap.add_argument("--blocks", type=int, default=8)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    replicas = []
    if os.path.exists(os.path.join(a.run_dir, "index.csv")) or os.path.exists(os.path.join(a.run_dir, "index.h5")):
        sweep = sievedem.load_sweep(a.run_dir)
        names = [str(n) for n, st in zip(sweep.table["name"], sweep.table["status"]) if str(st) == "complete"]
        if len(names) < 2:
            sys.exit(f"plot_profiles.py: {a.run_dir}: {len(names)} complete replica(s); the bars need at least 2")
        replicas = [run_profile(os.path.join(a.run_dir, "cases", n), a.skip, a.blocks) for n in names]
        yc, _, _, _, _, t0, t1, SIGMA, G = replicas[0]
        if any(len(r[0]) != len(yc) or not np.allclose(r[0], yc) for r in replicas):
            sys.exit(f"plot_profiles.py: {a.run_dir}: the replicas' zones differ")
        R = len(replicas)
        NU = np.array([r[1] for r in replicas])
        TT = np.array([r[2] for r in replicas])
        # A zone empty in one bed's whole window has no temperature there (NaN): T's mean and error are
        # over the beds that have one.
        kT = np.sum(np.isfinite(TT), axis=0)
        nu_m, T_m = NU.mean(axis=0), np.nanmean(TT, axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            nu_e, T_e = NU.std(axis=0, ddof=1) / math.sqrt(R), np.nanstd(TT, axis=0, ddof=1) / np.sqrt(kT)
        bars = f"{R} independently poured beds (bars: standard error between beds)"
    else:
        yc, nu_m, T_m, nu_e, T_e, t0, t1, SIGMA, G = run_profile(a.run_dir, a.skip, a.blocks)
        bars = f"{a.blocks} blocks of one run (bars: standard error)"
    W = np.sqrt(T_m / (SIGMA * G))
    with np.errstate(invalid="ignore", divide="ignore"):
        W_e = T_e / (2 * np.maximum(W, 1e-12) * SIGMA * G)

    occupied = nu_m > 0.01
    top = yc[occupied].max() if occupied.any() else yc.max()
    with open(os.path.join(a.out, "case1_profiles.csv"), "w") as f:
        f.write("y_over_sigma [1],depth_Y [1],solid_fraction [1],solid_fraction_se [1],T [m^2/s^2],T_se [m^2/s^2],W [1],W_se [1]\n")
        for k in range(len(yc)):
            f.write(f"{yc[k]:.3f},{top - yc[k]:.3f},{nu_m[k]:.5g},{nu_e[k]:.3g},{T_m[k]:.5g},{T_e[k]:.3g},{W[k]:.5g},{W_e[k]:.3g}\n")
    rep_csv = os.path.join(a.out, "case1_replicas.csv")
    if replicas:
        with open(rep_csv, "w") as f:
            f.write("replica [1],y_W_peak [1],y_nu_peak [1],W_floor [1],W_max_above [1],nu_peak [1],y_floor [1],y_top [1]\n")
            for i, r in enumerate(replicas):
                pk = peaks(r[0], r[1], np.sqrt(r[2] / (SIGMA * G)))
                f.write(f"{i},{pk['y_W_peak']:.3f},{pk['y_nu_peak']:.3f},{pk['W_floor']:.5g},{pk['W_max_above']:.5g},"
                        f"{pk['nu_peak']:.5g},{pk['y_floor']:.3f},{pk['y_top']:.3f}\n")
    elif os.path.exists(rep_csv):
        os.remove(rep_csv)  # a single run: no per-bed table (an old one would be read as this run's)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 5), sharey=True)
    m = occupied
    a1.errorbar(W[m], yc[m], xerr=W_e[m], fmt="o-", ms=3, capsize=2)
    a1.set_xlabel("W = √(T/(σg))")
    a1.set_ylabel("height above the floor y/σ")
    a1.set_title("Figure 3.1: granular temperature")
    a2.errorbar(nu_m[m], yc[m], xerr=nu_e[m], fmt="s-", ms=3, capsize=2, color="C1")
    a2.set_xlabel("solid fraction ν")
    a2.set_title("Figure 3.2: solid fraction")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    fig.suptitle(f"Case 1: m_t = 10, μ = 0.8, α = 1, Vn² = 3, plane floor; rows {t0:.2f}–{t1:.2f} s, {bars}",
                 fontsize=9)
    fig.tight_layout()
    png = os.path.join(a.out, "case1_profiles.png")
    fig.savefig(png, dpi=80)
    kT = int(np.nanargmax(np.where(m, T_m, np.nan)))
    knu = int(np.nanargmax(np.where(m, nu_m, np.nan)))
    print(f"wrote {png}")
    print(f"rows used: {t0:.3f} to {t1:.3f} s; {bars}; bed top ~ {top:.1f} sigma")
    print(f"T peak: y/sigma = {yc[kT]:.2f} (W = {W[kT]:.3f} +- {W_e[kT]:.3f}); W at the lowest occupied zone "
          f"{W[m][0]:.3f}, at the top {W[m][-1]:.3f}")
    print(f"solid fraction peak: y/sigma = {yc[knu]:.2f} (nu = {nu_m[knu]:.3f} +- {nu_e[knu]:.3f}) of a bed "
          f"{top:.1f} sigma high")

if __name__ == "__main__":
    main()
