#!/usr/bin/env bash
# Crash safety of a sieving run (issue 8), on the thesis bed shaken for 0.06 s with a checkpoint every
# 0.01 s:
#   1. an uninterrupted reference run;
#   2. SIGKILL at a random moment after the first checkpoint, then `sievedem restart` from the last
#      checkpoint: final.csv must equal the reference's byte for byte (three times);
#   3. SIGTERM and SIGINT: exit 1 with "stopped by a signal", a readable checkpoint, and a restart
#      that finishes bit for bit;
#   4. truncated, extended and bit-flipped checkpoint and run files: `restart` (checkpoint, run file)
#      and `compare` (run file) exit 1 with a message naming the file, create no output folder, and
#      never crash (a signal, exit >= 128) or go on with part of the data.
# Usage: crash_safety.sh SIEVEDEM SOURCE_DIR WORK_DIR   (CRASH_SEED=n repeats a run's random moments)
set -uo pipefail
bin=$1
src=$2
work=$3
scene=$src/scenes/thesis-sieve.toml
packing=$src/scenes/thesis-sieve-packing.csv
duration=0.06
sets=(--set run.duration=$duration --set output.checkpoint_interval=0.01 --progress none --no-plot)
seed=${CRASH_SEED:-$(( $(date +%s) % 100000 ))}
RANDOM=$seed
rm -rf "$work"
mkdir -p "$work"
start=$SECONDS
failures=0
checks=0
faults=0

pass() { checks=$((checks + 1)); printf '  ok    %s\n' "$1"; }
fail() { checks=$((checks + 1)); failures=$((failures + 1)); printf '  FAIL  %s\n' "$1"; }

echo "crash_safety: seed $seed (CRASH_SEED=$seed repeats it)"

# 1. Reference.
if "$bin" shake "$scene" --from "$packing" -o "$work/ref" "${sets[@]}" > "$work/ref.log" 2>&1; then
  pass "reference run to t = $duration s"
else
  fail "reference run: $(tail -1 "$work/ref.log")"
  exit 1
fi

# Starts a shake into $1 in the background, waits for its first checkpoint, then a random 0-0.3 s.
start_and_wait() {
  "$bin" shake "$scene" --from "$packing" -o "$1" "${sets[@]}" > "$1.log" 2>&1 &
  pid=$!
  while kill -0 "$pid" 2> /dev/null && [ ! -f "$1/checkpoint.h5" ]; do sleep 0.01; done
  sleep "0.$(printf '%03d' $((RANDOM % 300)))"
}

# Restarts from $1/checkpoint.h5 into $1-restart and compares final.csv with the reference.
restart_and_compare() {
  local label=$1 dir=$2
  if ! "$bin" restart "$dir/checkpoint.h5" -o "$dir-restart" --set run.duration=$duration --progress none --no-plot \
      > "$dir-restart.log" 2>&1; then
    fail "$label: restart failed: $(tail -1 "$dir-restart.log")"
    return
  fi
  local from
  from=$(grep -o 'at t = [0-9.e+-]* s' "$dir-restart.log" | head -1)
  if cmp -s "$work/ref/final.csv" "$dir-restart/final.csv"; then
    pass "$label: restart from the checkpoint ($from) ends bit for bit as the reference"
  else
    fail "$label: restart from the checkpoint ($from): final.csv differs from the reference"
  fi
}

echo "  ($((SECONDS - start)) s)"
# 2. SIGKILL.
for k in 1 2 3; do
  dir=$work/kill$k
  start_and_wait "$dir"
  kill -KILL "$pid" 2> /dev/null
  wait "$pid" 2> /dev/null
  rc=$?
  faults=$((faults + 1))
  if [ "$rc" -eq 137 ]; then pass "kill $k: SIGKILL mid-run (exit 137)"; else echo "  note  kill $k: the run had ended (exit $rc)"; fi
  ls "$dir"/checkpoint.h5.tmp.* > /dev/null 2>&1 && echo "  note  kill $k: a temporary checkpoint was left (the rename never happened)"
  restart_and_compare "kill $k" "$dir"
done

echo "  ($((SECONDS - start)) s)"
# 3. SIGTERM, SIGINT.
for sig in TERM INT; do
  dir=$work/sig$sig
  start_and_wait "$dir"
  kill -"$sig" "$pid" 2> /dev/null
  wait "$pid" 2> /dev/null
  rc=$?
  faults=$((faults + 1))
  if [ "$rc" -eq 1 ] && grep -q "error: stopped by a signal after writing a checkpoint" "$dir.log"; then
    pass "SIG$sig: exit 1, \"stopped by a signal after writing a checkpoint\""
  else
    fail "SIG$sig: exit $rc, $(tail -1 "$dir.log")"
  fi
  grep -q "interrupted: checkpoint written to $dir/checkpoint.h5" "$dir.log" && pass "SIG$sig: the report names the checkpoint" \
    || fail "SIG$sig: the report does not name the checkpoint"
  restart_and_compare "SIG$sig" "$dir"
done

echo "  ($((SECONDS - start)) s)"
# 4. Damaged files. Each damage is a copy of the reference's checkpoint or run file.
ck=$work/ref/checkpoint.h5
runh5=$work/ref/run.h5
damage() {  # damage SRC DST OP ARG: truncate to ARG bytes, append ARG zero bytes, or flip the byte at ARG
  local src=$1 dst=$2 op=$3 arg=$4
  case $op in
    truncate) head -c "$arg" "$src" > "$dst" ;;
    append) { cat "$src"; head -c "$arg" /dev/zero; } > "$dst" ;;
    flip)
      cp "$src" "$dst"
      local at=$((arg % $(stat -c %s "$src"))) byte
      byte=$(od -An -tu1 -j "$at" -N 1 "$src" | tr -d ' ')
      printf "\\$(printf '%03o' $((byte ^ 255)))" | dd of="$dst" bs=1 seek="$at" conv=notrunc status=none ;;
  esac
}
expect_refused() {  # expect_refused LABEL FILE COMMAND...: a damaged file, exit 1
  expect_refused_rc 1 "$@"
}
expect_refused_rc() {  # expect_refused_rc RC LABEL FILE COMMAND...
  local want=$1 label=$2 file=$3
  shift 3
  rm -rf "$work/dmg-out"
  "$@" > "$work/dmg.log" 2>&1
  local rc=$?
  faults=$((faults + 1))
  if [ "$rc" -ge 128 ]; then
    fail "$label: crashed (exit $rc): $(tail -1 "$work/dmg.log")"
  elif [ "$rc" -ne "$want" ]; then
    fail "$label: exit $rc, expected $want: $(tail -1 "$work/dmg.log")"
  elif ! grep -q "error: .*$file" "$work/dmg.log"; then
    fail "$label: the message does not name $file: $(tail -1 "$work/dmg.log")"
  elif [ -e "$work/dmg-out/final.csv" ]; then
    fail "$label: went on and wrote results"
  else
    pass "$label: $(grep 'error: ' "$work/dmg.log" | head -1 | sed "s|$work/||g" | cut -c1-110)"
  fi
}
ck_size=$(stat -c %s "$ck")
run_size=$(stat -c %s "$runh5")
for n in 0 10 100 511 512 1000 $((ck_size / 2)) $((ck_size - 1)); do
  damage "$ck" "$work/ck-trunc-$n.h5" truncate "$n"
  expect_refused "checkpoint truncated to $n bytes" "ck-trunc-$n.h5" \
    "$bin" restart "$work/ck-trunc-$n.h5" -o "$work/dmg-out" --progress none --no-plot
done
damage "$ck" "$work/ck-long.h5" append 16
expect_refused "checkpoint with 16 bytes appended" "ck-long.h5" "$bin" restart "$work/ck-long.h5" -o "$work/dmg-out" --progress none --no-plot
for at in 0 25 60 100 600 2000 $((ck_size / 3)) $((ck_size / 2)) $((ck_size - 8)) $((RANDOM * 32768 + RANDOM)); do
  damage "$ck" "$work/ck-flip-$at.h5" flip "$at"
  expect_refused "checkpoint with byte $((at % ck_size)) flipped" "ck-flip-$at.h5" \
    "$bin" restart "$work/ck-flip-$at.h5" -o "$work/dmg-out" --progress none --no-plot
done
expect_refused "run file given as the checkpoint" "run.h5" "$bin" restart "$runh5" -o "$work/dmg-out" --progress none --no-plot
# No checkpoint there, or not a file: bad input (exit 2), as a missing scene.
expect_refused_rc 2 "a folder given as the checkpoint" "ref" "$bin" restart "$work/ref" -o "$work/dmg-out" --progress none --no-plot
expect_refused_rc 2 "a missing checkpoint" "nothing.h5" "$bin" restart "$work/nothing.h5" -o "$work/dmg-out" --progress none --no-plot
for n in 0 8 100 1000 $((run_size / 2)) $((run_size - 1)); do
  damage "$runh5" "$work/run-trunc-$n.h5" truncate "$n"
  expect_refused "run file truncated to $n bytes (compare)" "run-trunc-$n.h5" \
    "$bin" compare "$work/run-trunc-$n.h5" -o "$work/dmg-out" --no-plot
done
for at in 0 8 40 100 $((run_size / 3)) $((run_size / 2)) $((run_size - 8)); do
  damage "$runh5" "$work/run-flip-$at.h5" flip "$at"
  "$bin" compare "$work/run-flip-$at.h5" -o "$work/dmg-ok" --no-plot > "$work/dmg.log" 2>&1
  rc=$?
  faults=$((faults + 1))
  # A flipped byte in a run file's data goes unseen (run files carry no checksum): compare then
  # succeeds on damaged numbers. It must never crash, and a refusal must name the file.
  if [ "$rc" -ge 128 ]; then fail "run file with byte $at flipped (compare): crashed (exit $rc)"
  elif [ "$rc" -eq 0 ]; then echo "  note  run file with byte $at flipped (compare): read without notice (no checksum on run files)"
  elif grep -q "error: .*run-flip-$at.h5" "$work/dmg.log"; then pass "run file with byte $at flipped (compare): $(grep 'error: ' "$work/dmg.log" | head -1 | sed "s|$work/||g" | cut -c1-100)"
  else fail "run file with byte $at flipped (compare): exit $rc, $(tail -1 "$work/dmg.log")"; fi
done

# The run file of a killed run (never closed) reads up to its last flush, or is refused by name.
for k in 1 2 3; do
  "$bin" compare "$work/kill$k/run.h5" -o "$work/dmg-ok" --no-plot > "$work/dmg.log" 2>&1
  rc=$?
  if [ "$rc" -ge 128 ]; then fail "killed run $k's run file (compare): crashed (exit $rc)"
  elif [ "$rc" -eq 0 ] || grep -q "error: .*kill$k/run.h5" "$work/dmg.log"; then pass "killed run $k's run file (compare): exit $rc"
  else fail "killed run $k's run file (compare): exit $rc, $(tail -1 "$work/dmg.log")"; fi
done

echo "crash_safety: $checks checks, $faults faults injected, $failures failed, $((SECONDS - start)) s"
[ "$failures" -eq 0 ]
