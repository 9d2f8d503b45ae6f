#!/usr/bin/env bash
# Installs missing Debian packages, then configures (once) and builds the release preset.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
if [ ! -f build/CMakeCache.txt ]; then
  cmake --preset release
fi
cmake --build --preset release
