#!/usr/bin/env python3
"""Cross-validation of sievedem's peer-compatible contact laws against LAMMPS (Debian's lammps,
29 Sep 2021 update 2) and against closed-form answers.

(a) Two acrylic spheres (d = 0.01 m, rho = 1200 kg/m^3), LAMMPS `pair gran/hooke/history 1.55e5 NULL
    1489.03 NULL mu 1` = sievedem normal_model "hooke" + tangential_model "history": head-on at
    +-0.25 m/s, and 45 deg oblique (relative speed 0.5 m/s) with mu = 0.8 and mu = 0.03, at
    n = t_c/dt = 20, 100, 1000. Compared: the post-collision velocities and spins.
    Tolerance: both codes are velocity Verlet on the same force law, but the dashpot makes the
    force jump at contact start and end, which makes the scheme first order in dt: each code's
    restitution error is at most about 0.2/n (LAMMPS's own worst case is 0.17/n, PEER-MEASUREMENTS),
    so two codes may differ by 2 x 0.2/n of the velocity scale v0 (and of v0/R for spins).
    Closed form: head-on e against exp(-gamma_n t_c/2) (same bound, 0.2/n); mu = 0.03 against
    rigid-body gross sliding (J_t = mu J_n): the tangential spring's short stick at the start
    adds about 1 % at mu = 0.03, so 1 % + 0.4/n.
(b) Chung & Ooi (2011), Hertz with Tsuji's dashpot and Mindlin's tangential stiffness (LAMMPS
    `pair granular hertz/material E e nu damping tsuji tangential mindlin NULL 0 mu`, the plane a
    frozen sphere of radius 1000 m with E' = 2E in its explicit pair_coeff so that E* and G* are a
    rigid plane's; sievedem a plane wall of E = 1e30 Pa):
    test 1  two glass spheres (R = 0.01 m, E = 48 GPa, nu = 0.2, rho = 2800) at +-10 m/s:
            contact time and largest overlap against Hertz (40.3 us, 274 um);
    test 2  a sphere (R = 0.1 m) on a rigid plane at 0.2 m/s, aluminium alloy (70 GPa, 0.33, 2699)
            and magnesia (380 GPa, 0.2, 4000): the same against Hertz;
    test 3  the aluminium sphere with e = 0.2 ... 1.0: rebound restitution against LAMMPS; the
            target e is printed beside it, not checked: LAMMPS's polynomial alpha(e) does not
            give e back for this dashpot (both codes: 0.2 -> 0.343, 0.8 -> 0.853);
    test 4  an alumina sphere (R = 2.55 mm, 380 GPa, 0.23, 4000, mu = 0.092, e = 0.98) at 3.9 m/s,
            5 ... 85 deg from the normal: rebound tangential velocity and spin against LAMMPS and,
            where the contact slides throughout (tan theta > 3.5 mu (1 + e)), against rigid-body
            sliding. LAMMPS pair granular puts the tangential force's arm at R - delta/2,
            sievedem at R: the spin tolerance adds delta_max/(2R).
    Tolerances: the contact time is counted in steps (+-1 step each end), the largest overlap is
    sampled at steps (relative error < (pi/n)^2/8); Hertz needs no dashpot here but Tsuji's
    polynomial leaves alpha(1) = 3e-4 (0.1 % on the overlap), so 2 dt + 0.2 % and 0.3 %.

Usage: run_peers.py --build DIR [--out DIR]. Exit status 0 when every check passes.
"""
import argparse
import math
import csv
import os
import subprocess
import sys

LMP = "/usr/bin/lmp"
ROWS = []
FAILS = []
INFO = []


def check(name, value, ref, tol, what, unit):
    """One row of peers.csv: value, reference, |difference| and tolerance, all in `unit` ("1": dimensionless)."""
    ok = abs(value - ref) <= tol
    ROWS.append((name, what, value, ref, abs(value - ref), tol, unit, "ok" if ok else "FAIL"))
    if not ok:
        FAILS.append(f"{name}: {what} = {value:.6g}, reference {ref:.6g}, |diff| {abs(value - ref):.3g} > {tol:.3g}")


def run(cmd, cwd):
    r = subprocess.run(cmd, cwd=cwd, text=True, capture_output=True)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return r.stdout


def fixed_run(dt, steps):
    """The scene tail both codes share: velocity Verlet at a fixed dt for `steps` steps."""
    return f"""[integrator]
kind = "fixed"
scheme = "velocity_verlet"
dt = {dt!r}
[run]
duration = {steps * dt!r}
"""


def sievedem_case(build, folder, name, toml):
    path = os.path.join(folder, name + ".toml")
    with open(path, "w") as f:
        f.write(toml)
    out = run([os.path.join(build, "sievedem_peer_case"), path], folder)
    res = {"particles": {}}
    for line in out.splitlines():
        p = line.split()
        if p[0] == "particle":
            res["particles"][int(p[1])] = [float(v) for v in p[2:8]]
        else:
            res[p[0]] = float(p[1])
    return res


def lammps_case(folder, name, atoms, pair, dt, steps, frozen=()):
    """atoms: (id, type, d, rho, x, y, z, vx, vy, vz); returns contact time, max overlap, finals."""
    data = os.path.join(folder, name + ".data")
    lo, hi = (-2100.0, 2100.0) if frozen else (-0.5, 0.5)  # the plane is a sphere of radius 1000 m
    with open(data, "w") as f:
        f.write(f"{name}\n\n{len(atoms)} atoms\n2 atom types\n\n")
        f.write(f"{lo} {hi} xlo xhi\n{lo} {hi} ylo yhi\n{lo} {hi} zlo zhi\n\nAtoms # sphere\n\n")
        for a in atoms:
            f.write(f"{a[0]} {a[1]} {a[2]!r} {a[3]!r} {a[4]!r} {a[5]!r} {a[6]!r}\n")
        f.write("\nVelocities\n\n")
        for a in atoms:
            f.write(f"{a[0]} {a[7]!r} {a[8]!r} {a[9]!r} 0 0 0\n")
    r1, r2 = atoms[0][2] / 2, atoms[1][2] / 2
    freeze = "group wall id " + " ".join(str(i) for i in frozen) + "\nfix hold wall freeze\n" if frozen else ""
    mobile = "group mobile id " + " ".join(str(a[0]) for a in atoms if a[0] not in frozen)
    inp = os.path.join(folder, name + ".in")
    with open(inp, "w") as f:
        f.write(f"""units si
atom_style sphere
atom_modify map array sort 0 0
boundary f f f
comm_modify vel yes
read_data {data}
{mobile}
{pair}
neighbor 0.001 bin
neigh_modify delay 0 every 1 check yes
timestep {dt!r}
fix integrate mobile nve/sphere
{freeze}variable ov equal {r1 + r2!r}-sqrt((x[1]-x[2])^2+(y[1]-y[2])^2+(z[1]-z[2])^2)
fix track all print 1 "${{ov}}" file {name}.ov screen no
thermo 0
run {steps}
write_dump mobile custom {name}.final id vx vy vz omegax omegay omegaz modify format float %.17g
""")
    run([LMP, "-in", inp, "-log", "none", "-nocite", "-screen", "none"], folder)
    ov = [float(l) for l in open(os.path.join(folder, name + ".ov")) if l.strip() and not l.startswith("#")]
    finals = {}
    lines = open(os.path.join(folder, name + ".final")).read().splitlines()
    i = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS"))) + 1
    for l in lines[i:]:
        p = l.split()
        finals[int(p[0]) - 1] = [float(v) for v in p[1:7]]
    return {"contact_time": dt * sum(1 for o in ov if o > 0), "max_overlap": max(ov), "particles": finals}


def particle(id_, mat, d, pos, vel):
    return (f"[[particle]]\nid = {id_}\nmaterial = \"{mat}\"\ndiameter = {d!r}\nposition = [{pos[0]!r}, {pos[1]!r}, "
            f"{pos[2]!r}]\nvelocity = [{vel[0]!r}, {vel[1]!r}, {vel[2]!r}]\n")


# ---------------------------------------------------------------------------------------------
# (a) hooke/history, two spheres

D, RHO, KN, GN = 0.01, 1200.0, 1.55e5, 1489.03
M = RHO * math.pi * D**3 / 6


def hooke_tc(m_eff):
    return math.pi / math.sqrt(KN / m_eff - 0.25 * GN * GN)


def case_a(build, folder):
    tc = hooke_tc(M / 2)
    e_exact = math.exp(-0.5 * GN * tc)
    v0 = 0.5
    s = math.sqrt(0.5)
    kinds = [("head-on", 0.8, (0.25, 0.0)), ("oblique45 mu0.8", 0.8, (0.25 * s * 2 * s, 0.25 * s * 2 * s)),
             ("oblique45 mu0.03", 0.03, (0.25 * s * 2 * s, 0.25 * s * 2 * s))]
    for n in (20, 100, 1000):
        dt = tc / n
        gap = 1e-5
        steps = int(math.ceil((gap / 0.35 + 2.0 * tc) / dt)) + 5
        for kind, mu, (vx, vy) in kinds:
            name = f"a_{kind.replace(' ', '_')}_n{n}"
            toml = f"""[[material]]
name = "acrylic"
density = {RHO}
normal_model = "hooke"
stiffness = {KN}
gamma_n = {GN}
tangential_model = "history"
tangential_stiffness_ratio = {2 / 7!r}
gamma_t = {GN / 2!r}
dampflag = 1
friction = {mu}
{particle(0, "acrylic", D, (-(D + gap) / 2, 0, 0), (vx, vy, 0))}{particle(1, "acrylic", D, ((D + gap) / 2, 0, 0), (-vx, -vy, 0))}
{fixed_run(dt, steps)}"""
            sd = sievedem_case(build, folder, name, toml)
            atoms = [(1, 1, D, RHO, -(D + gap) / 2, 0.0, 0.0, vx, vy, 0.0), (2, 1, D, RHO, (D + gap) / 2, 0.0, 0.0, -vx, -vy, 0.0)]
            lm = lammps_case(folder, name, atoms, f"pair_style gran/hooke/history {KN} NULL {GN} NULL {mu} 1\npair_coeff * *",
                             dt, steps)
            tol = 0.4 / n
            a, b = sd["particles"][0], lm["particles"][0]
            dv = max(abs(a[c] - b[c]) for c in range(3)) / v0
            dw = max(abs(a[c] - b[c]) for c in range(3, 6)) / (v0 / (D / 2))
            check(name, dv, 0.0, tol, "max |dv| sievedem-LAMMPS / v0", "1")
            check(name, dw, 0.0, tol, "max |dw| sievedem-LAMMPS / (v0/R)", "1")
            if kind == "head-on":
                e = (sd["particles"][1][0] - sd["particles"][0][0]) / v0
                check(name, e, e_exact, 0.2 / n, "restitution vs exp(-gamma_n t_c/2)", "1")
            if kind == "oblique45 mu0.03":
                vn = 2 * vx  # relative normal approach speed (x), tangential the same (y)
                e = (sd["particles"][1][0] - sd["particles"][0][0]) / vn
                dvt = mu * (1 + e) * vn / 2          # each sphere, J_t = mu J_n, J_n = m*(1+e)vn
                dw_rb = 1.25 * mu * (1 + e) * vn / (D / 2)
                check(name, sd["particles"][0][1], vy - dvt, (0.01 + 0.4 / n) * vy, "v_t' vs rigid-body sliding", "m/s")
                check(name, abs(sd["particles"][0][5]), dw_rb, (0.01 + 0.4 / n) * dw_rb, "|spin| vs rigid-body sliding", "rad/s")
            if kind == "oblique45 mu0.8" and n == 100:
                print(f"  {name}: v_t'/v_t = {sd['particles'][0][1] / vy:.4f} (LAMMPS {lm['particles'][0][1] / vy:.4f}), "
                      f"spin {abs(sd['particles'][0][5]):.3f} rad/s (LAMMPS {abs(lm['particles'][0][5]):.3f})")


# ---------------------------------------------------------------------------------------------
# (b) Chung & Ooi with Hertz-Mindlin

def hertz(e_eff, r_eff, m_eff, v0):
    dmax = (15 * m_eff * v0 * v0 / (16 * e_eff * math.sqrt(r_eff))) ** 0.4
    integral = 0.4 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)
    return 2 * integral * dmax / v0, dmax


def hertz_material(name, rho, E, nu, e, mu):
    tm = "mindlin" if mu > 0 else "none"
    return f"""[[material]]
name = "{name}"
density = {rho}
normal_model = "hertz"
youngs_modulus = {E!r}
poisson_ratio = {nu}
restitution = {e}
tangential_model = "{tm}"
friction = {mu}
"""


def lammps_granular(E, nu, e, mu, wall):
    t = f"tangential mindlin NULL 0.0 {mu}" if mu > 0 else "tangential linear_nohistory 0.0 0.0"
    s = f"pair_style granular\npair_coeff 1 1 hertz/material {E!r} {e} {nu} damping tsuji {t}\n"
    s += f"pair_coeff 2 2 hertz/material {E!r} {e} {nu} damping tsuji {t}\n"
    # explicit 1-2: E' = 2E makes LAMMPS's E* = E'/(2(1-nu^2)) and 8G* those of a rigid plane
    s += f"pair_coeff 1 2 hertz/material {2 * E if wall else E!r} {e} {nu} damping tsuji {t}"
    return s


def plane_case(build, folder, name, R, rho, E, nu, e, mu, speed, theta_deg, n_steps_tc):
    m = rho * 4 / 3 * math.pi * R**3
    vn, vt = speed * math.cos(math.radians(theta_deg)), speed * math.sin(math.radians(theta_deg))
    tc, dmax = hertz(E / (1 - nu * nu), R, m, vn)
    dt = hertz(E / (1 - nu * nu), R, m, speed)[0] / n_steps_tc
    gap = 1e-4 * R
    steps = int(math.ceil((gap / vn + 1.6 * tc) / dt)) + 5
    toml = hertz_material("s", rho, E, nu, e, mu) + hertz_material("plane", rho, 1e30, nu, e, mu) + f"""
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "plane"
{particle(0, "s", 2 * R, (0, R + gap, 0), (vt, -vn, 0))}
{fixed_run(dt, steps)}"""
    sd = sievedem_case(build, folder, name, toml)
    big = 1000.0
    atoms = [(1, 1, 2 * R, rho, 0.0, R + gap, 0.0, vt, -vn, 0.0), (2, 2, 2 * big, rho, 0.0, -big, 0.0, 0.0, 0.0, 0.0)]
    lm = lammps_case(folder, name, atoms, lammps_granular(E, nu, e, mu, True), dt, steps, frozen=(2,))
    return sd, lm, tc, dmax, dt, vn, vt


def case_b(build, folder):
    # test 1: two glass spheres
    R, rho, E, nu = 0.01, 2800.0, 4.8e10, 0.2
    m = rho * 4 / 3 * math.pi * R**3
    tc, dmax = hertz(E / (2 * (1 - nu * nu)), R / 2, m / 2, 20.0)
    print(f"  test 1 analytic: t_c = {tc * 1e6:.2f} us, delta_max = {dmax * 1e6:.1f} um")
    dt = tc / 400
    gap = 1e-6
    steps = int(math.ceil((gap / 20 + 1.6 * tc) / dt)) + 5
    toml = hertz_material("glass", rho, E, nu, 1.0, 0.0) + particle(0, "glass", 2 * R, (-(2 * R + gap) / 2, 0, 0), (10, 0, 0)) + \
        particle(1, "glass", 2 * R, ((2 * R + gap) / 2, 0, 0), (-10, 0, 0)) + \
        f"[integrator]\nkind = \"fixed\"\nscheme = \"velocity_verlet\"\ndt = {dt!r}\n[run]\nduration = {steps * dt!r}\n"
    sd = sievedem_case(build, folder, "b_test1", toml)
    atoms = [(1, 1, 2 * R, rho, -(2 * R + gap) / 2, 0.0, 0.0, 10.0, 0.0, 0.0), (2, 1, 2 * R, rho, (2 * R + gap) / 2, 0.0, 0.0, -10.0, 0.0, 0.0)]
    lm = lammps_case(folder, "b_test1", atoms, lammps_granular(E, nu, 1.0, 0.0, False), dt, steps)
    for code, r in (("sievedem", sd), ("LAMMPS", lm)):
        check(f"b_test1 {code}", r["contact_time"], tc, 2 * dt + 2e-3 * tc, "contact time vs Hertz", "s")
        check(f"b_test1 {code}", r["max_overlap"], dmax, 3e-3 * dmax, "max overlap vs Hertz", "m")
    check("b_test1", sd["particles"][0][0], lm["particles"][0][0], 1e-3 * 10, "rebound velocity sievedem vs LAMMPS", "m/s")

    # test 2: rigid plane, Al alloy and MgO
    for label, E2, nu2, rho2 in (("Al alloy", 7.0e10, 0.33, 2699.0), ("MgO", 3.8e11, 0.2, 4000.0)):
        sd, lm, tc, dmax, dt, vn, _ = plane_case(build, folder, f"b_test2_{label.split()[0]}", 0.1, rho2, E2, nu2, 1.0, 0.0,
                                                 0.2, 0.0, 400)
        print(f"  test 2 {label} analytic: t_c = {tc * 1e6:.2f} us, delta_max = {dmax * 1e6:.2f} um")
        for code, r in (("sievedem", sd), ("LAMMPS", lm)):
            check(f"b_test2 {label} {code}", r["contact_time"], tc, 2 * dt + 2e-3 * tc, "contact time vs Hertz", "s")
            check(f"b_test2 {label} {code}", r["max_overlap"], dmax, 3e-3 * dmax, "max overlap vs Hertz", "m")

    # test 3: restitution
    for e in (0.2, 0.4, 0.6, 0.8, 1.0):
        sd, lm, tc, dmax, dt, vn, _ = plane_case(build, folder, f"b_test3_e{e}", 0.1, 2699.0, 7.0e10, 0.33, e, 0.0, 0.2, 0.0, 400)
        es, el = sd["particles"][0][1] / vn, lm["particles"][0][1] / vn
        check(f"b_test3 e={e}", es, el, 0.4 / 400, "rebound e sievedem vs LAMMPS", "1")
        INFO.append((f"b_test3 e={e}", "rebound e with LAMMPS's alpha(e) (info: not the target)", es, e))

    # test 4: oblique impacts
    R, rho, E, nu, mu, e, v = 0.00255, 4000.0, 3.8e11, 0.23, 0.092, 0.98, 3.9
    print("  test 4 (alumina, 3.9 m/s): theta, v_t'/v_t sievedem / LAMMPS, spin (rad/s) sievedem / LAMMPS")
    for theta in (5, 15, 25, 35, 45, 55, 65, 75, 85):
        sd, lm, tc, dmax, dt, vn, vt = plane_case(build, folder, f"b_test4_{theta}", R, rho, E, nu, e, mu, v, theta, 400)
        a, b = sd["particles"][0], lm["particles"][0]
        print(f"    {theta:2d} deg: {a[0] / vt:.4f} / {b[0] / vt:.4f}, {a[5]:.2f} / {b[5]:.2f}")
        # LAMMPS pair granular applies the tangential force at R - delta/2 (its dist_to_contact);
        # sievedem, like gran/hooke/history, at R: spins differ by up to delta_max/(2R), which
        # the contact point's velocity feeds back into v_t while it sticks.
        arm = sd["max_overlap"] / (2 * R)
        check(f"b_test4 {theta}deg", a[0] / vt, b[0] / vt, (0.4 / 400 + 2 * arm) * v / vt, "v_t'/v_t sievedem vs LAMMPS", "1")
        check(f"b_test4 {theta}deg", a[5] * R / v, b[5] * R / v, 0.4 / 400 + 1.5 * arm * abs(b[5]) * R / v,
              "spin R/v sievedem vs LAMMPS", "1")
        en = a[1] / vn
        if math.tan(math.radians(theta)) > 3.5 * mu * (1 + en):
            check(f"b_test4 {theta}deg", a[0], vt - mu * (1 + en) * vn, 0.01 * vt, "v_t' vs rigid-body sliding", "m/s")
            check(f"b_test4 {theta}deg", abs(a[5]), 2.5 * mu * (1 + en) * vn / R, 0.01 * 2.5 * mu * (1 + en) * vn / R,
                  "|spin| vs rigid-body sliding", "rad/s")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--out", default="peers-out")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    folder = os.path.abspath(a.out)
    print("(a) two spheres, hooke/history vs LAMMPS gran/hooke/history")
    case_a(os.path.abspath(a.build), folder)
    print("(b) Chung & Ooi (2011) tests 1-4, Hertz-Mindlin (Tsuji) vs LAMMPS granular and Hertz")
    case_b(os.path.abspath(a.build), folder)
    # The one long-format table (README, "Outputs"): one row per check, mixed quantities, so the
    # numeric columns are in the row's `unit` ("[see unit]").
    with open(os.path.join(folder, "peers.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["case [text]", "quantity [text]", "value [see unit]", "reference [see unit]", "abs_diff [see unit]",
                    "tolerance [see unit]", "unit [text]", "result [text]"])
        for r in ROWS:
            w.writerow([r[0], r[1], f"{r[2]:.10g}", f"{r[3]:.10g}", f"{r[4]:.3g}", f"{r[5]:.3g}", r[6], r[7]])
    print()
    print("| case | quantity | value | reference | abs diff | tolerance | unit | |")
    print("|---|---|---|---|---|---|---|---|")
    for r in ROWS:
        print(f"| {r[0]} | {r[1]} | {r[2]:.6g} | {r[3]:.6g} | {r[4]:.2g} | {r[5]:.2g} | {r[6]} | {r[7]} |")
    for r in INFO:
        print(f"| {r[0]} | {r[1]} | {r[2]:.6g} | {r[3]:.6g} | {abs(r[2] - r[3]):.2g} | - | 1 | info |")
    print(f"\n{len(ROWS) - len(FAILS)} of {len(ROWS)} checks pass; table in {folder}/peers.csv")
    for f in FAILS:
        print("FAIL " + f)
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main())
