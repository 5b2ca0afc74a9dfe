"""load_sweep: a sievedem sweep folder's index as a table with units and the cases' folders.

The layout is the writer's, src/study/sweep_index.cpp (write_index): DIR/index.h5 with attributes
sweep (its name) and scene on /, /sweep_file (the sweep file's text), and /cases/<column>: index
(int), name, status, packing (strings), one dataset per axis (numbers, or the TOML text, with
attribute `key`: the scene key it sets) and the numeric results with attribute `unit` (`units` before). DIR/index.csv
holds the same table, one header row "name [unit]" (axes, name, status, packing: no unit). Each
case's outputs are in DIR/cases/<name>/.
"""
import os
from dataclasses import dataclass, field

import numpy as np

from .run import text, unit_attribute
from .tables import LoadError, Table, read_csv_table

LEADING = ("index", "name", "status")


@dataclass
class Sweep:
    """`table`: one row per case (a Table: columns as numpy arrays, `.units`: unit or None);
    `case_dirs`: the cases' folders (DIR/cases/<name>), in the table's order; `axes`: axis column
    -> the scene key it sets (from index.h5; empty when read from index.csv); `name`, `scene`."""
    folder: str
    index_file: str
    name: str
    scene: str
    table: Table
    case_dirs: list
    axes: dict = field(default_factory=dict)

    def case(self, name):
        """The folder of the case called `name`."""
        names = list(self.table["name"])
        if name not in names:
            raise LoadError(f"{self.index_file}: no case named '{name}' (cases: {', '.join(names)})")
        return self.case_dirs[names.index(name)]


def read_index_h5(path):
    import h5py

    try:
        h5 = h5py.File(path, "r", locking=False)
    except (OSError, ValueError) as error:
        raise LoadError(f"{path}: cannot be opened as HDF5: {error}") from None
    with h5:
        if "cases" not in h5:
            raise LoadError(f"{path}: /cases is missing (not a sievedem sweep index)")
        group = h5["cases"]
        for name in LEADING:
            if name not in group:
                raise LoadError(f"{path}: /cases/{name} is missing")
        table, axes = Table(), {}
        order = list(LEADING) + [n for n in group if n not in LEADING]
        rows = group["index"].shape[0]
        for name in order:
            ds = group[name]
            if ds.shape != (rows,):
                raise LoadError(f"{path}: /cases/{name} has shape {ds.shape}, expected ({rows},)")
            values = ds[...]
            if values.dtype.kind in "OSU":
                values = np.array([text(v) for v in values], dtype=object)
            table.add(name, values, unit_attribute(ds))
            if "key" in ds.attrs:
                axes[name] = text(ds.attrs["key"])
        sweep_name = text(h5.attrs["sweep"]) if "sweep" in h5.attrs else None
        scene = text(h5.attrs["scene"]) if "scene" in h5.attrs else None
    return table, axes, sweep_name, scene


def load_sweep(path):
    """Load a sweep's index from its folder `path` (index.h5, else index.csv).

    Raises LoadError naming the path when neither index file is there or one lacks a column the
    writer always writes."""
    h5_path, csv_path = os.path.join(path, "index.h5"), os.path.join(path, "index.csv")
    if os.path.exists(h5_path):
        index_file = h5_path
        table, axes, sweep_name, scene = read_index_h5(h5_path)
        if os.path.exists(csv_path):  # the same table: take its column order and the units only it states
            header = read_csv_table(csv_path)
            order = [n for n in header if n in table] + [n for n in table if n not in header]
            merged = Table()
            for name in order:
                unit = table.units[name] if table.units[name] is not None else header.units.get(name)
                merged.add(name, table[name], unit)
            table = merged
    elif os.path.exists(csv_path):
        index_file, axes, sweep_name, scene = csv_path, {}, None, None
        table = read_csv_table(csv_path)
        for name in LEADING:
            if name not in table:
                raise LoadError(f"{csv_path}: column '{name}' is missing")
        table["name"] = table["name"].astype(str).astype(object)
    else:
        raise LoadError(f"{path}: no index.h5 or index.csv (is it a sievedem sweep folder, and has the sweep "
                        f"finished writing its index?)")
    case_dirs = [os.path.join(path, "cases", str(name)) for name in table["name"]]
    return Sweep(path, index_file, sweep_name, scene, table, case_dirs, axes)
