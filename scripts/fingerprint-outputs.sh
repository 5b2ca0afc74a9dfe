#!/usr/bin/env bash
# fingerprint-outputs.sh BUILD OUT: runs a fixed set of scenes with BUILD's binaries into OUT and
# prints one line per output value set (run.h5 datasets through sievedem_h5_digest, CSV files and
# summary.json by hash, wall-clock fields removed). Two builds that print the same lines wrote the
# same bytes. A refactoring aid: record the lines before a change, compare after it.
#   default scene 0.1 s (fixed step, Walton + Walton-Braun, sieve, zones, snapshots)
#   two-sphere head-on (fixed step) and the same under CVODE (Adams, events)
#   the hooke/history peer bed 0.02 s, the thesis Case 1 floor scene 0.02 s (plane wall)
#   a CVODE bed: the default scene for 50 us at rtol 1e-4
#   the verification programs two_sphere, sphere_wall, cvode (their CSV tables)
#   the two-case CI sweep (index.csv, each case's run.h5)
set -euo pipefail
BUILD=$(cd "$1" && pwd)
OUT=$2
ROOT=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$OUT"
mkdir -p "$OUT"
cd "$OUT"
S="$BUILD/sievedem"
DIGEST="$BUILD/verification/crash_safety/sievedem_h5_digest"
run() { local name=$1; shift; "$S" run "$@" -o "$name" --progress none --no-plot >"$name.log" 2>&1 || echo "$name exit $?"; }

run default "$ROOT/scenes/thesis-sieve.toml" --set run.duration=0.1
run two "$ROOT/scenes/two-sphere.toml"
# The CVODE scenes: a copy of the scene with its [integrator] table replaced (beside the original,
# so that relative paths in it still resolve).
cvode_scene() {
  python3 -c 'import re,sys
s=open(sys.argv[1]).read()
s=re.sub(r"\[integrator\][^\[]*", "[integrator]\nkind = \"cvode\"\nrtol = %s\n\n" % sys.argv[3], s)
open(sys.argv[2],"w").write(s)' "$1" "$2" "$3"
}
TMP_SCENES=()
trap 'rm -f "${TMP_SCENES[@]}"' EXIT
cvode_scene "$ROOT/scenes/two-sphere.toml" "$ROOT/scenes/.fp-two-cvode.toml" 1e-10
cvode_scene "$ROOT/scenes/thesis-sieve.toml" "$ROOT/scenes/.fp-bed-cvode.toml" 1e-4
TMP_SCENES=("$ROOT/scenes/.fp-two-cvode.toml" "$ROOT/scenes/.fp-bed-cvode.toml")
run two-cvode "$ROOT/scenes/.fp-two-cvode.toml"
run hooke "$ROOT/bench/thesis-bed-hooke.toml" --set run.duration=0.02
run case1 "$ROOT/scenes/thesis-case1-profiles.toml" --set run.duration=0.02
run bed-cvode "$ROOT/scenes/.fp-bed-cvode.toml" --set run.duration=5e-5 --set output.interval=1e-5
"$S" sweep "$ROOT/scenes/sweeps/ci-two-case.toml" -o sweep -j 1 >sweep.log 2>&1 || echo "sweep exit $?"
for v in two_sphere sphere_wall cvode; do
  mkdir -p "verify-$v"
  (cd "verify-$v" && "$BUILD/verification/$v/verify_$v" >log 2>&1 || echo "verify_$v exit $?")
done

# Wall-clock and host fields are not outputs of the physics; values are compared, not the layout
# (floats by their repr: a changed digit still shows).
strip_json() {
  python3 -c 'import json,sys
d=json.load(open(sys.argv[1]))
drop={"wall_seconds","cpu_seconds","date","host","command","version","commit","provenance"}
def clean(x):
    if isinstance(x,dict): return {k:clean(v) for k,v in x.items() if k not in drop}
    if isinstance(x,list): return [clean(v) for v in x]
    return x
print(json.dumps(clean(d),sort_keys=True))' "$1"
}
# index.csv's wall_seconds column, likewise.
strip_csv() {
  python3 -c 'import csv,sys
rows=list(csv.reader(open(sys.argv[1])))
keep=[k for k,h in enumerate(rows[0]) if "wall" not in h] if rows else []
w=csv.writer(sys.stdout)
for r in rows: w.writerow([r[k] for k in keep if k < len(r)])' "$1"
}
find . -type f | LC_ALL=C sort | while read -r f; do
  case "$f" in
    *.log|*/log|*.png|*.lock|*/.sievedem.lock) ;;
    *.h5) "$DIGEST" "$f" | grep -v -E 'wall_seconds|/provenance' | sed "s|^|$f |" ;;
    *summary.json) echo "$f $(strip_json "$f" | sha256sum | cut -c1-16)" ;;
    *.csv) echo "$f $(strip_csv "$f" | sha256sum | cut -c1-16)" ;;
    *) echo "$f $(sha256sum <"$f" | cut -c1-16)" ;;
  esac
done
