#!/usr/bin/env bash
# The main job: build if needed, run every verification case, write reports/ (result.json per
# case, summary.json, report.md with plots). Exit 0 when every case passes, 1 when one fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/bin/sphfdem verify "$@"
