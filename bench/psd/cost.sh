#!/bin/bash
# Cost of a size-ratio-3 bed against a monodisperse one of the same count (issue 18): pours each
# once, then shakes them alternately ROUNDS times (same dt, same 20000 steps, nothing passes the
# 4.5 mm mesh) and prints the user+system CPU seconds of each whole shake and the ratio.
#   bash bench/psd/cost.sh [SIEVEDEM] [ROUNDS]   (defaults: b/sievedem, 8)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=${1:-b/sievedem}
rounds=${2:-8}
work=$(mktemp -d)
for s in ratio3 mono; do "$bin" pour "$here/$s.toml" -o "$work/pour-$s" --progress none > /dev/null; done
echo "round bed cpu_s steps particles neighbor_rebuilds"
for r in $(seq "$rounds"); do
  for s in ratio3 mono; do
    rm -rf "$work/shake-$s"
    /usr/bin/time -f "%U %S" -o "$work/t" "$bin" shake "$here/$s.toml" --from "$work/pour-$s/packing.csv" \
      -o "$work/shake-$s" --progress none > /dev/null
    python3 - "$r" "$s" "$work/t" "$work/shake-$s/summary.json" <<'PY'
import json, sys
u, s = map(float, open(sys.argv[3]).read().split()[-2:])
d = json.load(open(sys.argv[4]))
print(sys.argv[1], sys.argv[2], f"{u + s:.2f}", d["steps"], d["particles"], d["neighbor_rebuilds"])
PY
  done
done | tee "$work/rows"
python3 - "$work/rows" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
by = {}
for r in rows: by.setdefault(r[0], {})[r[1]] = float(r[2])
q = [v["ratio3"] / v["mono"] for v in by.values()]
print(f"ratio3/mono CPU per whole shake: median {statistics.median(q):.3f}, range {min(q):.2f} .. {max(q):.2f} ({len(q)} pairs)")
PY
rm -rf "$work"
