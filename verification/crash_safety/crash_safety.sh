#!/usr/bin/env bash
# Crash safety of a sieving run (issues 8 and 12), on the thesis bed shaken for 0.12 s with an output row
# and a checkpoint every 0.01 s:
#   1. an uninterrupted reference run;
#   2. SIGKILL at a random moment after the first checkpoint, then `sievedem restart` from the last
#      checkpoint, into another folder (odd kills) or the same one (even kills): every output must equal
#      the reference's: each dataset and attribute of run.h5 bit for bit (h5_digest), series.csv,
#      final.csv, profiles_long_term.csv, run.xdmf byte for byte (CRASH_KILLS times, default 3);
#   3. SIGTERM at a random moment, and SIGINT between two output rows just after a sphere passed (issue
#      12 item 1: the passages since the last row were lost): exit 1 with "stopped by a signal", a
#      readable checkpoint, and a restart (into the same folder) whose outputs all equal the reference's;
#   4. truncated, extended and bit-flipped checkpoint and run files: `restart` (checkpoint, run file)
#      and `compare` (run file, sealed at close: issue 12 item 13) exit 1 with a message naming the
#      file, create no output folder, and never crash (a signal, exit >= 128) or go on with part of
#      the data; a restart beside a missing or damaged run.h5 is refused naming it; settings that
#      shape the checkpointed state are refused with exit 2 naming the key (issue 12 item 2);
#   5. the SIGKILL test of 2 for a CVODE run (issue 14 item 8), and a SIGTERM one whose restart says
#      that it is not bit for bit (its checkpoint lies between checkpoint times).
#   6. a bed sorted in space every 50 steps (neighbor.sort_every): two SIGKILLs, every output as above.
# Usage: crash_safety.sh SIEVEDEM SOURCE_DIR WORK_DIR H5_DIGEST
#   CRASH_SEED=n repeats a run's random moments; CRASH_KILLS=n sets the number of SIGKILLs (default 3).
set -uo pipefail
bin=$1
src=$2
work=$3
digest=$4
scene=$src/scenes/thesis-sieve.toml
packing=$src/scenes/thesis-sieve-packing.csv
duration=0.12  # long enough that a SIGINT seen on the progress line lands before the end (below)
interval=0.01  # the scene's output.interval
sets=(--set run.duration=$duration --set output.checkpoint_interval=0.01 --progress none --no-plot)
seed=${CRASH_SEED:-$(( $(date +%s) % 100000 ))}
kills=${CRASH_KILLS:-3}
RANDOM=$seed
rm -rf "$work"
mkdir -p "$work"
start=$SECONDS
failures=0
checks=0
faults=0

pass() { checks=$((checks + 1)); printf '  ok    %s\n' "$1"; }
fail() { checks=$((checks + 1)); failures=$((failures + 1)); printf '  FAIL  %s\n' "$1"; }

echo "crash_safety: seed $seed (CRASH_SEED=$seed repeats it), $kills kills"

# 1. Reference.
if "$bin" shake "$scene" --from "$packing" -o "$work/ref" "${sets[@]}" > "$work/ref.log" 2>&1; then
  pass "reference run to t = $duration s"
else
  fail "reference run: $(tail -1 "$work/ref.log")"
  exit 1
fi
if ! "$digest" "$work/ref/run.h5" > "$work/ref.digest"; then
  fail "reference run.h5 cannot be digested"
  exit 1
fi
ref_passages=$(grep -o '^[0-9]* of [0-9]* particles passed' "$work/ref.log" | cut -d' ' -f1)
echo "  reference: $(wc -l < "$work/ref.digest") datasets, groups and attributes in run.h5, $ref_passages passages"

# Every output of $2 equals the reference's: run.h5's datasets and attributes (values bit for bit),
# series.csv, final.csv, profiles_long_term.csv, run.xdmf (bytes); and run.h5 is sealed.
ref=$work/ref  # the reference run the comparisons use (section 5: the CVODE one)
same_outputs() {
  local label=$1 dir=$2 bad="" f
  if ! "$digest" "$dir/run.h5" > "$dir.digest" 2> "$dir.digest.err"; then
    bad+=" run.h5 unreadable ($(tail -1 "$dir.digest.err"))"
  elif ! cmp -s "$ref.digest" "$dir.digest"; then
    bad+=" run.h5 [$(diff "$ref.digest" "$dir.digest" | grep '^[<>]' | cut -d' ' -f2 | sort -u | head -4 | tr '\n' ' ')]"
  fi
  [ "$(head -c 13 "$dir/run.h5" 2> /dev/null)" = "sievedem-run" ] || bad+=" run.h5 not sealed"
  for f in series.csv final.csv profiles_long_term.csv run.xdmf; do cmp -s "$ref/$f" "$dir/$f" || bad+=" $f"; done
  if [ -z "$bad" ]; then
    pass "$label: every output equals the uninterrupted run's (run.h5 $(wc -l < "$dir.digest") entries, series, final, profiles, xdmf)"
  else
    fail "$label: differs from the uninterrupted run:$bad"
  fi
}

# Starts a shake into $1 in the background, waits for its first checkpoint, then a random 0-0.3 s.
start_and_wait() {
  "$bin" shake "$scene" --from "$packing" -o "$1" "${sets[@]}" > "$1.log" 2>&1 &
  pid=$!
  while kill -0 "$pid" 2> /dev/null && [ ! -f "$1/checkpoint.h5" ]; do sleep 0.01; done
  sleep "0.$(printf '%03d' $((RANDOM % 300)))"
}

# Restarts from $2/checkpoint.h5 into $3 and compares every output with the reference.
# A run the kill came too late for (it had ended, exit 0) leaves its final checkpoint: restarting a
# finished run is refused (exit 2, naming the longer run.duration it needs) and must leave the
# finished outputs as they are, equal to the uninterrupted run's.
restart_and_compare() {
  local label=$1 dir=$2 out=$3 ended=${4:-0}
  "$bin" restart "$dir/checkpoint.h5" -o "$out" --set run.duration=$duration --progress none --no-plot \
      > "$out.restart.log" 2>&1
  local rc=$?
  if [ "$ended" = 1 ]; then
    if [ $rc -eq 2 ] && grep -q "at the end of its run" "$out.restart.log"; then
      pass "$label: the restart of the finished run is refused (exit 2)"
    else
      fail "$label: the restart of a finished run exited $rc: $(tail -1 "$out.restart.log")"
    fi
    same_outputs "$label (finished run, its outputs after the refused restart)" "$dir"
    return
  fi
  if [ $rc -ne 0 ]; then
    fail "$label: restart failed: $(tail -1 "$out.restart.log")"
    return
  fi
  restart_from=$(grep -o 'at t = [0-9.e+-]* s' "$out.restart.log" | head -1 | cut -d' ' -f4)
  same_outputs "$label (restart from t = $restart_from s into $( [ "$out" = "$dir" ] && echo the same || echo another ) folder)" "$out"
}

# SIGKILLs a shake into $2 at a random moment after its first checkpoint; sets rc and ended (1: the
# run had finished before the signal, exit 0).
sigkill_run() {
  local label=$1
  start_and_wait "$2"
  kill -KILL "$pid" 2> /dev/null
  wait "$pid" 2> /dev/null
  rc=$?
  faults=$((faults + 1))
  if [ "$rc" -eq 137 ]; then pass "$label: SIGKILL mid-run (exit 137)"; else echo "  note  $label: the run had ended (exit $rc)"; fi
  ended=0; [ "$rc" -eq 0 ] && ended=1
}

# Restarts kill $3's run in $2 into another folder (odd kills) or the same one (even kills).
restart_kth() {
  if [ $(($3 % 2)) -eq 1 ]; then restart_and_compare "$1" "$2" "$2-restart" "$4"
  else restart_and_compare "$1" "$2" "$2" "$4"; fi
}

echo "  ($((SECONDS - start)) s)"
# 2. SIGKILL.
for k in $(seq 1 "$kills"); do
  dir=$work/kill$k
  sigkill_run "kill $k" "$dir"
  ls "$dir"/checkpoint.h5.tmp.* > /dev/null 2>&1 && echo "  note  kill $k: a temporary checkpoint was left (the rename never happened)"
  [ $k -le 3 ] && cp "$dir/run.h5" "$work/killed-run-$k.h5"  # the killed run's own file, for section 4
  restart_kth "kill $k" "$dir" "$k" $ended
done

echo "  ($((SECONDS - start)) s)"
# 3. SIGTERM at a random moment.
dir=$work/sigTERM
start_and_wait "$dir"
kill -TERM "$pid" 2> /dev/null
wait "$pid" 2> /dev/null
rc=$?
faults=$((faults + 1))
check_signal_exit() {
  local sig=$1 dir=$2 rc=$3
  if [ "$rc" -eq 1 ] && grep -q "error: stopped by a signal after writing a checkpoint" "$dir.log"; then
    pass "SIG$sig: exit 1, \"stopped by a signal after writing a checkpoint\""
  else
    fail "SIG$sig: exit $rc, $(tail -1 "$dir.log")"
  fi
  grep -q "interrupted: checkpoint written to $dir/checkpoint.h5" "$dir.log" && pass "SIG$sig: the report names the checkpoint" \
    || fail "SIG$sig: the report does not name the checkpoint"
}
check_signal_exit TERM "$dir" "$rc"
restart_and_compare "SIGTERM" "$dir" "$dir"

# SIGINT between two output rows, once a sphere has passed since the last row (issue 12 item 1). The
# progress bar shows t and the spheres left ("N left") about every 0.1 s of wall time; the reference's series.csv
# has the spheres left at each row (column 12, particles_remaining).
dir=$work/sigINT
# The progress line lags the run by up to 0.1 s of wall time (its refresh) plus the loop's sleep, so a
# signal sent near the end can arrive after the run has finished (exit 0). The first passages come
# after 0.04 s; at 0.06 s, which the run now covers in 0.4 s of wall time (a lag of about 0.015 s of
# the run), CI had one try arrive late and the next see no moment in time (2026-12-25). Each try that
# sends nothing, or too late, is repeated, at most 8 times.
for attempt in 1 2 3 4 5 6 7 8; do
  rm -rf "$dir" "$dir.log" "$dir.progress"
  "$bin" shake "$scene" --from "$packing" -o "$dir" --set run.duration=$duration --set output.checkpoint_interval=0.01 \
    --progress bar --no-plot > "$dir.log" 2> "$dir.progress" &
  pid=$!
  sent=""
  while kill -0 "$pid" 2> /dev/null; do
    sleep 0.02
    read -r t left < <(tr '\r' '\n' < "$dir.progress" | grep -o 't = [0-9.]* s, m_t = [0-9.]*, N_on [0-9]*, [0-9]* left' | tail -1 |
      awk '{print $3, $10}') || continue
    [ -n "${left:-}" ] || continue
    at_row=$(awk -F, -v t="$t" -v dt=$interval 'NR > 1 && $1 <= t + 1e-9 { n = $12 } END { print n }' "$work/ref/series.csv")
    next_row=$(awk -v t="$t" -v dt=$interval 'BEGIN { printf "%.6f", (int(t / dt + 1e-9) + 1) * dt }')
    if [ -n "$at_row" ] && [ "$left" -lt "${at_row%.*}" ] && awk -v t="$t" -v n="$next_row" 'BEGIN { exit !(n - t > 0.003) }'; then
      kill -INT "$pid" 2> /dev/null
      sent="at t ~ $t s, $((${at_row%.*} - left)) sphere(s) passed since the row before"
      break
    fi
  done
  wait "$pid" 2> /dev/null
  rc=$?
  if [ -z "$sent" ]; then
    echo "  note  SIGINT attempt $attempt: the run ended (exit $rc) before a moment was seen: again"
  elif [ "$rc" -eq 0 ] && grep -q "done in" "$dir.progress" "$dir.log"; then
    echo "  note  SIGINT attempt $attempt arrived after the run had ended (exit 0): again"
    sent=""
  else
    break
  fi
done
tr '\r' '\n' < "$dir.progress" >> "$dir.log"  # the error line went to stderr with the bar
faults=$((faults + 1))
if [ -z "$sent" ]; then
  fail "SIGINT: in 8 runs no signal landed between two rows after a passage (the last ended with exit $rc)"
else
  echo "  note  SIGINT sent $sent"
  check_signal_exit INT "$dir" "$rc"
  restart_and_compare "SIGINT between rows" "$dir" "$dir"
  passed=$(grep -o '^[0-9]* of [0-9]* particles passed' "$dir.restart.log" | head -1)
  [ "${passed%% *}" = "$ref_passages" ] && pass "SIGINT between rows: the restarted run reports $passed (as the reference)" \
    || fail "SIGINT between rows: the restarted run reports $passed, the reference $ref_passages"
fi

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
# The run file is sealed at close (issue 12 item 13): a flipped byte anywhere is refused by name.
for at in 0 8 40 100 600 $((run_size / 3)) $((run_size / 2)) $((run_size - 8)) $((RANDOM * 32768 + RANDOM)); do
  damage "$runh5" "$work/run-flip-$at.h5" flip "$at"
  expect_refused "run file with byte $((at % run_size)) flipped (compare)" "run-flip-$at.h5" \
    "$bin" compare "$work/run-flip-$at.h5" -o "$work/dmg-out" --no-plot
done
damage "$runh5" "$work/run-long.h5" append 16
expect_refused "run file with 16 bytes appended (compare)" "run-long.h5" "$bin" compare "$work/run-long.h5" -o "$work/dmg-out" --no-plot

# A restart continues the run file beside the checkpoint (issue 12 item 5): a missing, damaged or
# foreign one is refused naming it, before any output is written.
mkdir -p "$work/no-run" "$work/bad-run" "$work/other-run"
cp "$ck" "$work/no-run/checkpoint.h5"
cp "$ck" "$work/bad-run/checkpoint.h5"
damage "$runh5" "$work/bad-run/run.h5" flip $((run_size / 2))
cp "$ck" "$work/other-run/checkpoint.h5"
cp "$work/killed-run-1.h5" "$work/other-run/run.h5"  # a shorter run's file
expect_refused "restart beside no run.h5" "no-run/run.h5" \
  "$bin" restart "$work/no-run/checkpoint.h5" -o "$work/dmg-out" --progress none --no-plot
expect_refused "restart beside a damaged run.h5" "bad-run/run.h5" \
  "$bin" restart "$work/bad-run/checkpoint.h5" -o "$work/dmg-out" --progress none --no-plot
expect_refused "restart beside another (shorter) run's run.h5" "other-run/run.h5" \
  "$bin" restart "$work/other-run/checkpoint.h5" -o "$work/dmg-out" --progress none --no-plot

# Settings that shape the checkpointed diagnostics cannot change on restart (issue 12 item 2: zones =
# 400 read 400 zones' sums from a 40-zone checkpoint): exit 2 naming the key, no output folder.
for set in output.zones=400 output.zones=5000 output.zone_height=0.02 output.interval=0.005; do
  rm -rf "$work/dmg-out"
  "$bin" restart "$ck" -o "$work/dmg-out" --set "$set" --set run.duration=0.08 --progress none --no-plot > "$work/dmg.log" 2>&1
  rc=$?
  faults=$((faults + 1))
  if [ "$rc" -eq 2 ] && grep -q "error: .*${set%%=*}: .*cannot change on restart" "$work/dmg.log" && [ ! -e "$work/dmg-out" ]; then
    pass "restart --set $set: exit 2, $(grep 'error: ' "$work/dmg.log" | head -1 | cut -c1-90)"
  else
    fail "restart --set $set: exit $rc, $(tail -1 "$work/dmg.log")"
  fi
done

# The run file of a killed run (never closed, so never sealed) reads up to its last flush, and compare
# says it read it without a checksum; or it is refused by name.
for k in $(seq 1 $((kills < 3 ? kills : 3))); do
  "$bin" compare "$work/killed-run-$k.h5" -o "$work/dmg-ok" --no-plot > "$work/dmg.log" 2>&1
  rc=$?
  if [ "$rc" -ge 128 ]; then fail "killed run $k's run file (compare): crashed (exit $rc)"
  elif [ "$rc" -eq 0 ] && grep -q "has no seal" "$work/dmg.log"; then pass "killed run $k's run file (compare): exit 0, read without its seal (noted)"
  elif [ "$rc" -eq 0 ]; then fail "killed run $k's run file (compare): exit 0 without the note that the seal is absent"
  elif grep -q "error: .*killed-run-$k.h5" "$work/dmg.log"; then pass "killed run $k's run file (compare): exit $rc, refused by name"
  else fail "killed run $k's run file (compare): exit $rc, $(tail -1 "$work/dmg.log")"; fi
done

# 5. A CVODE run (issue 14 item 8): CVODE starts afresh at every checkpoint time in the uninterrupted
# run too, from the checkpoint's own save, so a SIGKILLed run restarted from its last checkpoint writes
# the same outputs bit for bit. Six spheres dropped on the shaken mesh for 0.3 s (about 1 s of wall
# time), a checkpoint every 0.03 s. A SIGTERM checkpoint is taken between checkpoint times, where the
# uninterrupted run did not restart CVODE: its restart must say that it is not bit for bit.
echo "  ($((SECONDS - start)) s)"
# Both CVODE Adams and ARKODE's explicit Runge–Kutta (method "erk", a fresh ERKStep memory at the
# save in both runs, the same way).
for method in adams erk; do
  echo "  CVODE (method $method, rtol 1e-6):"
  scene=$src/verification/crash_safety/cvode-bed.toml
  packing=$src/verification/crash_safety/cvode-bed-packing.csv
  duration=0.3
  sets=(--set run.duration=$duration --set "integrator.method=\"$method\"" --progress none --no-plot)
  ref=$work/cvode-$method-ref
  if "$bin" shake "$scene" --from "$packing" -o "$ref" "${sets[@]}" > "$ref.log" 2>&1 && "$digest" "$ref/run.h5" > "$ref.digest"; then
    pass "CVODE $method reference run to t = $duration s ($(grep -c . "$ref/series.csv") series lines)"
    for k in $(seq 1 "$kills"); do
      dir=$work/cvode-$method-kill$k
      sigkill_run "CVODE $method kill $k" "$dir"
      restart_kth "CVODE $method kill $k" "$dir" "$k" $ended
      grep -q "not bit for bit" "$dir"*.restart.log && fail "CVODE $method kill $k: the restart from a periodic checkpoint says it is not bit for bit"
    done
    dir=$work/cvode-$method-sigTERM
    start_and_wait "$dir"
    kill -TERM "$pid" 2> /dev/null
    wait "$pid" 2> /dev/null
    rc=$?
    faults=$((faults + 1))
    if [ "$rc" -eq 1 ]; then
      # Between checkpoint times the restart must say that it is not bit for bit; a signal that came
      # just after a checkpoint time was written leaves that checkpoint, which is exact: then the
      # restart must say nothing and be bit for bit.
      "$bin" restart "$dir/checkpoint.h5" -o "$dir" --progress none --no-plot > "$dir.restart.log" 2>&1
      restart_rc=$?
      restart_from=$(grep -o 'at t = [0-9.e+-]* s' "$dir.restart.log" | head -1 | cut -d' ' -f4)
      if [ $restart_rc -ne 0 ]; then
        fail "CVODE $method SIGTERM: restart failed: $(tail -1 "$dir.restart.log")"
      elif grep -q "not bit for bit" "$dir.restart.log"; then
        pass "CVODE $method SIGTERM: the restart from the signal's checkpoint (t = $restart_from s) says it is not bit for bit"
      else
        same_outputs "CVODE $method SIGTERM (checkpoint at t = $restart_from s, exact: the restart says nothing)" "$dir"
      fi
    else
      echo "  note  CVODE $method SIGTERM: the run had ended (exit $rc)"
    fi
  else
    fail "CVODE $method reference run: $(tail -1 "$ref.log")"
  fi
done

# A spatially sorted bed (neighbor.sort_every, on by default from 2000 spheres; here forced on the
# 611 so that every output is checked): the checkpoint holds the sorted arrays and their ranks, and a
# restart must sort where the uninterrupted run did, so every output stays bit for bit.
echo "  sorted bed (neighbor.sort_every = 50 steps):"
scene=$src/scenes/thesis-sieve.toml
packing=$src/scenes/thesis-sieve-packing.csv
duration=0.06
sets=(--set run.duration=$duration --set output.checkpoint_interval=0.01 --set neighbor.sort_every=50 --progress none --no-plot)
ref=$work/sorted-ref
if "$bin" shake "$scene" --from "$packing" -o "$ref" "${sets[@]}" > "$ref.log" 2>&1 && "$digest" "$ref/run.h5" > "$ref.digest"; then
  pass "sorted reference run to t = $duration s"
  for k in 1 2; do
    dir=$work/sorted-kill$k
    sigkill_run "sorted kill $k" "$dir"
    restart_kth "sorted kill $k" "$dir" "$k" $ended
  done
else
  fail "sorted reference run: $(tail -1 "$ref.log")"
fi

echo "crash_safety: $checks checks, $faults faults injected, $failures failed, $((SECONDS - start)) s"
[ "$failures" -eq 0 ]
