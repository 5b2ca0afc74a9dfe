"""The output conventions (issue 17, item 7) and the viewer files (item 9), on outputs this test
makes with the sievedem binary (SIEVEDEM_BINARY, as test_load.py):

- every CSV the program writes parses strictly: the first row is the header, every name is
  "name [unit]" (dimensionless "[1]"), no line starts with '#', every other row has the header's
  width and numbers in the numeric columns; the same names (and units) as the HDF5 datasets where
  both hold a quantity;
- the LAMMPS dump (output.dump) holds each run.h5 snapshot: the step, ids (+ 1), positions, velocities
  exactly (shortest round-trip text), radius = diameter / 2 exactly, type = material + 1;
- run.xdmf names three temporal collections (particles, bumps, floor) whose grids point at
  datasets of run.h5 with the stated sizes.
"""
import json
import os
import re
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from csv_convention import every_csv, strict_csv

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = os.path.join(SOURCE, "scenes")
BINARY = os.environ.get("SIEVEDEM_BINARY")

pytestmark = pytest.mark.skipif(
    not BINARY, reason="SIEVEDEM_BINARY is unset: point it at the sievedem binary (CTest's python.load does)")


def sievedem_cli(*args):
    done = subprocess.run([BINARY, *args], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{' '.join(args)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"


QUIET = ("--no-plot", "--progress", "none")


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """Folders of: the default scene (sieve, zones, dump per snapshot), the two-sphere scene (dump in
    one file), the Case 1 scene (plane floor, pour + shake) cut short, a compare and a sweep."""
    out = tmp_path_factory.mktemp("sievedem-outputs")
    d = {k: str(out / k) for k in ("default", "two", "case1", "sweep")}
    sievedem_cli("run", os.path.join(SCENES, "thesis-sieve.toml"), "--set", "run.duration=0.01",
                 "--set", "output.interval=0.002", "--set", "output.snapshot_interval=0.005",
                 "--set", 'output.dump="per_snapshot"', "-o", d["default"], *QUIET)
    sievedem_cli("run", os.path.join(SCENES, "two-sphere.toml"), "--set", 'output.dump="single"',
                 "-o", d["two"], *QUIET)
    sievedem_cli("run", os.path.join(SCENES, "thesis-case1-profiles.toml"), "--set", "pour.count=40",
                 "--set", "pour.max_time=0.3", "--set", "run.duration=0.01", "--set", "output.interval=0.002",
                 "-o", d["case1"], *QUIET)
    sievedem_cli("compare", os.path.join(d["default"], "run.h5"), "-o", str(out / "compare"), "--no-plot")
    d["compare"] = str(out / "compare")
    sievedem_cli("sweep", os.path.join(SCENES, "sweeps", "ci-two-case.toml"), "-o", d["sweep"], "-j", "1")
    return d


def test_every_csv_the_program_writes_is_strict(outputs):
    seen = set()
    for folder in outputs.values():
        for path in every_csv(folder):
            strict_csv(path)
            seen.add(os.path.basename(path))
    # the inventory (README, "Outputs"): a file missing here is not checked
    assert {"series.csv", "final.csv", "profiles_long_term.csv", "packing.csv", "compare.csv",
            "index.csv"} <= seen, seen


def test_committed_packing_is_strict():
    names, units, columns = strict_csv(os.path.join(SCENES, "thesis-sieve-packing.csv"))
    assert names[:2] == ["id", "diameter"] and units["diameter"] == "m"


def test_csv_names_are_the_hdf5_names(outputs):
    import h5py
    for key in ("default", "case1"):
        folder = outputs[key]
        with h5py.File(os.path.join(folder, "run.h5"), "r", locking=False) as h5:
            names, units, columns = strict_csv(os.path.join(folder, "series.csv"))
            assert names == list(h5["series"].keys()) or set(names) == set(h5["series"].keys())
            for n in names:
                assert h5["series"][n].attrs["unit"] == units[n], n
                np.testing.assert_array_equal(h5["series"][n][...], columns[n], err_msg=n)
            names, units, columns = strict_csv(os.path.join(folder, "profiles_long_term.csv"))
            shared = [n for n in names if n in h5["profiles"]]
            assert {"zone_lower", "zone_upper", "solid_fraction", "granular_temperature", "W"} <= set(shared)
            for n in shared:
                assert h5["profiles"][n].attrs["unit"] == units[n], n
            np.testing.assert_array_equal(h5["profiles"]["zone_lower"][...], columns["zone_lower"])
            # final.csv and the last snapshot: the same names, diameter not radius
            last = h5["snapshots"][sorted(h5["snapshots"])[-1]]
            names, units, columns = strict_csv(os.path.join(folder, "final.csv"))
            for n in ("id", "diameter"):
                assert n in last, n
            assert "radius" not in last and "radius" not in names
            assert last["diameter"].attrs["unit"] == units["diameter"] == "m"
            order = np.argsort(last["id"][...])
            np.testing.assert_array_equal(np.sort(columns["id"]), last["id"][...][order])
            np.testing.assert_array_equal(columns["diameter"][np.argsort(columns["id"])], last["diameter"][...][order])
            # groups carry `unit` as datasets do, never `time_unit`
            def no_time_unit(name, obj):
                assert "time_unit" not in obj.attrs, name
                if "units" in obj.attrs:
                    raise AssertionError(f"{name}: attribute units, not unit")
            h5.visititems(no_time_unit)
            assert last.attrs["unit"] == "s"
    with h5py.File(os.path.join(outputs["sweep"], "index.h5"), "r", locking=False) as h5:
        names, units, columns = strict_csv(os.path.join(outputs["sweep"], "index.csv"))
        def same_unit(name, obj):
            if isinstance(obj, h5py.Dataset) and "unit" in obj.attrs:
                leaf = name.rsplit("/", 1)[-1]
                if leaf in units:
                    assert obj.attrs["unit"] == units[leaf], name
            assert "units" not in obj.attrs, name
        h5.visititems(same_unit)


def test_case1_zone_coordinate_counts_from_the_floor(outputs):
    """Y = (zone centre − mean floor height)/σ: the floor is at y = 0 and its motion (α = 1,
    phase 0) has mean 0, so the lowest zone of one diameter reads 0.5 and Y rises by 1 a zone."""
    names, units, c = strict_csv(os.path.join(outputs["case1"], "profiles_long_term.csv"))
    assert units["Y"] == "1"
    sigma = 0.01
    np.testing.assert_allclose(c["Y"], 0.5 * (c["zone_lower"] + c["zone_upper"]) / sigma, rtol=1e-12)
    assert c["Y"][0] == pytest.approx(0.5, rel=1e-12)
    assert np.all(np.diff(c["Y"]) > 0)
    # W = √(T/(σ|g|)) with the scene's |g| = 9.81
    T = c["granular_temperature"]
    ok = np.isfinite(T) & (T > 0)
    np.testing.assert_allclose(c["W"][ok], np.sqrt(T[ok] / (sigma * 9.81)), rtol=1e-12)


def test_compare_parameters_moved_to_json(outputs):
    with open(os.path.join(outputs["compare"], "compare.json"), encoding="utf-8") as f:
        meta = json.load(f)
    assert meta["run"].endswith("run.h5") and meta["sigma [m]"] == pytest.approx(0.01)
    assert "ratio [1]" in meta and "zone" in meta
    # numpy's genfromtxt(names=True) reads the table as it is (it failed on the comment lines)
    table = np.genfromtxt(os.path.join(outputs["compare"], "compare.csv"), delimiter=",", names=True)
    assert len(table) >= 2


def read_dump(path):
    """-> list of frames {step, n, bounds, box, columns, atoms (n x 9 float array)}, parsed here."""
    frames = []
    with open(path, encoding="ascii") as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        assert lines[i] == "ITEM: TIMESTEP", (path, i, lines[i])
        step = int(lines[i + 1])
        assert lines[i + 2] == "ITEM: NUMBER OF ATOMS"
        n = int(lines[i + 3])
        bounds = lines[i + 4]
        box = [tuple(map(float, lines[i + 5 + k].split())) for k in range(3)]
        assert lines[i + 8] == "ITEM: ATOMS id type x y z vx vy vz radius"
        atoms = np.array([[float(v) for v in line.split()] for line in lines[i + 9:i + 9 + n]]).reshape(n, 9)
        frames.append({"step": step, "n": n, "bounds": bounds, "box": box, "atoms": atoms})
        i += 9 + n
    return frames


def check_frames_against_snapshots(frames, run_file, bounds):
    import h5py
    with h5py.File(run_file, "r", locking=False) as h5:
        names = sorted(h5["snapshots"])
        assert len(frames) == len(names) >= 2
        for frame, name in zip(frames, names):
            g = h5["snapshots"][name]
            assert frame["bounds"] == bounds
            assert frame["step"] == int(g.attrs["step"]) >= 0
            a = frame["atoms"]
            assert frame["n"] == len(g["id"])
            np.testing.assert_array_equal(a[:, 0].astype(np.int64), g["id"][...] + 1)  # LAMMPS ids from 1
            np.testing.assert_array_equal(a[:, 1].astype(np.int64), g["material"][...] + 1)
            np.testing.assert_array_equal(a[:, 2:5], g["position"][...])  # exact: shortest round-trip text
            np.testing.assert_array_equal(a[:, 5:8], g["velocity"][...])
            np.testing.assert_array_equal(a[:, 8], g["diameter"][...] / 2)
            flags = frame["bounds"].split()[3:]
            for k in range(3):  # every sphere whole inside the fixed bounds (periodic: positions as run.h5's,
                if flags[k] == "pp":  # wrapped at neighbour rebuilds only, as LAMMPS's own dumps)
                    continue
                lo, hi = frame["box"][k]
                assert np.all(a[:, 2 + k] - a[:, 8] >= lo) and np.all(a[:, 2 + k] + a[:, 8] <= hi)
        steps = [f["step"] for f in frames]
        assert steps == sorted(steps) and steps[-1] > 0


def test_dump_per_snapshot_matches_run_h5(outputs):
    folder = os.path.join(outputs["default"], "dump")
    files = sorted(os.listdir(folder))
    assert files and all(re.fullmatch(r"\d{6}\.lammpstrj", f) for f in files), files
    frames = [read_dump(os.path.join(folder, f))[0] for f in files]
    check_frames_against_snapshots(frames, os.path.join(outputs["default"], "run.h5"), "ITEM: BOX BOUNDS pp ff pp")
    assert not os.path.exists(os.path.join(outputs["default"], "dump.lammpstrj"))


def test_dump_single_matches_run_h5(outputs):
    frames = read_dump(os.path.join(outputs["two"], "dump.lammpstrj"))
    check_frames_against_snapshots(frames, os.path.join(outputs["two"], "run.h5"), "ITEM: BOX BOUNDS ff ff ff")


def test_xdmf_has_particles_bumps_and_floor(outputs):
    import h5py
    folder = outputs["default"]
    root = ET.parse(os.path.join(folder, "run.xdmf")).getroot()
    collections = root.find("Domain").findall("Grid")
    assert [c.get("Name") for c in collections] == ["particles", "bumps", "floor"]
    with h5py.File(os.path.join(folder, "run.h5"), "r", locking=False) as h5:
        n_snap = len(h5["snapshots"])
        for c in collections:
            assert c.get("CollectionType") == "Temporal"
            grids = c.findall("Grid")
            assert len(grids) == n_snap
            for g in grids:
                for item in g.iter("DataItem"):
                    if item.get("Format") == "XML":  # the floor quad's connectivity, inline
                        assert item.text.split() == ["0", "1", "2", "3"]
                        continue
                    file, dataset = item.text.split(":")
                    assert file == "run.h5"
                    dims = tuple(int(v) for v in item.get("Dimensions").split())
                    assert h5[dataset].shape == dims, dataset
        first = h5["snapshots"][sorted(h5["snapshots"])[0]]
        last = h5["snapshots"][sorted(h5["snapshots"])[-1]]
        # the scene's 4 x 4 mesh, bumps of db2 = √2·S − S2 (S = 0.01 m, S2 = 0.0108 m), moving with the
        # floor (the series' floor_y); the floor quad spans the 0.04 m cell
        assert first["bumps/position"].shape == (16, 3)
        np.testing.assert_allclose(first["bumps/diameter"][...], np.sqrt(2) * 0.01 - 0.0108, rtol=1e-12)
        corners = first["floor/position"][...]
        np.testing.assert_allclose(np.ptp(corners[:, 0]), 0.04, rtol=1e-12)
        np.testing.assert_allclose(np.ptp(corners[:, 2]), 0.04, rtol=1e-12)
        floor_y = h5["series"]["floor_y"][...]
        t = h5["series"]["time"][...]
        for s in (first, last):
            y = float(np.interp(s.attrs["time"], t, floor_y))
            np.testing.assert_allclose(s["bumps/position"][:, 1], y, rtol=0, atol=1e-12)
            np.testing.assert_allclose(s["floor/position"][:, 1], y, rtol=0, atol=1e-12)
