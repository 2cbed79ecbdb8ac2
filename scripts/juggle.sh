#!/usr/bin/env bash
# The main job: install what is missing, build the release preset, juggle 60 s in simulation with
# the default deployment, print the summary and write the plot. Extra arguments go to juggler
# (e.g. `scripts/juggle.sh --duration 600`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target juggler
mkdir -p out
set +e
build/release/bin/juggler --config cfg/sim.yaml --duration 60 --summary out/summary.json --log out "$@"
status=$?
set -e
echo "summary: out/summary.json  plot: out/juggle.png  telemetry: out/telemetry.csv (exit $status)"
exit $status
