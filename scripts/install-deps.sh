#!/usr/bin/env bash
# Installs the Debian packages sphfdem needs, only those missing. Idempotent; uses nothing but
# Debian's archive (apt-get). Needs root, or sudo.
#   bash scripts/install-deps.sh          the packages to build, test and verify
#   bash scripts/install-deps.sh --fuzz   those, and the fuzzing toolchain (scripts/fuzz.sh)
set -euo pipefail

packages=(
  g++ cmake make git pkg-config
  libeigen3-dev        # Eigen: vectors, small dense linear algebra
  libcgal-dev          # CGAL: Voronoi blocks of the check dam
  libhdf5-dev          # HDF5: snapshots (read by ParaView through XDMF)
  libgsl-dev           # GSL: seeded random numbers with a defined sequence
  libgdal-dev          # GDAL: DEM rasters (ESRI ASCII grid, GeoTIFF) for [terrain]
  libtomlplusplus-dev  # toml++: scene files with line numbers in every message
  libcli11-dev         # CLI11: the command line
  nlohmann-json3-dev   # nlohmann/json: result.json, run.json, summary.json
  libgtest-dev         # GoogleTest: unit tests
  gnuplot-nox          # gnuplot: the report's plots (PNG through cairo)
  python3-minimal      # python3: the tables of scripts/bench_compare.sh
)

# Optional: fuzzing the readers (scripts/fuzz.sh, the `fuzz` preset) needs clang with its
# libFuzzer and sanitizer runtimes, and clang's OpenMP (the project's CMake requires OpenMP).
# Not in the default list: building and testing need none of it.
fuzz_packages=(
  clang-14             # clang++-14: libFuzzer is part of clang
  libclang-rt-14-dev   # libFuzzer, ASan and UBSan runtimes
  libomp-14-dev        # OpenMP for clang (find_package(OpenMP) at configure)
)
for arg in "$@"; do
  case "$arg" in
    --fuzz) packages+=("${fuzz_packages[@]}") ;;
    *) echo "[deps] unknown option $arg; allowed: --fuzz" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "[deps] all Debian packages present"
  exit 0
fi

echo "[deps] installing: ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo_cmd=(sudo); else
    echo "[deps] not root and no sudo: install these packages first: ${missing[*]}" >&2
    exit 2
  fi
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
