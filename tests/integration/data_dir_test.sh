#!/usr/bin/env bash
# Data files are found beside the installed binary (<prefix>/share/juggler), in $JUGGLER_DATA_DIR
# or in --data-dir, never through the source tree.
# usage: data_dir_test.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -u
build=$1; src=$2
. "$(dirname "$0")/lib.sh"
start_work "$3"
mkdir -p "$work/cfgs" "$work/bare/bin"

cmake --install "$build" --prefix "$work/prefix" > "$work/install.log" 2>&1
check "cmake --install" 0 $?
[ -x "$work/prefix/bin/juggler" ] || { echo "FAIL no bin/juggler installed"; fail=1; }
[ -f "$work/prefix/share/juggler/robots/iiwa7.yaml" ] || { echo "FAIL no robot model installed"; fail=1; }
[ -f "$work/prefix/share/juggler/sim.yaml" ] || { echo "FAIL no sim.yaml installed"; fail=1; }

# A config whose robot is a bare name, in a folder with no robots/ near it.
printf 'base: %s\nrobot:\n  model: iiwa14\n' "$src/cfg/sim.yaml" > "$work/cfgs/c.yaml"

"$work/prefix/bin/juggler" --check-config "$work/cfgs/c.yaml" > "$work/out.txt" 2>&1
check "installed binary finds the model in <prefix>/share/juggler" 0 $?
grep -q "from $work/prefix/share/juggler/robots/iiwa14.yaml" "$work/out.txt" || { echo "FAIL wrong model: $(cat "$work/out.txt")"; fail=1; }

"$work/prefix/bin/juggler" --config "$work/prefix/share/juggler/sim.yaml" --duration 0.5 --quiet > /dev/null 2>&1
check "installed binary runs the installed sim.yaml" 0 $?

# The same binary with no data beside it: no path baked in at build time finds the model.
cp "$build/bin/juggler" "$work/bare/bin/juggler"
env -u JUGGLER_DATA_DIR "$work/bare/bin/juggler" --check-config "$work/cfgs/c.yaml" > /dev/null 2> "$work/err.txt"
check "no data directory: the bare name is a config error" 64 $?
grep -q "robot.model: expected a model file path (no data directory with robots/ was found.*got iiwa14" "$work/err.txt" || { echo "FAIL message: $(cat "$work/err.txt")"; fail=1; }

JUGGLER_DATA_DIR="$work/prefix/share/juggler" "$work/bare/bin/juggler" --check-config "$work/cfgs/c.yaml" > "$work/out.txt" 2>&1
check "JUGGLER_DATA_DIR" 0 $?
grep -q "from $work/prefix/share/juggler/robots/iiwa14.yaml" "$work/out.txt" || { echo "FAIL wrong model: $(cat "$work/out.txt")"; fail=1; }

env -u JUGGLER_DATA_DIR "$work/bare/bin/juggler" --data-dir "$work/prefix/share/juggler" --check-config "$work/cfgs/c.yaml" > /dev/null 2>&1
check "--data-dir" 0 $?

"$work/bare/bin/juggler" --data-dir "$work/nope" --check-config "$work/cfgs/c.yaml" > /dev/null 2> "$work/err.txt"
check "--data-dir that does not exist: exit 64" 64 $?
[ "$(wc -l < "$work/err.txt")" -eq 1 ] || { echo "FAIL more than one line: $(cat "$work/err.txt")"; fail=1; }

[ $fail -eq 0 ] && echo "data_dir_test: all checks passed"
exit $fail
