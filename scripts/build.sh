#!/usr/bin/env bash
# Configures and builds sievedem into build/ (Release), using every core, through ccache when present.
# Arguments go to cmake's configure step; TARGETS (space-separated) builds only those targets.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/compiler-launcher.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${LAUNCHER[@]}" "$@"
targets=()
for t in ${TARGETS:-}; do targets+=(--target "$t"); done
cmake --build build -j "$(nproc)" "${targets[@]}"
