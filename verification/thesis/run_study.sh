#!/usr/bin/env bash
# One command for the study of the thesis's chapter 3, every part over independently poured packings
# (replicas) and from one build: the case matrix (Cases 2-5, scenes/sweeps/thesis-matrix.toml: 72 cells
# x 5 replicas x 1 s), Case 5 beside Richman-Wang (thesis-case5.toml: 9 cells x 5 replicas with y-zone
# profiles), Case 1's depth profiles (thesis-case1.toml: 5 beds), their figures and REPORT.md.
#   bash verification/thesis/run_study.sh [--reduced] [-j N] [-o OUT] [--sievedem BIN]
# Full (default): about 80 min of two free cores (410 runs). --reduced: the 16-cell, 3-replica,
# 0.3 s matrix (thesis-matrix-reduced.toml) and Case 5 / Case 1 shortened to 0.3 s / 0.5 s: a smoke
# test of the chain, its verdicts mostly unresolved (minutes). Rerunning into the same OUT resumes:
# complete runs with an unchanged recipe are kept. Under OpenMPI spread the sweeps with
# SIEVEDEM_LAUNCH="mpirun -np K". The wall time of each part goes to OUT/walls.txt and the report.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin="$root/build/sievedem"
jobs=2 out="$root/out/thesis-study" reduced=0
usage="usage: $0 [--reduced] [-j N] [-o OUT] [--sievedem BIN]"
while [ $# -gt 0 ]; do
  case "$1" in
    --reduced) reduced=1 ;;
    -j) jobs="$2"; shift ;;
    -o) out="$2"; shift ;;
    --sievedem) bin="$2"; shift ;;
    *) echo "$usage" >&2; exit 2 ;;
  esac
  shift
done
[ -x "$bin" ] || bash "$root/scripts/build.sh"
launch=${SIEVEDEM_LAUNCH:-}
mkdir -p "$out"
if [ "$reduced" = 1 ]; then
  matrix=thesis-matrix-reduced.toml short=(--set run.duration=0.3) c1=(--set run.duration=0.5)
else
  matrix=thesis-matrix.toml short=() c1=()
fi
timed() {  # timed LABEL CMD...: runs CMD, appends "LABEL WALL s" to OUT/walls.txt; a failing sweep is a
  local label=$1; shift  # finding (the report lists the runs the watchdog stopped), not the end of the study
  local t0; t0=$(date +%s)
  "$@" || echo "run_study: $label: some runs did not complete (see its index.csv)"
  local again=""  # a part that an earlier call already timed was resumed: say so beside its time
  grep -q "^$label " "$out/walls.txt" 2>/dev/null && again=" (resumed)"
  echo "$label$again $(( $(date +%s) - t0 )) s" >> "$out/walls.txt"
}
timed matrix $launch "$bin" sweep "$root/scenes/sweeps/$matrix" -j "$jobs" -o "$out/matrix"
timed case5 $launch "$bin" sweep "$root/scenes/sweeps/thesis-case5.toml" -j "$jobs" -o "$out/case5" "${short[@]}"
timed case1 $launch "$bin" sweep "$root/scenes/sweeps/thesis-case1.toml" -j "$jobs" -o "$out/case1" "${c1[@]}"
py=/usr/bin/python3
$py "$here/plot_matrix.py" "$out/matrix" -o "$out/figures" --sievedem "$bin" --case5 "$out/case5"
walls=$(tr '\n' ';' < "$out/walls.txt" | sed 's/;$//; s/;/; /g')
$py "$here/make_report.py" --matrix "$out/matrix" --case5 "$out/case5" --case1 "$out/case1" --figures "$out/figures" \
    -o "$out/REPORT.md" --note "Study: \`bash verification/thesis/run_study.sh$([ "$reduced" = 1 ] && echo ' --reduced') -j $jobs\`; wall time per part (two cases at a time): $walls"
echo "report: $out/REPORT.md, figures: $out/figures/"
