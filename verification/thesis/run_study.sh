#!/usr/bin/env bash
# One command for the whole study of the thesis's chapter 3: the case matrix (Cases 2-5) with its
# figures, the time-step sensitivity table, the Case 1 depth profiles and the generated REPORT.md.
#   bash verification/thesis/run_study.sh [--full] [-j N] [-o OUT]
# Default (reduced): all 72 cases at 0.5 s each, the quick dt study (0.3 s, 3 floor phases),
# Case 1 for 1 s — about 40 min of two free cores. --full: 72 cases at 5 s each, the full dt study
# (3 poured packings × 7 n × 2 rules, 0.5 s) and Case 1 for 5 s — many hours; under OpenMPI spread
# it with SIEVEDEM_LAUNCH="mpirun -np K".
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin="$root/build/sievedem"
jobs=2 out="$root/out/thesis-study" full=0
while [ $# -gt 0 ]; do
  case "$1" in
    --full) full=1 ;;
    -j) jobs="$2"; shift ;;
    -o) out="$2"; shift ;;
    *) echo "usage: $0 [--full] [-j N] [-o OUT]" >&2; exit 2 ;;
  esac
  shift
done
[ -x "$bin" ] || bash "$root/scripts/build.sh"
launch=${SIEVEDEM_LAUNCH:-}
if [ $full -eq 1 ]; then dur=5.0 dt_sweep=dt-sensitivity.toml c1=5.0; else dur=0.5 dt_sweep=dt-sensitivity-quick.toml c1=1.0; fi
mkdir -p "$out"
$launch "$bin" sweep "$root/scenes/thesis-matrix.toml" -j "$jobs" -o "$out/matrix" --set run.duration=$dur
$launch "$bin" sweep "$root/scenes/sweeps/$dt_sweep" -j "$jobs" -o "$out/dt"
"$bin" run "$root/scenes/thesis-case1-profiles.toml" -o "$out/case1" --set run.duration=$c1 --no-plot --progress lines
py=/usr/bin/python3
$py "$here/plot_matrix.py" "$out/matrix" -o "$out/figures" --sievedem "$bin"
$py "$here/dt_sensitivity.py" "$out/dt" -o "$out/figures"
$py "$here/plot_profiles.py" "$out/case1" -o "$out/figures"
$py "$here/make_report.py" --matrix "$out/matrix" --dt "$out/dt" --case1 "$out/case1" --figures "$out/figures" \
    -o "$out/REPORT.md" --note "matrix: 72 cases at $dur s each; dt study: $dt_sweep; Case 1: $c1 s"
echo "report: $out/REPORT.md, figures: $out/figures/"
