#!/usr/bin/env bash
# The test job: install, build, then run the unit tests and the fast verification cases.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
cd build
ctest -L "unit|verification" -LE long --output-on-failure -j "$(nproc)"
