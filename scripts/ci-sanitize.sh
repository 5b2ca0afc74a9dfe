#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer: builds the unit tests with -DSIEVEDEM_SANITIZE=ON into
# build-asan/ (-O1, line tables, every UB report fatal) and runs ctest -L unit there, less the tests
# labelled `script` (Python only: no compiled code for the sanitizers to watch).
# Environment: JOBS (default nproc), SANITIZE_EXCLUDE (a ctest -E regex of tests to skip).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${JOBS:-$(nproc)}
start=$SECONDS
source scripts/compiler-launcher.sh
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Release -DSIEVEDEM_SANITIZE=ON "${LAUNCHER[@]}" \
  -DCMAKE_C_FLAGS_RELEASE="-O1 -g1" -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" \
  -DCMAKE_CXX_FLAGS="-fno-sanitize-recover=undefined" > /dev/null
cmake --build build-asan --target sievedem_cli sievedem_tests -j "$jobs"
built=$SECONDS
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
cd build-asan
exclude=()
[ -n "${SANITIZE_EXCLUDE:-}" ] && exclude=(-E "$SANITIZE_EXCLUDE")
ctest -L unit -LE "long|script" "${exclude[@]}" --output-on-failure -j "$jobs" --timeout 300
echo "ci-sanitize: build $((built - start)) s, unit tests $((SECONDS - built)) s"
