#!/usr/bin/env bash
# Cross-validation against LAMMPS: installs Debian's lammps when missing (apt-get update first),
# builds the sievedem side when missing, then runs run_peers.py (cases, tolerances: see its header).
#   verification/peers/run_peers.sh [BUILD_DIR [OUT_DIR]]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${1:-$root/build-perf}"
out="${2:-$build/verification/peers/out}"
"$here/ensure-lammps.sh" > /dev/null
if [ ! -x "$build/sievedem_peer_case" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$build" -j "$(nproc)" --target sievedem_peer_case > /dev/null
fi
python3 "$here/run_peers.py" --build "$build" --out "$out"
# The statistics of a vibrated bed in both codes (vibrated_bed.py; needs the sievedem command).
[ -x "$build/sievedem" ] || cmake --build "$build" -j "$(nproc)" --target sievedem_cli > /dev/null
python3 "$here/vibrated_bed.py" --sievedem "$build/sievedem" --out "$out/vibrated-bed"
# Both tables follow the CSV convention (python/tests/csv_convention.py; peers.csv is the long format).
python3 "$root/python/tests/csv_convention.py" "$out/peers.csv" "$out/vibrated-bed/profile.csv"
