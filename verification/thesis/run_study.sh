#!/usr/bin/env bash
# One command for the whole study of the thesis's chapter 3: the case matrix (Cases 2-5) with its
# figures, the time-step sensitivity table, the Case 1 depth profiles and the generated REPORT.md.
#   bash verification/thesis/run_study.sh [--full] [--matrix-duration S] [--dt quick|full]
#                                         [--case1-duration S] [-j N] [-o OUT]
# Default (reduced): all 72 cases at 0.5 s each, the quick dt study (0.3 s, 3 floor phases),
# Case 1 for 1 s — about 9 min of two free cores. --full: 72 cases at 5 s each, the full dt study
# (3 poured packings × 7 n × 2 rules, 0.5 s) and Case 1 for 5 s — about 35 min of two free cores;
# the three parts can also be chosen one by one. Under OpenMPI spread the sweeps with
# SIEVEDEM_LAUNCH="mpirun -np K".
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin="$root/build/sievedem"
jobs=2 out="$root/out/thesis-study" dur=0.5 dt=quick c1=1.0
usage="usage: $0 [--full] [--matrix-duration S] [--dt quick|full] [--case1-duration S] [-j N] [-o OUT]"
while [ $# -gt 0 ]; do
  case "$1" in
    --full) dur=5.0 dt=full c1=5.0 ;;
    --matrix-duration) dur="$2"; shift ;;
    --dt) dt="$2"; shift ;;
    --case1-duration) c1="$2"; shift ;;
    -j) jobs="$2"; shift ;;
    -o) out="$2"; shift ;;
    *) echo "$usage" >&2; exit 2 ;;
  esac
  shift
done
case "$dt" in
  quick) dt_sweep=dt-sensitivity-quick.toml ;;
  full) dt_sweep=dt-sensitivity.toml ;;
  *) echo "$0: --dt must be quick or full, not '$dt'" >&2; exit 2 ;;
esac
[ -x "$bin" ] || bash "$root/scripts/build.sh"
launch=${SIEVEDEM_LAUNCH:-}
mkdir -p "$out"
# A case the numerical watchdog stops is a finding (the report lists it), not the end of the study.
$launch "$bin" sweep "$root/scenes/sweeps/thesis-matrix.toml" -j "$jobs" -o "$out/matrix" --set run.duration=$dur \
  || echo "run_study: some matrix cases did not complete (see $out/matrix/index.csv)"
$launch "$bin" sweep "$root/scenes/sweeps/thesis-case5.toml" -j "$jobs" -o "$out/case5" --set run.duration=$dur \
  || echo "run_study: some Case 5 runs did not complete (see $out/case5/index.csv)"
$launch "$bin" sweep "$root/scenes/sweeps/$dt_sweep" -j "$jobs" -o "$out/dt" \
  || echo "run_study: some time-step cases did not complete (listed in the report)"
"$bin" run "$root/scenes/thesis-case1-profiles.toml" -o "$out/case1" --set run.duration=$c1 --no-plot --progress lines
py=/usr/bin/python3
$py "$here/plot_matrix.py" "$out/matrix" -o "$out/figures" --sievedem "$bin" --case5 "$out/case5"
$py "$here/dt_sensitivity.py" "$out/dt" -o "$out/figures"
$py "$here/plot_profiles.py" "$out/case1" -o "$out/figures"
$py "$here/make_report.py" --matrix "$out/matrix" --dt "$out/dt" --case1 "$out/case1" --figures "$out/figures" \
    -o "$out/REPORT.md" --note "matrix: 72 cases at $dur s each; Case 5: 9 cases at $dur s with y-zone profiles; dt study: $dt_sweep; Case 1: $c1 s"
echo "report: $out/REPORT.md, figures: $out/figures/"
