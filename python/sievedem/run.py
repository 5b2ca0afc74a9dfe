"""load_run: a sievedem run folder (run.h5, summary.json, ...) as numpy arrays with units.

The layout is the writer's, src/io/run_file.cpp: attributes format = "sievedem-run" and
format_version on /; /scene (the scene text); /series/<column> (rows), /profiles/zone_lower,
zone_upper (zones), time (outputs) and <field> (outputs x zones); /passage/id, time, velocity
(one row per particle that passed, id written last); /snapshots/NNNNNN groups with attributes
time, unit (of time) and step, datasets position, velocity, angular_velocity (n x 3), diameter, id,
material (n), and, where the scene has a sieve or floor, bumps/position (m x 3), bumps/diameter (m)
and floor/position (4 x 3, the floor quad's corners) where they were at that time.
Datasets carry their unit in the attribute `unit`. A closed file is sealed: its 512-byte user
block starts with "sievedem-run\\n" and states the file's size (src/io/seal.hpp); a file still
being written, or whose writer was killed, has a user block of NUL bytes.
"""
import json
import os
import tomllib
from dataclasses import dataclass, field

import numpy as np

from .tables import LoadError, Table

RUN_FORMAT = "sievedem-run"
USER_BLOCK = 512
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
SNAPSHOT_DATASETS = ("position", "velocity", "angular_velocity", "diameter", "id")


def text(value):
    """An HDF5 string (attribute or scalar dataset) as str, whether h5py gives str or bytes."""
    return value.decode("utf-8") if isinstance(value, (bytes, np.bytes_)) else str(value)


def unit_attribute(obj, name="unit"):
    """The unit an HDF5 object states (attribute `unit`, or `units` as index.h5 writes), else None."""
    for key in (name, "units") if name == "unit" else (name,):
        if key in obj.attrs:
            return text(obj.attrs[key])
    return None


@dataclass
class Snapshot:
    """One /snapshots/NNNNNN group: `time` (in `time_unit`, the group's attribute `unit`), `step`
    (the integrator's step count; -1 unknown), `data`, a Table of its datasets (position, velocity,
    angular_velocity: n x 3; diameter, id, material: n), snapshot["position"] works too; `bumps`
    (a Table: position m x 3, diameter m) and `floor` (a Table: position 4 x 3), None where absent."""
    name: str
    time: float
    time_unit: str
    data: Table
    step: int = -1
    bumps: Table = None
    floor: Table = None

    def __getitem__(self, key):
        return self.data[key]

    @property
    def units(self):
        return self.data.units


@dataclass
class Run:
    """A run's outputs. `series`, `profiles` (None when the run wrote none), `passages`: Tables of
    numpy arrays with `.units`; `snapshots`: list of Snapshot in time order; `units`: every unit by
    its HDF5 path ("series/time" -> "s"); `summary`: summary.json as a dict (None when absent);
    `sealed`: False only for a run file read with allow_incomplete=True while unsealed."""
    folder: str
    run_file: str
    format_version: int
    scene: str
    series: Table
    profiles: Table
    passages: Table
    snapshots: list
    summary: dict
    sealed: bool
    units: dict = field(default_factory=dict)

    def case_title(self):
        """A plot title naming the case: the run folder's name and the scene's sieve parameters
        from /scene, as far as it gives them: "thesis-sieve: S2 = 1.08 σ, α = 0.5, Vn² = 3, Γ = 30"
        (S2 in diameters σ of [pour]; "(no sieve)" or "(plane floor)" for scenes without one)."""
        name = os.path.basename(os.path.normpath(os.path.abspath(self.folder)))
        try:
            scene = tomllib.loads(self.scene or "")
        except tomllib.TOMLDecodeError:
            return name
        sieve = scene.get("sieve")
        shaker = sieve if isinstance(sieve, dict) else next(
            (w for w in scene.get("wall", []) if isinstance(w, dict) and "motion" in w), None)
        if shaker is None:
            return f"{name} (no sieve)"
        parts = []
        diameter = scene.get("pour", {}).get("diameter")
        if diameter is None and self.snapshots and len(self.snapshots[0]["diameter"]):
            diameter = float(np.mean(self.snapshots[0]["diameter"]))
        if isinstance(sieve, dict) and "aperture" in sieve:
            parts.append(f"S2 = {sieve['aperture'] / diameter:.3g} σ" if diameter else
                         f"S2 = {sieve['aperture']:g} m")
        motion = shaker.get("motion", {})
        for key, symbol in (("alpha", "α"), ("vn2", "Vn²"), ("gamma", "Γ")):
            if isinstance(motion.get(key), (int, float)):
                parts.append(f"{symbol} = {motion[key]:g}")
        if isinstance(sieve, dict):
            return f"{name}: " + ", ".join(parts) if parts else name
        return f"{name} (plane floor): " + ", ".join(parts) if parts else name

    def csv(self, name):
        """Another table the run wrote beside run.h5 (e.g. "series", "final",
        "profiles_long_term") read from <folder>/<name>.csv as a Table."""
        from .tables import read_csv_table
        return read_csv_table(os.path.join(self.folder, f"{name}.csv"))


def seal_state(path):
    """'sealed' or 'unsealed'; raises LoadError for a file that is neither a sealed nor an
    unsealed-but-complete-header sievedem run file (truncated, wrong size, not HDF5)."""
    try:
        size = os.path.getsize(path)
        with open(path, "rb") as f:
            head = f.read(USER_BLOCK + len(HDF5_SIGNATURE))
    except OSError as error:
        raise LoadError(f"{path}: cannot be read: {error.strerror}") from None
    if size == 0:
        raise LoadError(f"{path}: the file is empty")
    if head[:len(HDF5_SIGNATURE)] == HDF5_SIGNATURE:
        return "unsealed"  # no user block: written before run files were sealed
    if len(head) < USER_BLOCK + len(HDF5_SIGNATURE) or head[USER_BLOCK:] != HDF5_SIGNATURE:
        raise LoadError(f"{path}: not an HDF5 file with sievedem's 512-byte header (truncated or another format)")
    block = head[:USER_BLOCK]
    if block.strip(b"\0") == b"":
        return "unsealed"
    lines = block.rstrip(b"\0").decode("ascii", "replace").split("\n")
    if lines[0] != RUN_FORMAT:
        raise LoadError(f"{path}: its header names the format '{lines[0]}', not '{RUN_FORMAT}'")
    fields = dict(line.split(" ", 1) for line in lines[1:] if " " in line)
    try:
        stated = int(fields["size"])
    except (KeyError, ValueError):
        raise LoadError(f"{path}: the seal's header is damaged (no 'size' line)") from None
    if stated != size:
        raise LoadError(f"{path}: the seal states {stated} bytes but the file has {size}: truncated or changed")
    return "sealed"


def need(group, name, path):
    if name not in group:
        where = group.name.rstrip("/") + "/" + name
        raise LoadError(f"{path}: {where} is missing")
    return group[name]


def read_group_table(group, names, path, rows=None):
    table = Table()
    for name in names:
        ds = need(group, name, path)
        values = ds[()] if ds.shape == () else ds[...]
        if rows is not None:
            values = values[:rows]
        table.add(name, values, unit_attribute(ds))
    return table


def read_series(h5, path, complete):
    group = need(h5, "series", path)
    names = list(group.keys())
    lengths = {n: group[n].shape[0] for n in names}
    if complete and len(set(lengths.values())) > 1:
        raise LoadError(f"{path}: the sealed file's /series columns have different lengths {lengths}")
    rows = min(lengths.values(), default=0)  # a running run may have a column a row ahead
    return read_group_table(group, names, path, rows)


def read_profiles(h5, path):
    if "profiles" not in h5:
        return None
    group = h5["profiles"]
    time = need(group, "time", path)
    rows = time.shape[0]  # written last: its length counts the complete outputs
    table = Table()
    for name in ("zone_lower", "zone_upper"):
        ds = need(group, name, path)
        table.add(name, ds[...], unit_attribute(ds))
    table.add("time", time[...], unit_attribute(time))
    zones = len(table["zone_lower"])
    for name in group:
        if name in table:
            continue
        ds = group[name]
        if ds.ndim != 2 or ds.shape[1] != zones or ds.shape[0] < rows:
            raise LoadError(f"{path}: /profiles/{name} has shape {ds.shape}, expected ({rows}, {zones})")
        table.add(name, ds[:rows], unit_attribute(ds))
    return table


def read_passages(h5, path):
    group = need(h5, "passage", path)
    rows = need(group, "id", path).shape[0]  # written last
    return read_group_table(group, ("id", "time", "velocity"), path, rows)


def read_snapshots(h5, path, complete):
    if "snapshots" not in h5:
        if complete:
            raise LoadError(f"{path}: /snapshots is missing")
        return []
    snapshots = []
    for name in sorted(h5["snapshots"]):
        group = h5["snapshots"][name]
        if "diameter" not in group and "radius" in group:
            raise LoadError(f"{path}: /snapshots/{name} stores radius, not diameter: the file was written "
                            f"before diameters (sievedem's final.csv convention); re-run it, or read "
                            f"2 * radius with h5py")
        missing = [d for d in SNAPSHOT_DATASETS if d not in group] + (["time"] if "time" not in group.attrs else [])
        if missing:
            if complete:
                raise LoadError(f"{path}: /snapshots/{name} lacks {', '.join(missing)}")
            break  # the writer was killed while writing this one
        data = read_group_table(group, SNAPSHOT_DATASETS + (("material",) if "material" in group else ()), path)
        time_unit = text(group.attrs["unit"]) if "unit" in group.attrs else None
        step = int(group.attrs["step"]) if "step" in group.attrs else -1
        bumps = read_group_table(group["bumps"], ("position", "diameter"), path) if "bumps" in group else None
        floor = read_group_table(group["floor"], ("position",), path) if "floor" in group else None
        snapshots.append(Snapshot(name, float(group.attrs["time"]), time_unit, data, step, bumps, floor))
    return snapshots


def resolve(path):
    """-> (folder, run file) for a run folder or a run.h5 path."""
    if os.path.isdir(path):
        return path, os.path.join(path, "run.h5")
    return os.path.dirname(path) or ".", path


def load_run(path, allow_incomplete=False):
    """Load a run: `path` is its folder (holding run.h5, summary.json) or its .h5 file.

    Raises LoadError naming the path and what is missing or wrong: no run.h5, not a sievedem run
    file, a seal whose stated size is not the file's (truncated), a group or dataset the writer
    always writes, an unsealed file (a run still going or killed; pass allow_incomplete=True to read
    its complete rows, as the writer lets one). The seal's FNV-1a checksum is not recomputed here
    (sievedem compare and restart do).
    """
    import h5py

    folder, run_file = resolve(path)
    if not os.path.exists(run_file):
        raise LoadError(f"{run_file}: no such file" + (f" ({path} is not a sievedem run folder)" if run_file != path else ""))
    state = seal_state(run_file)
    if state != "sealed" and not allow_incomplete:
        raise LoadError(f"{run_file}: the run file is not sealed: the run is still being written or was "
                        f"killed before it closed the file (allow_incomplete=True reads its complete rows)")
    complete = state == "sealed"
    try:
        h5 = h5py.File(run_file, "r", locking=False)
    except (OSError, ValueError) as error:
        raise LoadError(f"{run_file}: cannot be opened as HDF5: {error}") from None
    with h5:
        fmt = text(h5.attrs.get("format", ""))
        if fmt != RUN_FORMAT:
            raise LoadError(f"{run_file}: not a sievedem run file (attribute format = '{fmt}', "
                            f"expected '{RUN_FORMAT}')")
        version = int(h5.attrs.get("format_version", 0))
        scene = text(h5["scene"][()]) if "scene" in h5 and isinstance(h5["scene"], h5py.Dataset) else None
        series = read_series(h5, run_file, complete)
        profiles = read_profiles(h5, run_file)
        passages = read_passages(h5, run_file)
        snapshots = read_snapshots(h5, run_file, complete)
    summary = None
    summary_path = os.path.join(folder, "summary.json")
    if os.path.exists(summary_path):
        try:
            with open(summary_path, encoding="utf-8") as f:
                summary = json.load(f)
        except (OSError, ValueError) as error:
            raise LoadError(f"{summary_path}: cannot be read as JSON: {error}") from None
    units = {}
    for prefix, table in (("series", series), ("profiles", profiles), ("passage", passages)):
        for name, unit in (table.units.items() if table is not None else ()):
            units[f"{prefix}/{name}"] = unit
    if snapshots:
        for name, unit in snapshots[0].units.items():
            units[f"snapshots/{name}"] = unit
        units["snapshots/time"] = snapshots[0].time_unit
    return Run(folder, run_file, version, scene, series, profiles, passages, snapshots, summary, complete, units)
