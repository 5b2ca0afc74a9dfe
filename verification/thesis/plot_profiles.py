#!/usr/bin/python3
"""Case 1 (thesis section 3.2, Figures 3.1 and 3.2): long-term depth profiles of the dimensionless
granular temperature W = sqrt(T/(sigma g)) and of the solid fraction on a vibrating plane floor.

    plot_profiles.py RUN_DIR [-o FIG_DIR] [--skip SECONDS] [--blocks B]

RUN_DIR is the output of `sievedem run scenes/thesis-case1-profiles.toml`. The long-term profile is
the thesis's (3-2-1) (run.h5 read with python/sievedem): T(Y) = sum_t sum_i m_i (v_i - u)^2 / (3 sum_t sum_i m_i), i.e. the short-term rows
of run.h5 /profiles (one per output interval) averaged with the zone's mass (solid fraction) as
weight, after an initial transient of --skip seconds. Error bars: the rows are cut into B consecutive
blocks, each block gives its own weighted profile, and the bar is the standard error of the B block
values (sd/sqrt(B)). Writes FIG_DIR/case1_profiles.png and FIG_DIR/case1_profiles.csv, and prints
where T and the solid fraction peak.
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


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("-o", "--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures"))
    ap.add_argument("--skip", type=float, default=0.2, help="initial transient left out, s")
    ap.add_argument("--blocks", type=int, default=8)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    try:
        run = sievedem.load_run(a.run_dir, allow_incomplete=True)  # complete rows of a running run too
    except sievedem.LoadError as error:
        sys.exit(f"plot_profiles.py: {error}")
    p = run.profiles
    SIGMA, G = scene_sigma_g(run.scene)  # W with the scene's |g|, not 9.81 whatever it is
    if p is None:
        sys.exit(f"plot_profiles.py: {a.run_dir}/run.h5 has no /profiles (the scene sets no output.zones)")
    t = p["time"]
    lo, up = p["zone_lower"], p["zone_upper"]
    nu = p["solid_fraction"]
    T = p["granular_temperature"]
    T = np.nan_to_num(T, nan=0.0)
    rows = np.where(t >= a.skip)[0]
    if len(rows) < a.blocks:
        sys.exit(f"only {len(rows)} profile rows after {a.skip} s: run longer or lower --skip")
    # Height above the floor in diameters: the zones start at the floor's rest height (Case 1: phase 0,
    # so also its mean), as profiles_long_term.csv's Y.
    yc = (0.5 * (lo + up) - lo[0]) / SIGMA
    nu_m, T_m = weighted_profiles(nu, T, rows)
    blocks = np.array_split(rows, a.blocks)
    bnu, bT = zip(*(weighted_profiles(nu, T, b) for b in blocks))
    bnu, bT = np.array(bnu), np.array(bT)
    se = lambda x: np.nanstd(x, axis=0, ddof=1) / math.sqrt(a.blocks)
    nu_e, T_e = se(bnu), se(bT)
    W = np.sqrt(T_m / (SIGMA * G))
    with np.errstate(invalid="ignore", divide="ignore"):
        W_e = T_e / (2 * np.maximum(W, 1e-12) * SIGMA * G)

    occupied = nu_m > 0.01
    top = yc[occupied].max() if occupied.any() else yc.max()
    with open(os.path.join(a.out, "case1_profiles.csv"), "w") as f:
        f.write("y_over_sigma [1],depth_Y [1],solid_fraction [1],solid_fraction_se [1],T [m^2/s^2],T_se [m^2/s^2],W [1],W_se [1]\n")
        for k in range(len(yc)):
            f.write(f"{yc[k]:.3f},{top - yc[k]:.3f},{nu_m[k]:.5g},{nu_e[k]:.3g},{T_m[k]:.5g},{T_e[k]:.3g},{W[k]:.5g},{W_e[k]:.3g}\n")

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
    fig.suptitle(f"Case 1: m_t = 10, μ = 0.8, α = 1, Vn² = 3, plane floor; rows {t[rows[0]]:.2f}–{t[-1]:.2f} s, "
                 f"{a.blocks} blocks (bars: standard error)", fontsize=9)
    fig.tight_layout()
    png = os.path.join(a.out, "case1_profiles.png")
    fig.savefig(png, dpi=80)
    kT = int(np.nanargmax(np.where(m, T_m, np.nan)))
    knu = int(np.nanargmax(np.where(m, nu_m, np.nan)))
    print(f"wrote {png}")
    print(f"rows used: {len(rows)} ({t[rows[0]]:.3f} to {t[-1]:.3f} s); bed top ~ {top:.1f} sigma")
    print(f"T peak: y/sigma = {yc[kT]:.2f} (W = {W[kT]:.3f} +- {W_e[kT]:.3f}); W at the lowest occupied zone "
          f"{W[m][0]:.3f}, at the top {W[m][-1]:.3f}")
    print(f"solid fraction peak: y/sigma = {yc[knu]:.2f} (nu = {nu_m[knu]:.3f} +- {nu_e[knu]:.3f}) of a bed "
          f"{top:.1f} sigma high")


if __name__ == "__main__":
    main()
