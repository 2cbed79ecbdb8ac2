#!/usr/bin/env bash
# The whole test suite: install what is missing, build the release and the ASan+UBSan presets,
# run every test in both. Exit status 0 only if every test passed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
jobs=$(nproc)
for preset in release asan; do
  echo "=== $preset: configure and build"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  echo "=== $preset: test"
  ctest --preset "$preset" -j "$jobs" --timeout 900
done
echo "=== all tests passed (release and asan)"
