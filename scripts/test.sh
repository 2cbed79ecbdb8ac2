#!/usr/bin/env bash
# The whole test suite: install what is missing, build the release and the ASan+UBSan presets,
# run every test in both (the two-process hardware-in-the-loop runs, label `hil`, in release only:
# they run in real time and ASan slows both processes several times), then the libFuzzer targets
# for a bounded time (FUZZ_SECONDS each, default 30). Exit status 0 only if every test passed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
jobs=$(nproc)
for preset in release asan; do
  echo "=== $preset: configure and build"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  echo "=== $preset: test"
  if [ "$preset" = asan ]; then
    ctest --preset "$preset" -j "$jobs" --timeout 900 -LE hil
  else
    ctest --preset "$preset" -j "$jobs" --timeout 900
  fi
done
echo "=== fuzz"
FUZZ_SECONDS=${FUZZ_SECONDS:-30} scripts/fuzz.sh
echo "=== all tests passed (release and asan) and the fuzzers found no crash"
