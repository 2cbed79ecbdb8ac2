#!/usr/bin/env bash
# Builds the libFuzzer targets (the `fuzz` preset: clang, ASan + UBSan) and runs each for a
# bounded time on the committed seed corpus. Exit status 0 only if no target crashed.
#   scripts/fuzz.sh            # 60 s per target
#   FUZZ_SECONDS=10 scripts/fuzz.sh
# New inputs go to a temporary directory; the committed corpus (tests/fuzz/corpus/) is only read.
# A crash leaves its input in build/fuzz/artifacts/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-60}
targets=(fri_monitor fri_command dds_sample can_frame)
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j 2 --target "${targets[@]/#/juggler_fuzz_}"
artifacts=build/fuzz/artifacts
mkdir -p "$artifacts"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for t in "${targets[@]}"; do
  echo "=== fuzz $t for ${seconds}s"
  mkdir -p "$work/$t"
  build/fuzz/bin/juggler_fuzz_"$t" "$work/$t" "tests/fuzz/corpus/$t" \
    -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=1024 \
    -artifact_prefix="$artifacts/$t-" -print_final_stats=1 2>&1 | tail -n 25
  # pipefail makes a crashing target fail the script here.
done
echo "=== fuzz: no crash in ${targets[*]}"
