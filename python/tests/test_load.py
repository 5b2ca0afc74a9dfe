"""sievedem.load_run / load_sweep on outputs this test makes with the sievedem binary.

The binary's path comes from SIEVEDEM_BINARY (CTest's python.load sets it); without it every test
is skipped. Expected values come from what the C++ code wrote beside run.h5 (series.csv,
summary.json, index.csv), from the scene files, or from identities, never from the loader.
"""
import json
import math
import os
import shutil
import subprocess

import numpy as np
import pytest

import sievedem

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = os.path.join(SOURCE, "scenes")
BINARY = os.environ.get("SIEVEDEM_BINARY")

pytestmark = pytest.mark.skipif(
    not BINARY, reason="SIEVEDEM_BINARY is unset: point it at the sievedem binary (CTest's python.load does)")


def sievedem_cli(*args):
    done = subprocess.run([BINARY, *args], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{' '.join(args)} exited {done.returncode}:\n{done.stdout}\n{done.stderr}"


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return tmp_path_factory.mktemp("sievedem-load")


@pytest.fixture(scope="module")
def two_sphere(out):
    d = str(out / "two")
    sievedem_cli("run", os.path.join(SCENES, "two-sphere.toml"), "-o", d, "--no-plot", "--progress", "none")
    return d


@pytest.fixture(scope="module")
def default_scene(out):
    d = str(out / "default")
    sievedem_cli("run", os.path.join(SCENES, "thesis-sieve.toml"), "--set", "run.duration=0.02",
                 "--set", "output.interval=0.002", "--set", "output.snapshot_interval=0.01",
                 "--set", 'output.dump="single"', "-o", d, "--no-plot", "--progress", "none")
    return d


@pytest.fixture(scope="module")
def sweep(out):
    d = str(out / "sweep")
    sievedem_cli("sweep", os.path.join(SCENES, "sweeps", "ci-two-case.toml"), "-o", d, "-j", "1")
    return d


def summary(folder):
    with open(os.path.join(folder, "summary.json"), encoding="utf-8") as f:
        return json.load(f)


def csv_columns(path):
    """name -> (unit, float array) read here with numpy alone: the C++ writer's CSV."""
    with open(path, encoding="utf-8") as f:
        header = f.readline().rstrip("\n").split(",")
    values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    out = {}
    for j, field in enumerate(header):
        name, unit = field.rsplit(" [", 1)
        out[name] = (unit.rstrip("]"), values[:, j])
    return out


@pytest.mark.parametrize("scene", ["two_sphere", "default_scene"])
def test_series_equals_series_csv(scene, request):
    folder = request.getfixturevalue(scene)
    run = sievedem.load_run(folder)
    assert run.sealed
    csv = csv_columns(os.path.join(folder, "series.csv"))
    assert set(run.series) == set(csv)
    for name, (unit, values) in csv.items():
        assert run.series.units[name] == unit, name
        assert run.units[f"series/{name}"] == unit
        assert run.series[name].shape == values.shape, name
        # the CSV's numbers are the shortest text that reads back to the same double
        np.testing.assert_array_equal(run.series[name], values, err_msg=name)
    t = run.series["time"]
    assert len(t) >= 2 and np.all(np.diff(t) > 0)
    assert run.series.units["time"] == "s"
    assert math.isclose(t[-1], summary(folder)["simulated_seconds"], rel_tol=1e-12)


def test_two_sphere(two_sphere):
    run = sievedem.load_run(two_sphere)
    assert run.profiles is None  # the scene has no zones
    assert run.case_title() == "two (no sieve)"
    assert run.passages.rows == 0 and run.passages["velocity"].shape == (0, 3)
    assert len(run.snapshots) >= 1
    first = run.snapshots[0]
    assert first.time == 0.0 and first.time_unit == "s"
    # the scene's two spheres: diameter 0.01 m, at x = -/+0.00501 m, approaching at 0.5 m/s
    np.testing.assert_allclose(first["diameter"], [0.01, 0.01])
    np.testing.assert_allclose(np.sort(first["position"][:, 0]), [-0.00501, 0.00501])
    np.testing.assert_allclose(np.sort(first["velocity"][:, 0]), [-0.5, 0.5])
    assert first.units == {"position": "m", "velocity": "m/s", "angular_velocity": "rad/s", "diameter": "m",
                           "id": None, "material": None}
    assert first.bumps is None and first.floor is None  # no sieve, no wall
    # no gravity, no walls: momentum is kept in every snapshot (equal masses)
    for s in run.snapshots:
        assert s["position"].shape == (2, 3) and s["velocity"].shape == (2, 3)
        np.testing.assert_allclose(s["velocity"].sum(axis=0), 0.0, atol=1e-12)
        assert len(np.unique(s["id"])) == 2


def test_default_scene(default_scene):
    run = sievedem.load_run(default_scene)
    info = summary(default_scene)
    assert run.summary == info
    # the scene file's own comment: "S2 = 1.08 σ, α = 0.5, Vn² = 3, Γ = 30"
    assert run.case_title() == "default: S2 = 1.08 σ, α = 0.5, Vn² = 3, Γ = 30"
    # profiles: zones tile the height, one row per output, field shape (outputs, zones)
    p = run.profiles
    zones = len(p["zone_lower"])
    assert zones > 0 and np.all(p["zone_lower"] < p["zone_upper"])
    np.testing.assert_array_equal(p["zone_lower"][1:], p["zone_upper"][:-1])
    np.testing.assert_array_equal(p["time"], run.series["time"])
    assert p.units["zone_lower"] == "m" and p.units["time"] == "s"
    for name in p:
        if name not in ("zone_lower", "zone_upper", "time"):
            assert p[name].shape == (len(p["time"]), zones), name
            assert p.units[name] is not None, name
    assert np.all((p["solid_fraction"] >= 0) & (p["solid_fraction"] < 0.75))
    # the long-term profiles the C++ code wrote name the same fields with their units
    long_term = csv_columns(os.path.join(default_scene, "profiles_long_term.csv"))
    shared = [name for name in long_term if name in p]
    assert {"zone_lower", "solid_fraction", "granular_temperature"} <= set(shared)
    for name in shared:
        assert p.units[name] == long_term[name][0], name
    np.testing.assert_array_equal(p["zone_lower"], long_term["zone_lower"][1])
    # the zone stress tensor (issue 16 item 6): kinetic and total parts, pressure, deviatoric stress
    parts = ("xx", "yy", "zz", "xy", "yz", "xz")
    stress = [f"stress_{q}" for q in parts] + [f"kinetic_stress_{q}" for q in parts] + ["pressure", "deviatoric_stress"]
    for name in stress:
        assert p.units[name] == "Pa" and long_term[name][0] == "Pa", name
    # p = tr σ / 3 in every row and zone (a fixed-step run: the contact part is there)
    trace = p["stress_xx"] + p["stress_yy"] + p["stress_zz"]
    np.testing.assert_allclose(p["pressure"], trace / 3, rtol=1e-12, atol=1e-12 * np.max(np.abs(trace)))
    assert np.all(np.isfinite(p["stress_yy"]))
    # snapshots: in time order, ids unique, diameter the scene's 0.01 m
    times = [s.time for s in run.snapshots]
    assert len(times) >= 2 and times == sorted(times) and times[0] == 0.0
    first_ids = run.snapshots[0]["id"]
    for s in run.snapshots:
        n = len(s["id"])
        assert len(np.unique(s["id"])) == n
        assert s["position"].shape == (n, 3) and s["angular_velocity"].shape == (n, 3)
        np.testing.assert_allclose(s["diameter"], 0.01)
        assert set(s["id"]) <= set(first_ids)
    # passages: one record per particle that passed; the run removes them, so the count is the
    # first snapshot's particles less the summary's
    passed = len(first_ids) - info["particles"]
    assert run.passages.rows == passed
    assert run.passages["velocity"].shape == (passed, 3)
    assert len(np.unique(run.passages["id"])) == passed
    assert set(run.passages["id"]) <= set(first_ids)
    assert run.passages.units["time"] == "s" and run.passages.units["velocity"] == "m/s"
    if passed:
        assert np.all((run.passages["time"] >= 0) & (run.passages["time"] <= run.series["time"][-1]))
    # the series counts the same particles
    remaining = run.series["particles_remaining"]
    assert remaining[0] - remaining[-1] == passed
    # final.csv (the C++ writer's) holds the last particles
    final = run.csv("final")
    assert len(final["id"]) == info["particles"]
    assert set(run.passages["id"]).isdisjoint(final["id"].astype(np.int64))


def test_sweep(sweep):
    s = sievedem.load_sweep(sweep)
    assert s.index_file.endswith("index.h5")
    assert s.name == "ci-two-case" and s.axes == {"vn2": "sieve.motion.vn2"}
    csv = sievedem.read_csv_table(os.path.join(sweep, "index.csv"))
    assert list(s.table["name"]) == list(csv["name"]) == ["vn2-1.0", "vn2-3.0"]
    np.testing.assert_array_equal(s.table["vn2"], [1.0, 3.0])
    for name in csv:
        if name in ("name", "status", "packing", "vn2"):
            continue
        np.testing.assert_array_equal(s.table[name], csv[name], err_msg=name)
        assert s.table.units[name] == csv.units[name], name
    assert s.table.units["flow_rate"] == "1/s" and s.table.units["dt"] == "s"
    for k, folder in enumerate(s.case_dirs):
        assert os.path.isdir(folder)
        info = summary(folder)
        assert s.table["steps"][k] == info["steps"] and s.table["status"][k] == "complete"
        assert sievedem.load_run(folder).series["time"][-1] == pytest.approx(s.table["simulated_seconds"][k])


def test_errors(two_sphere, tmp_path):
    with pytest.raises(sievedem.LoadError, match="no such file"):
        sievedem.load_run(str(tmp_path))
    with pytest.raises(sievedem.LoadError, match="no index.h5 or index.csv"):
        sievedem.load_sweep(str(tmp_path))
    # truncated: the seal states another size
    bad = tmp_path / "truncated"
    bad.mkdir()
    data = open(os.path.join(two_sphere, "run.h5"), "rb").read()
    (bad / "run.h5").write_bytes(data[:len(data) - 100])
    with pytest.raises(sievedem.LoadError, match="truncated"):
        sievedem.load_run(str(bad))
    # unsealed (a run still being written, or killed): the user block is NUL
    (bad / "run.h5").write_bytes(b"\0" * 512 + data[512:])
    with pytest.raises(sievedem.LoadError, match="not sealed"):
        sievedem.load_run(str(bad))
    run = sievedem.load_run(str(bad), allow_incomplete=True)
    assert not run.sealed and len(run.series["time"]) == len(sievedem.load_run(two_sphere).series["time"])
    # not HDF5
    (bad / "run.h5").write_bytes(b"time [s]\n0\n" * 100)
    with pytest.raises(sievedem.LoadError, match=r"run\.h5"):
        sievedem.load_run(str(bad))
    # a dataset the writer always writes
    copy = tmp_path / "nopassage"
    copy.mkdir()
    shutil.copy(os.path.join(two_sphere, "run.h5"), copy / "run.h5")
    import h5py
    with h5py.File(copy / "run.h5", "a") as f:
        del f["passage"]
    with pytest.raises(sievedem.LoadError, match="/passage is missing"):
        sievedem.load_run(str(copy), allow_incomplete=True)


def test_plot_scripts(default_scene, tmp_path):
    """The project's plotting scripts run on the package: plot_run.py and plot_compare.py draw their
    PNGs from this run, and plot_run.py names a missing file on one line with exit status 2."""
    import sys
    plot_run = os.path.join(SOURCE, "scripts", "plot_run.py")
    done = subprocess.run([sys.executable, plot_run, os.path.join(default_scene, "run.h5"), "-o", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    for png in ("holdup.png", "profiles.png"):
        with open(tmp_path / png, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n", png
    missing = tmp_path / "nowhere" / "run.h5"
    done = subprocess.run([sys.executable, plot_run, str(missing), "-o", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and str(missing) in done.stderr and len(done.stderr.splitlines()) == 1
    sievedem_cli("compare", os.path.join(default_scene, "run.h5"), "-o", str(tmp_path / "compare"), "--no-plot")
    table = str(tmp_path / "compare" / "compare.csv")
    done = subprocess.run([sys.executable, os.path.join(SOURCE, "scripts", "plot_compare.py"), table],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "compare" / "compare.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
