#!/bin/sh
# CI check of `sievedem sweep` (label verification, well under a minute): a 2-case sweep of 0.01 s runs
# with -j 2, its index, resume after a lost case, and the same sweep spread over 2 MPI ranks. Any
# failure of the sweep itself exits 1. Exit 77 (skipped) only for the MPI half when an optional part
# is missing, named in the output: mpirun (Debian openmpi-bin) or a sievedem built with MPI
# (libopenmpi-dev at configure time); the local half has then passed.
#   ci_sweep.sh SIEVEDEM SOURCE_DIR WORK_DIR
set -u
BIN=$1 SRC=$2 WORK=$3
SWEEP=$SRC/scenes/sweeps/ci-two-case.toml
fail() { echo "FAIL: $*"; exit 1; }
help=$("$BIN" sweep --help 2>&1) || fail "'$BIN sweep --help' exited $?: $help"
rm -rf "$WORK/local" "$WORK/mpi"
"$BIN" sweep "$SWEEP" -j 2 -o "$WORK/local" || fail "local sweep exited $?"
[ "$(grep -c ',complete,' "$WORK/local/index.csv")" -eq 2 ] || fail "index.csv lacks 2 complete cases"
[ -s "$WORK/local/index.h5" ] || fail "no index.h5"
rm "$WORK/local/cases/vn2-1.0/summary.json"
out=$("$BIN" sweep "$SWEEP" -j 2 -o "$WORK/local") || fail "resumed sweep exited $?"
echo "$out"
echo "$out" | grep -q "1 case(s) already complete, skipped" || fail "resume did not skip the complete case"
echo "$out" | grep -q "vn2-1.0: done" || fail "resume did not rerun the lost case"
echo "local sweep: OK"
if ! command -v mpirun > /dev/null 2>&1; then echo "SKIP: MPI part: mpirun not found (Debian openmpi-bin)"; exit 77; fi
out=$(mpirun --allow-run-as-root --oversubscribe -np 2 "$BIN" sweep "$SWEEP" -o "$WORK/mpi" 2>&1)
rc=$?
echo "$out"
if echo "$out" | grep -q "has no MPI"; then
  echo "SKIP: MPI part: $BIN was built without MPI (libopenmpi-dev was missing at configure time)"; exit 77
fi
[ $rc -eq 0 ] || fail "mpirun sweep exited $rc"
echo "$out" | grep -q "\[rank 1\] \[1/1\]" || fail "rank 1 ran no case"
echo "$out" | grep -q "\[rank 0\] \[1/1\]" || fail "rank 0 ran no case"
[ "$(grep -c ',complete,' "$WORK/mpi/index.csv")" -eq 2 ] || fail "MPI index.csv lacks 2 complete cases"
echo "MPI sweep over 2 ranks: OK"
