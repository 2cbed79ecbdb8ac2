#!/usr/bin/env bash
# The whole test suite: install what is missing, build the release and the ASan+UBSan presets,
# run every test in both (the two-process hardware-in-the-loop runs, label `hil`, in release only:
# they run in real time and ASan slows both processes several times; likewise the hostile FRI
# controller's suite, label `hostile`, about 130 s under ASan, whose codec paths the FRI fuzzers
# below cover under ASan+UBSan (kept out to hold the whole run under 50 minutes); the SocketCAN tests inside the
# qemu VM, label `vm`, in release only, after the other release tests, the closed loop over vcan
# among them; label `vm_closed_loop`, a Simbody measurement in the VM, is not run here; the Debian
# package built, installed into a fresh Debian 12 root and run there, label `package`, in release
# only: tests/package/deb_test.sh), then the
# driver tests (label `driver`: FRI, DDS, the emulator's parts) under ThreadSanitizer (preset `tsan`, only their targets
# built; suppressions in tests/tsan.supp, for Debian's uninstrumented libddsc only), then the
# aarch64 cross build's unit tests under qemu-aarch64 (preset aarch64), then the
# libFuzzer targets for a bounded time (FUZZ_SECONDS each, default 60). Exit status 0 only if every
# test passed.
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
    ctest --preset "$preset" -j "$jobs" --timeout 900 -LE 'hil|vm|package|hostile'
  else
    ctest --preset "$preset" -j "$jobs" --timeout 900 -LE vm
    echo "=== $preset: the SocketCAN tests in the VM (label vm)"
    ctest --preset "$preset" --timeout 900 -L '^vm$'
  fi
done
echo "=== tsan: configure, build the driver tests, run them (label driver)"
cmake --preset tsan >/dev/null
cmake --build --preset tsan -j "$jobs" --target juggler_fri_codec_tests juggler_fri_socket_tests \
  juggler_fri_alloc_tests dds_sample_check_test dds_loopback_test dds_interop_test juggler_emulator_tests \
  can_codec_test can_host_socket_test
ctest --preset tsan -j "$jobs" --timeout 900 -L driver
echo "=== aarch64: the cross build (hal, rt_core, cfg, the drivers) and its unit tests under qemu-aarch64"
scripts/install-deps.sh aarch64
cmake --preset aarch64 >/dev/null
cmake --build --preset aarch64 -j "$jobs"
file -b build/aarch64/bin/juggler_hal_tests | grep -q "ARM aarch64" ||
  { echo "test.sh: build/aarch64/bin/juggler_hal_tests is not an aarch64 binary: $(file -b build/aarch64/bin/juggler_hal_tests)" >&2; exit 1; }
ctest --preset aarch64 -j "$jobs" --timeout 900
echo "=== fuzz"
FUZZ_SECONDS=${FUZZ_SECONDS:-60} scripts/fuzz.sh
echo "=== all tests passed (release and asan, the driver tests under tsan) and the fuzzers found no crash"
