#!/usr/bin/env bash
# bench-alternate.sh OLD NEW [REPS] [DURATION]: the default scene shaken for DURATION s (0.3) by two
# sievedem binaries, alternating (and swapping which goes first every repetition) so that a
# machine shared with other work slows both alike; prints each run's CPU seconds, the medians and
# the ratio new/old (< 1: new is faster).
set -euo pipefail
OLD=$(realpath "$1"); NEW=$(realpath "$2"); REPS=${3:-3}; DUR=${4:-0.3}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
TMP=$(mktemp -d); trap 'rm -rf "$TMP"' EXIT
cpu() {  # user + system CPU seconds of one run
  /usr/bin/time -f "%U %S" -o "$TMP/t" "$1" run "$ROOT/scenes/thesis-sieve.toml" --set run.duration="$DUR" \
    -o "$TMP/out" --progress none --no-plot >/dev/null
  awk '{print $1 + $2}' "$TMP/t"
}
old=(); new=()
for ((r = 0; r < REPS; ++r)); do
  if ((r % 2 == 0)); then old+=("$(cpu "$OLD")"); new+=("$(cpu "$NEW")")
  else new+=("$(cpu "$NEW")"); old+=("$(cpu "$OLD")"); fi
  echo "rep $r: old ${old[-1]} s, new ${new[-1]} s (CPU)"
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
mo=$(median "${old[@]}"); mn=$(median "${new[@]}")
echo "median CPU s: old $mo, new $mn"
echo "ratio new/old: $(awk -v a="$mn" -v b="$mo" 'BEGIN {printf "%.3f", a / b}')"
