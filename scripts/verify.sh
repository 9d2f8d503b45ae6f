#!/usr/bin/env bash
# The main job: build if needed, run every verification case (the heavy ones included), write
# reports/ (result.json per case, summary.json, report.md with plots). Exit 0 when every case
# passes its gates and its regression series, 1 when one does not. With arguments, they go to
# `sphfdem verify` as they are (e.g. case names).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
if [ "$#" -eq 0 ]; then
  set -- --heavy
fi
./build/bin/sphfdem verify "$@"
