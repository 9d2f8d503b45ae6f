#!/usr/bin/env bash
# Fuzzes the input readers (README, "Fuzzing the readers"):
#   bash scripts/fuzz.sh [SECONDS] [READER...]
# builds the libFuzzer harnesses (the `fuzz` preset: clang-14, ASan + UBSan, in build-fuzz/),
# then runs each reader's fuzzer for SECONDS (default 60), one after another, as one process at
# nice 10, and prints libFuzzer's final stats (FUZZ_RUNS=N: also stop after N executions). READER: scene stl obj gmsh dem_asc dem_tif
# (default: all). The inputs it generates stay in build-fuzz/corpus/<reader>/ (not committed);
# a finding is saved in build-fuzz/artifacts/<reader>/ and the script exits 1. To keep one, add
# it, minimised (-minimize_crash=1), to tests/fuzz/corpus/<reader>/, where the unit test
# fuzz_replay_<reader> replays it in every build.
set -euo pipefail
cd "$(dirname "$0")/.."

all_readers=(scene stl obj gmsh dem_asc dem_tif)
seconds=60
if [ $# -gt 0 ] && [[ "$1" =~ ^[0-9]+$ ]]; then
  seconds=$1
  shift
fi
if [ "$seconds" -lt 1 ]; then
  echo "[fuzz] SECONDS must be a whole number >= 1, not $seconds" >&2
  exit 2
fi
readers=("$@")
[ ${#readers[@]} -eq 0 ] && readers=("${all_readers[@]}")
for r in "${readers[@]}"; do
  if [[ ! " ${all_readers[*]} " =~ " $r " ]]; then
    echo "[fuzz] unknown reader \"$r\"; allowed: ${all_readers[*]} (and SECONDS first, a whole number)" >&2
    exit 2
  fi
done

bash scripts/install-deps.sh --fuzz
if [ ! -f build-fuzz/CMakeCache.txt ]; then
  cmake --preset fuzz
fi
cmake --build --preset fuzz

status=0
for r in "${readers[@]}"; do
  work=build-fuzz/corpus/$r
  artifacts=build-fuzz/artifacts/$r
  log=build-fuzz/fuzz-$r.log
  mkdir -p "$work" "$artifacts"
  # A hang is an input that runs 30 s: libFuzzer's timeout is wall time, and a fuzzer at nice 10
  # on a busy shared machine waits for the CPU (a 0.5 s CPU input once took 12 s there).
  args=(-max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 -print_final_stats=1
        -artifact_prefix="$artifacts/")
  [ -f "tests/fuzz/$r.dict" ] && args+=(-dict="tests/fuzz/$r.dict")
  # FUZZ_RUNS=N also stops a fuzzer after N executions, whichever comes first.
  [ -n "${FUZZ_RUNS:-}" ] && args+=(-runs="$FUZZ_RUNS")
  # The generated corpus first (libFuzzer writes new inputs there), the committed seeds second.
  # The inputs go to a file under TMPDIR (the readers take paths): /dev/shm keeps that in memory.
  cmd=(env TMPDIR="${FUZZ_TMPDIR:-/dev/shm}" nice -n 10 build-fuzz/bin/sphfdem_fuzz_"$r" "${args[@]}" "$work" "tests/fuzz/corpus/$r")
  echo "[fuzz] $r: ${cmd[*]}"
  if "${cmd[@]}" >"$log" 2>&1; then
    echo "[fuzz] $r: no finding in ${seconds} s"
  else
    echo "[fuzz] $r: FINDING (exit $?); the input is in $artifacts/, the report in $log" >&2
    grep -E "ERROR|FINDING|SUMMARY|Test unit written" "$log" | head -20 >&2 || true
    status=1
  fi
  grep -E "^stat::|Done [0-9]+ runs" "$log" || true
done
exit $status
