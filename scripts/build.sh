#!/usr/bin/env bash
# Configures and builds gouge in build/ (Release, warnings as errors for the project's own code).
# Extra arguments go to CMake, e.g. scripts/build.sh -DGOUGE_SANITIZE=ON -B build-asan
set -euo pipefail
cd "$(dirname "$0")/.."
builddir=build
prev=""
for a in "$@"; do
  case "$prev" in -B) builddir="$a";; esac
  case "$a" in -B?*) builddir="${a#-B}";; esac
  prev="$a"
done
cmake -S . -B "$builddir" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" "$@" >/dev/null
cmake --build "$builddir" -j"$(nproc)"
