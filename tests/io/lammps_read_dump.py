#!/usr/bin/env python3
"""Long test: LAMMPS's own read_dump reads sievedem's dump back (issue 17, item 9).

    lammps_read_dump.py SIEVEDEM_BINARY WORK_DIR

Runs the default scene (sieve: pp ff pp, 16 + spheres) for a few snapshots with output.dump =
"single", then, for each frame, has Debian's LAMMPS (`lmp`, 29 Sep 2021) read it with
`read_dump FILE STEP x y z vx vy vz box yes add keep` and write it again with write_dump at %.17g,
and compares what LAMMPS holds with run.h5's snapshot: ids (+ 1) and types (material + 1), positions and
velocities exactly (a double printed at 17 significant digits reads back to itself), the box's
boundary flags and the periodic axes' bounds. LAMMPS does not read radius (read_dump has no such
field); the unit test python/tests/test_outputs.py checks it. Exit 1 naming what differs, and also
when lmp is missing: a long test that cannot run must not pass.
"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np


def fail(message):
    print(f"lammps_read_dump: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def frames_of(path):
    with open(path, encoding="ascii") as f:
        lines = f.read().splitlines()
    frames, i = [], 0
    while i < len(lines):
        if lines[i] != "ITEM: TIMESTEP":
            fail(f"{path}: line {i + 1} is {lines[i]!r}, not ITEM: TIMESTEP")
        n = int(lines[i + 3])
        frames.append({"step": int(lines[i + 1]), "bounds": lines[i + 4], "text": "\n".join(lines[i:i + 9 + n]) + "\n",
                       "box": [tuple(map(float, lines[i + 5 + k].split())) for k in range(3)],
                       "atoms": np.array([[float(v) for v in ln.split()] for ln in lines[i + 9:i + 9 + n]]).reshape(n, -1)})
        i += 9 + n
    return frames


def main():
    if len(sys.argv) != 3:
        fail("usage: lammps_read_dump.py SIEVEDEM_BINARY WORK_DIR")
    binary, work = sys.argv[1], sys.argv[2]
    lmp = shutil.which("lmp")
    if lmp is None:
        fail("`lmp` (Debian's lammps package) is not on PATH: install it (apt-get install lammps)")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    run = os.path.join(work, "run")
    done = subprocess.run([binary, "run", os.path.join(src, "scenes", "thesis-sieve.toml"), "--set", "run.duration=0.01",
                           "--set", "output.interval=0.002", "--set", "output.snapshot_interval=0.005",
                           "--set", 'output.dump="single"', "-o", run, "--no-plot", "--progress", "none"],
                          capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        fail(f"sievedem run exited {done.returncode}: {done.stderr}")
    frames = frames_of(os.path.join(run, "dump.lammpstrj"))
    with h5py.File(os.path.join(run, "run.h5"), "r", locking=False) as h5:
        names = sorted(h5["snapshots"])
        if len(frames) != len(names) or len(frames) < 2:
            fail(f"{len(frames)} dump frames for {len(names)} snapshots")
        for k, (frame, name) in enumerate(zip(frames, names)):
            g = h5["snapshots"][name]
            flags = frame["bounds"].split()[3:]
            boundary = " ".join("p" if f == "pp" else "f" for f in flags)
            ntypes = int(frame["atoms"][:, 1].max())
            d = os.path.join(work, f"frame{k}")
            os.makedirs(d)
            with open(os.path.join(d, "in.dump"), "w", encoding="ascii") as f:
                f.write(frame["text"])
            with open(os.path.join(d, "in.lmp"), "w", encoding="ascii") as f:
                f.write(f"units si\natom_style sphere\nboundary {boundary}\nregion box block 0 1 0 1 0 1\n"
                        f"create_box {ntypes} box\n"
                        f"read_dump in.dump {frame['step']} x y z vx vy vz box yes add keep\n"
                        "write_dump all custom out.dump id type x y z vx vy vz modify format float %.17g sort id\n")
            r = subprocess.run([lmp, "-in", "in.lmp", "-log", "none", "-screen", "lmp.out"], cwd=d,
                               capture_output=True, text=True, timeout=300)
            if r.returncode != 0 or not os.path.exists(os.path.join(d, "out.dump")):
                fail(f"frame {k}: lmp exited {r.returncode}; see {d}/lmp.out")
            back = frames_of(os.path.join(d, "out.dump"))[0]
            if back["step"] != frame["step"] or back["step"] != int(g.attrs["step"]):
                fail(f"frame {k}: step {back['step']} read back, {frame['step']} written, {int(g.attrs['step'])} in run.h5")
            if back["bounds"] != frame["bounds"]:
                fail(f"frame {k}: LAMMPS's {back['bounds']!r}, the dump's {frame['bounds']!r}")
            a = back["atoms"]  # sorted by id; run.h5's order is the run's
            order = np.argsort(g["id"][...])
            checks = {"id": (a[:, 0].astype(np.int64), g["id"][...][order] + 1),  # LAMMPS ids from 1
                      "type": (a[:, 1].astype(np.int64), g["material"][...][order] + 1),
                      "position": (a[:, 2:5], g["position"][...][order]),
                      "velocity": (a[:, 5:8], g["velocity"][...][order])}
            # LAMMPS maps a position outside the periodic cell back into it (sievedem wraps positions
            # at neighbour-list rebuilds only, as LAMMPS does itself): on a periodic axis the two
            # differ by a whole number k of cell lengths L, to the rounding of x ± kL, half an ulp of
            # the result (<= L): allowed 2 eps L.
            lammps_x, ours_x = checks.pop("position")
            for axis, flag in enumerate(flags):
                d = lammps_x[:, axis] - ours_x[:, axis]
                if flag == "pp":
                    L = frame["box"][axis][1] - frame["box"][axis][0]
                    d = d - L * np.round(d / L)
                    bad = np.abs(d) > 2 * np.finfo(float).eps * L
                else:
                    bad = d != 0
                if bad.any():
                    fail(f"frame {k}: position axis {axis} read back by LAMMPS differs from run.h5 "
                         f"(max |diff| {np.max(np.abs(d))} m, {int(bad.sum())} atoms)")
            for what, (lammps, ours) in checks.items():
                if lammps.shape != ours.shape or not np.array_equal(lammps, ours):
                    diff = np.max(np.abs(lammps - ours)) if lammps.shape == ours.shape else "shape"
                    fail(f"frame {k}: {what} read back by LAMMPS differs from run.h5 (max |diff| {diff})")
            for axis, flag in enumerate(flags):
                if flag == "pp" and back["box"][axis] != frame["box"][axis]:
                    fail(f"frame {k}: periodic axis {axis} bounds {back['box'][axis]} != {frame['box'][axis]}")
            print(f"frame {k} (step {frame['step']}): {len(a)} atoms, ids, types, x, v equal; {frame['bounds']}")
    print(f"lammps_read_dump: PASS ({len(frames)} frames read back by {lmp})")


if __name__ == "__main__":
    main()
