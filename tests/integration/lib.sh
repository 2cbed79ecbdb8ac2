# Sourced by the integration scripts (. "$(dirname "$0")/lib.sh"): their common start and checks.
# Each script collects failures in $fail and ends with `exit $fail`.

# start_work DIR: $work is DIR, emptied; $fail is 0.
start_work() {
  work=$1
  rm -rf "$work"; mkdir -p "$work"
  fail=0
}

# check NAME EXPECTED_STATUS ACTUAL_STATUS
check() {
  if [ "$2" != "$3" ]; then echo "FAIL $1: exit $3, expected $2"; fail=1; else echo "ok   $1"; fi
}

# write_campaign FILE NAME SEED: six 3 s episodes of $src/cfg/sim.yaml from a small start draw.
write_campaign() {
  cat > "$1" <<YAML
name: $2
config: $src/cfg/sim.yaml
episodes: 6
seed: $3
duration_s: 3
draw:
  start_radius_m: [0.0, 0.3]
  start_height_m: [0.9, 1.1]
  restitution: [0.8, 0.9]
YAML
}
