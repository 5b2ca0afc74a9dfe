#!/usr/bin/env bash
# The test job (CI runs exactly this): install, build, run the unit tests and the fast verification
# cases; then the unit tests again under AddressSanitizer + UBSan (scripts/ci-sanitize.sh, build-asan/)
# and a bounded libFuzzer run of the scene parser and the checkpoint reader (scripts/ci-fuzz.sh,
# build-fuzz/). SIEVEDEM_TEST_QUICK=1 skips the last two (a local edit-test loop).
# Environment passed on: SANITIZE_EXCLUDE, FUZZ_SECONDS (default here 20 per target), JOBS.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
(cd build && ctest -L "unit|verification" -LE long --output-on-failure -j "$(nproc)")
if [ "${SIEVEDEM_TEST_QUICK:-0}" != 1 ]; then
  bash scripts/ci-sanitize.sh
  FUZZ_SECONDS=${FUZZ_SECONDS:-20} bash scripts/ci-fuzz.sh
fi
