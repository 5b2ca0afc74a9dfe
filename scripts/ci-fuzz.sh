#!/usr/bin/env bash
# libFuzzer: builds fuzz/ with clang (ASan + UBSan + coverage) into build-fuzz/, writes the seed corpora
# (the shipped scenes, fuzz/corpus/, checkpoints from fuzz_make_seeds), replays every input kept in
# fuzz/regressions/ once, then fuzzes each target for FUZZ_SECONDS (default 60). A finding is written
# to build-fuzz/findings/ and fails the job; keep it in fuzz/regressions/<target>/ once fixed.
# Environment: JOBS (default nproc), FUZZ_SECONDS, FUZZ_TARGETS (default: fuzz_scene fuzz_checkpoint
# fuzz_packing fuzz_sweep).
# fuzz_checkpoint_sealed (on demand: FUZZ_TARGETS=fuzz_checkpoint_sealed) fuzzes libhdf5 behind a forged
# checksum; it finds libhdf5 1.10's own faults within a minute (a leak when H5Fopen fails, an overlapping
# memcpy in H5HG_read for a variable-length string attribute), which no damaged file reaches.
# fuzz_run_file (on demand: FUZZ_TARGETS=fuzz_run_file) fuzzes compare's run-file reader. A sealed run
# file is checked before libhdf5 parses it, but an unsealed one (a run still being written or killed)
# is not, and libhdf5 1.10 hangs on some damaged ones (over 2 minutes in H5HG_read under H5Aread of the
# vlen string attribute 'format', found within 30 s) and asks for multi-GB buffers on others (capped at
# 1 GiB here, as memory would be: the allocation fails and the read is refused).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc)}
seconds=${FUZZ_SECONDS:-60}
targets=(${FUZZ_TARGETS:-fuzz_scene fuzz_checkpoint fuzz_packing fuzz_sweep})
start=$SECONDS

# clang and its runtime (libFuzzer, sanitizers) from Debian.
if ! command -v clang++ > /dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a > /dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends clang libclang-rt-dev
fi

source scripts/compiler-launcher.sh
san="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DSIEVEDEM_FUZZ=ON "${LAUNCHER[@]}" \
  -DSIEVEDEM_OPENMP=OFF -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_FLAGS_RELEASE="-O1 -g1" -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  > /dev/null
cmake --build build-fuzz --target fuzz_scene fuzz_checkpoint fuzz_checkpoint_sealed fuzz_run_file fuzz_packing fuzz_sweep fuzz_make_seeds -j "$jobs"
built=$SECONDS

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/fuzz/lsan.supp}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
bin=build-fuzz/fuzz
corpus=build-fuzz/corpus
rm -rf "$corpus" build-fuzz/findings
mkdir -p "$corpus"/{fuzz_scene,fuzz_checkpoint,fuzz_checkpoint_sealed,fuzz_run_file,fuzz_packing,fuzz_sweep} build-fuzz/findings
cp scenes/*.toml scenes/sweeps/*.toml fuzz/corpus/scene/* "$corpus/fuzz_scene/" 2> /dev/null || true
cp fuzz/corpus/packing/* "$corpus/fuzz_packing/"
head -c 16000 scenes/thesis-sieve-packing.csv > "$corpus/fuzz_packing/thesis-sieve-packing-head.csv"
cp scenes/sweeps/*.toml fuzz/corpus/sweep/* "$corpus/fuzz_sweep/"
"$bin/fuzz_make_seeds" build-fuzz/seeds > /dev/null
cp build-fuzz/seeds/checkpoint/* "$corpus/fuzz_checkpoint/"
cp build-fuzz/seeds/sealed/* "$corpus/fuzz_checkpoint_sealed/"
cp build-fuzz/seeds/run/* "$corpus/fuzz_run_file/"

status=0
for t in "${targets[@]}"; do
  # Inputs that once failed, replayed once each.
  if compgen -G "fuzz/regressions/$t/*" > /dev/null; then
    "$bin/$t" -runs=1 fuzz/regressions/"$t"/* > "build-fuzz/$t-regressions.log" 2>&1 \
      || { echo "ci-fuzz: $t fails a kept regression input (build-fuzz/$t-regressions.log)"; status=1; }
  fi
  t0=$SECONDS
  # libhdf5 has no frame pointers: the suppression of its H5Fopen leak needs the slow unwinder.
  unwind=""
  [ "$t" = fuzz_checkpoint_sealed ] && unwind=":fast_unwind_on_malloc=0"
  # Run files are larger (chunked datasets): the seeds are ~150 KB.
  max_len=16384 limits=""
  [ "$t" = fuzz_run_file ] && max_len=262144 limits="-malloc_limit_mb=4096" unwind=":max_allocation_size_mb=1024"
  if ASAN_OPTIONS="$ASAN_OPTIONS$unwind" "$bin/$t" "$corpus/$t" -max_total_time="$seconds" -max_len=$max_len $limits -timeout=20 -rss_limit_mb=2048 \
      -artifact_prefix="build-fuzz/findings/$t-" -print_final_stats=1 > "build-fuzz/$t.log" 2>&1; then
    echo "ci-fuzz: $t: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "build-fuzz/$t.log" | grep -o '[0-9]*$') inputs in $((SECONDS - t0)) s, no finding"
  else
    echo "ci-fuzz: $t FOUND A PROBLEM (build-fuzz/$t.log, input in build-fuzz/findings/):"
    grep -E "ERROR|runtime error|threw|SUMMARY" "build-fuzz/$t.log" | head -5
    status=1
  fi
done
echo "ci-fuzz: build $((built - start)) s, fuzzing $((SECONDS - built)) s"
exit $status
