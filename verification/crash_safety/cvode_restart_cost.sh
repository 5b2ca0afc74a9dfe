#!/usr/bin/env bash
# The cost of CVODE's fresh start at every checkpoint time (issue 14 item 8): the crash test's CVODE
# bed for 1.2 s without checkpoints, with one every 0.25 s (scenes/thesis-sieve.toml's dtdump) and
# one every 0.03 s (the crash test's), alternating, 3 rounds. Prints steps, RHS evaluations (both
# from summary.json) and CPU seconds (user + system) per run. Not a ctest test.
# Usage (from the repository root): verification/crash_safety/cvode_restart_cost.sh [SIEVEDEM] [WORK_DIR]
bin=${1:-b/sievedem}
out=${2:-/tmp/cvode_restart_cost}
sc=verification/crash_safety/cvode-bed.toml
packing=verification/crash_safety/cvode-bed-packing.csv
mkdir -p "$out"
for r in 1 2 3; do
  for ck in 0 0.25 0.03; do
    d=$out/ck$ck-$r
    rm -rf "$d"
    /usr/bin/time -f "%U %S" -o "$d.time" "$bin" shake "$sc" --from "$packing" -o "$d" --set run.duration=1.2 \
      --set output.checkpoint_interval=$ck --progress none --no-plot > /dev/null 2>&1
    rhs=$(grep '"force_evaluations"' "$d/summary.json" | tr -dc 0-9)
    steps=$(grep '"steps"' "$d/summary.json" | tr -dc 0-9)
    reinit=$(grep '"reinitialisations"' "$d/summary.json" | tr -dc 0-9)
    echo "checkpoint_interval=${ck}s round=$r steps=$steps rhs=$rhs reinitialisations=$reinit cpu_s=$(awk '{print $1 + $2}' "$d.time")"
  done
done
