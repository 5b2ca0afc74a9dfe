#!/bin/sh
# CI check of sweep replicas (label verification, ~10 s): 2 cases x 2 replicas, each replica its own
# pour; the packings of the two seeds must differ, and every cell's mean and standard deviation of the
# final hold-up in cells.csv must equal those recomputed here (awk) from index.csv's rows.
#   ci_replicas.sh SIEVEDEM SOURCE_DIR WORK_DIR
set -u
BIN=$1 SRC=$2 WORK=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$WORK/replicas"
"$BIN" sweep "$SRC/scenes/sweeps/ci-replicas.toml" -j 2 -o "$WORK/replicas" || fail "replica sweep exited $?"
D=$WORK/replicas
[ "$(ls "$D/packings" | wc -l)" -eq 2 ] || fail "expected 2 packings (one per replica): $(ls "$D/packings")"
cmp -s "$D/packings/seed-1/packing.csv" "$D/packings/seed-2/packing.csv" && fail "the two replicas' packings are identical"
[ "$(grep -c ',complete,' "$D/index.csv")" -eq 4 ] || fail "index.csv lacks 4 complete cases"
[ "$(wc -l < "$D/cells.csv")" -eq 3 ] || fail "cells.csv: expected a header and 2 cells"
# Column numbers by name, then the mean and sample sd per vn2 value from index.csv.
awk -F, -v OFS=, '
  FNR == 1 { for (i = 1; i <= NF; ++i) col[FILENAME, $i] = i; next }
  FILENAME ~ /index.csv$/ { v = $col[FILENAME, "vn2 [toml]"]; x = $col[FILENAME, "holdup_end [1]"];
                            n[v]++; s[v] += x; ss[v] += x * x; next }
  { v = $col[FILENAME, "vn2 [toml]"]; m = $col[FILENAME, "holdup_end_mean [1]"]; sd = $col[FILENAME, "holdup_end_sd [1]"];
    mean = s[v] / n[v]; var = (ss[v] - n[v] * mean * mean) / (n[v] - 1); if (var < 0) var = 0;
    # 1e-12 relative: two ways of summing the same 2 doubles, and the one-pass variance loses digits
    # to the mean^2 term (|mean| < 1 here, so 1e-12 absolute on sd is far above that loss).
    if (n[v] != 2 || $col[FILENAME, "complete [1]"] != 2) { print "FAIL: cell vn2=" v ": not 2 complete replicas"; bad = 1 }
    if ((m - mean) ^ 2 > (1e-12 * mean) ^ 2 || (sd - sqrt(var)) ^ 2 > 1e-24) {
      print "FAIL: cell vn2=" v ": cells.csv mean " m " sd " sd ", recomputed " mean " " sqrt(var); bad = 1 }
    cells++ }
  END { if (cells != 2) { print "FAIL: " cells " cells checked"; exit 1 } exit bad }
' "$D/index.csv" "$D/cells.csv" || exit 1
/usr/bin/python3 "$SRC/python/tests/csv_convention.py" "$D" index.csv cells.csv || fail "a CSV breaks the convention"
echo "replicas: OK (2 packings differ; cells.csv mean and sd agree with index.csv)"
