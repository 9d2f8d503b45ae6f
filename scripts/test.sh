#!/usr/bin/env bash
# The tests: build if needed, then ctest without the heavy and benchmark labels.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --preset release -j2 "$@"
