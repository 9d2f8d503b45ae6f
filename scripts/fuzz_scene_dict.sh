#!/usr/bin/env bash
# Writes tests/fuzz/scene.dict, the scene fuzzer's dictionary, from `sphfdem schema` (the one
# declaration of every section, key and choice), so that libFuzzer splices real names into its
# inputs. Run after a change to the scene's keys:  bash scripts/fuzz_scene_dict.sh [SPHFDEM]
set -euo pipefail
cd "$(dirname "$0")/.."
sphfdem=${1:-build/bin/sphfdem}
out=tests/fuzz/scene.dict
{
  echo "# The scene reader's sections, keys and choices, from \`sphfdem schema\` (scripts/fuzz_scene_dict.sh)."
  "$sphfdem" schema | awk '
    /^\[/ { s = $1; gsub(/[][]/, "", s); print "\"[" s "]\""; print "\"[[" s "]]\""; next }
    /^  [a-z_]+ / { print "\"" $1 " = \""; print "\"" $1 "\"" }
    { while (match($0, /"[a-z_0-9]+"/)) { print substr($0, RSTART, RLENGTH); $0 = substr($0, RSTART + RLENGTH) } }
  ' | sort -u
  # TOML syntax the reader meets, and the harness's mark for overrides.
  printf '%s\n' '"true"' '"false"' '"[0, 0, 0]"' '"1e308"' '"inf"' '"nan"' '"-0.0"' '"\"\"\"\""' '"= {"' \
    '"\x0a#--set\x0a"' '"."'
} > "$out"
echo "[fuzz] wrote $out ($(grep -vc '^#' "$out") entries)"
