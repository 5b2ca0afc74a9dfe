#!/usr/bin/env python3
"""The CSV convention (README, "Outputs of a sieving run"; issue 17, item 7), one checker for the main
program's files (test_outputs.py) and the verification programs' (their ctest cases run it on the
folder they wrote):

- the first row is the header, every name is "name [unit]" (dimensionless "[1]", never "[-]"), no name
  twice; no line starts with '#';
- every other row has the header's width;
- every cell of a column parses as a number, or the column's unit is "text" or "toml" (a text column);
- the one long format (a row per check, mixed quantities): "[see unit]" columns hold numbers in the
  unit of the row's "unit [text]" column.

    /usr/bin/python3 csv_convention.py DIR [NAME...]   # or FILE...

checks every *.csv directly in DIR (not below: a verification case's long study writes into a
subfolder), each NAME must be one of them; or each FILE given. Exit 1 naming the first file that
breaks the convention or is missing, 2 on a usage error.
"""
import csv
import os
import re
import sys

import numpy as np

NAME = re.compile(r"^[^\[\]]+ \[[^\[\]]+\]$")
TEXT_UNITS = ("text", "toml")


def strict_csv(path):
    """-> (names, {name: unit}, {name: float array or list of str}) of a CSV read with the csv module,
    asserting the convention (AssertionError naming the file and what breaks it)."""
    with open(path, encoding="utf-8", newline="") as f:
        text = f.read()
    lines = text.splitlines()
    assert lines, f"{path}: empty"
    assert not any(line.startswith("#") for line in lines), f"{path}: a comment line"
    rows = list(csv.reader(lines))
    header = rows[0]
    for field in header:
        assert NAME.match(field), f"{path}: header field {field!r} is not 'name [unit]'"
    names = [h.rsplit(" [", 1)[0] for h in header]
    units = [h.rsplit(" [", 1)[1][:-1] for h in header]
    assert len(set(names)) == len(names), f"{path}: a name twice"
    for j, u in enumerate(units):
        assert u != "-", f"{path}: header field {header[j]!r}: dimensionless is '[1]', not '[-]'"
    if "see unit" in units:  # the long format: quantity [text],value [see unit],unit [text]
        assert "unit [text]" in header, f"{path}: a '[see unit]' column without a 'unit [text]' column"
    for k, row in enumerate(rows[1:], start=2):
        assert len(row) == len(header), f"{path}: row {k} has {len(row)} fields, the header {len(header)}"
    columns = {}
    for j, name in enumerate(names):
        cells = [row[j] for row in rows[1:]]
        try:
            columns[name] = np.array([float(c) for c in cells])
        except ValueError:
            # a text column: its unit says so
            assert units[j] in TEXT_UNITS, f"{path}: column {header[j]!r} is not numeric: {cells[:3]}"
            columns[name] = cells
    return names, dict(zip(names, units)), columns


def every_csv(folder):
    for root, _, files in os.walk(folder):
        for f in sorted(files):
            if f.endswith(".csv"):
                yield os.path.join(root, f)


def main(argv):
    if not argv:
        sys.stderr.write("usage: csv_convention.py DIR [NAME...] | FILE...\n")
        return 2
    if os.path.isdir(argv[0]):
        folder = argv[0]
        paths = sorted(os.path.join(folder, f) for f in os.listdir(folder) if f.endswith(".csv"))
        missing = [n for n in argv[1:] if os.path.join(folder, n) not in paths]
        if missing or not paths:
            sys.stderr.write(f"csv_convention.py: {folder}: no {', '.join(missing) or 'CSV file'}\n")
            return 1
    else:
        paths = argv
    for path in paths:
        try:
            strict_csv(path)
        except (AssertionError, OSError, UnicodeDecodeError, csv.Error) as e:
            sys.stderr.write(f"csv_convention.py: {e}\n")
            return 1
    print(f"csv_convention.py: {len(paths)} CSV file(s) follow the convention")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
