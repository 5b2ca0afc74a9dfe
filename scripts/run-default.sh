#!/usr/bin/env bash
# The main job: install, build, then run the default thesis sieving scene into out/thesis-sieve.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
TARGETS=sievedem_cli bash scripts/build.sh
./build/sievedem run scenes/thesis-sieve.toml -o out/thesis-sieve "$@"
