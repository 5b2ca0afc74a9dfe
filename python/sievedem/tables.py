"""A table of named numpy columns with their units, and a reader of sievedem's CSV files."""
import csv

import numpy as np


class LoadError(Exception):
    """A sievedem output is missing, incomplete or not in the format its writer uses; the message
    names the path and what is wrong."""


class Table(dict):
    """Columns by name (numpy arrays) and `units`: name -> unit text as the file states it, or None
    where the file states none."""

    def __init__(self, columns=None, units=None):
        super().__init__(columns or {})
        self.units = dict(units or {})

    def add(self, name, values, unit):
        self[name] = values
        self.units[name] = unit

    @property
    def rows(self):
        """The number of rows (the shortest column's length; len() counts the columns, as for a dict)."""
        return min((len(v) for v in self.values()), default=0)

    def __repr__(self):
        cols = ", ".join(f"{k} [{self.units.get(k)}]" for k in self)
        return f"Table({self.rows} rows: {cols})"


def split_header(field):
    """'time [s]' -> ('time', 's'); 'name' -> ('name', None)."""
    field = field.strip()
    if field.endswith("]") and " [" in field:
        name, _, unit = field.rpartition(" [")
        return name, unit[:-1]
    return field, None


def column_array(texts):
    """Numbers as float64 when every cell is one ('nan' included), else the strings."""
    try:
        return np.array([float(t) for t in texts], dtype=np.float64)
    except ValueError:
        return np.array(texts, dtype=object)


def read_csv_table(path):
    """A sievedem CSV (one header row "name [unit]", values; lines starting with '#' are skipped)
    as a Table. Raises LoadError naming the path when the file is missing, empty or ragged."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    except OSError as error:
        raise LoadError(f"{path}: cannot be read: {error.strerror}") from None
    if not rows:
        raise LoadError(f"{path}: no header row")
    header = [split_header(h) for h in rows[0]]
    for number, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise LoadError(f"{path}: row {number} has {len(row)} fields, the header {len(header)}")
    table = Table()
    for j, (name, unit) in enumerate(header):
        table.add(name, column_array([row[j] for row in rows[1:]]), unit)
    return table
