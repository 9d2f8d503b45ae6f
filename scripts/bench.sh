#!/usr/bin/env bash
# Benchmarks: build if needed, run `sphfdem bench` (throughput of the CaseDambreak dam break at
# three sizes on 1 and 2 threads, medians of 3 runs), write reports/benchmarks and the report.
# Takes several minutes; run it on an otherwise idle machine.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/bin/sphfdem bench "$@"
