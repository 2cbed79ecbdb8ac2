#!/bin/bash
# A campaign run as a Slurm array job on a one-node Slurm started here (slurmctld, slurmd,
# munged in a temp dir, no systemd), merged, must equal the same campaign run locally, byte for
# byte. Needs root (CI runs as root) and Debian's slurm-wlm and munge.
# Usage: slurm_campaign_test.sh JUGGLER SOURCE_DIR WORK_DIR
set -euo pipefail
juggler=$(readlink -f "$1")
src=$(readlink -f "$2")
work=$3
if [[ $(id -u) -ne 0 ]]; then
  echo "SKIP: the one-node Slurm needs root (CI runs as root)"
  exit 77
fi
for tool in slurmctld slurmd munged sbatch squeue scontrol; do
  command -v "$tool" >/dev/null || { echo "FAIL: $tool missing (scripts/install-deps.sh installs slurm-wlm and munge)"; exit 1; }
done
rm -rf "$work"
mkdir -p "$work"
work=$(readlink -f "$work")
chmod 755 "$work"

# 20 short episodes (5 s simulated each) from the paper's start distribution.
cat > "$work/test-campaign.yaml" <<YAML
name: slurm-test
config: $src/cfg/sim.yaml
episodes: 20
seed: 7
duration_s: 5
draw:
  start_radius_m: [0.0, 0.5]
  start_height_m: [0.9, 1.2]
  camera_latency_s: [0.005, 0.02]
YAML
data_dir=$(dirname "$juggler")/../share/juggler

echo "== local run"
"$juggler" campaign "$work/test-campaign.yaml" --out "$work/local" --jobs 2 --quiet --data-dir "$data_dir"

echo "== one-node Slurm"
pids=()
cleanup() {
  set +e
  [[ -n ${SLURM_CONF:-} ]] && scontrol shutdown >/dev/null 2>&1
  sleep 1
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  [[ -S $work/munge-run/munge.socket ]] && munged --stop --socket="$work/munge-run/munge.socket" >/dev/null 2>&1
  [[ -f $work/munge-run/munged.pid ]] && kill "$(cat "$work/munge-run/munged.pid")" 2>/dev/null
  wait 2>/dev/null
}
trap cleanup EXIT

mkdir -p "$work/munge-key" "$work/munge-run" "$work/slurm/state" "$work/slurm/spool" "$work/slurm/log"
chmod 700 "$work/munge-key"
chmod 755 "$work/munge-run"
dd if=/dev/urandom of="$work/munge-key/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge-key/munge.key"
munged --force --key-file="$work/munge-key/munge.key" --socket="$work/munge-run/munge.socket" \
  --pid-file="$work/munge-run/munged.pid" --log-file="$work/munge-key/munged.log" \
  --seed-file="$work/munge-key/munged.seed"

port=$((20000 + RANDOM % 20000))
export SLURM_CONF=$work/slurm/slurm.conf
cat > "$SLURM_CONF" <<CONF
ClusterName=jugglertest
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge-run/munge.socket
StateSaveLocation=$work/slurm/state
SlurmdSpoolDir=$work/slurm/spool
SlurmctldPidFile=$work/slurm/slurmctld.pid
SlurmdPidFile=$work/slurm/slurmd.pid
SlurmctldLogFile=$work/slurm/log/slurmctld.log
SlurmdLogFile=$work/slurm/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName=localhost CPUs=2 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -i > "$work/slurm/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost > "$work/slurm/log/slurmd.out" 2>&1 &
pids+=($!)

for _ in $(seq 1 60); do
  if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then break; fi
  sleep 0.5
done
sinfo -h -o '%P %T %c' || { echo "FAIL: Slurm did not come up"; tail -20 "$work/slurm/log/"*.log; exit 1; }

cd "$work"
job=$(JUGGLER="$juggler" sbatch --parsable --array=0-3 --output="$work/slurm/log/task-%a.out" \
  "$src/scripts/campaign.sbatch" "$work/test-campaign.yaml" "$work/slurm-out" --data-dir "$data_dir")
echo "submitted array job $job (4 shards)"
deadline=$((SECONDS + 240))
while [[ -n $(squeue -h -j "$job" 2>/dev/null) ]]; do
  if (( SECONDS > deadline )); then echo "FAIL: the array job did not finish in 240 s"; squeue; exit 1; fi
  sleep 1
done
shards=("$work"/slurm-out/shard-*)
if [[ ${#shards[@]} -ne 4 ]]; then
  echo "FAIL: expected 4 shard directories, got ${#shards[@]}"
  tail -5 "$work"/slurm/log/task-*.out
  exit 1
fi
"$juggler" campaign merge --out "$work/merged" "${shards[@]}"

echo "== compare"
cmp "$work/local/episodes.csv" "$work/merged/episodes.csv"
cmp "$work/local/summary.md" "$work/merged/summary.md"
rows=$(($(wc -l < "$work/merged/episodes.csv") - 1))
[[ $rows -eq 20 ]] || { echo "FAIL: merged table has $rows rows, expected 20"; exit 1; }
# Each shard ran its own episodes only: 5 rows each.
for s in "${shards[@]}"; do
  n=$(($(wc -l < "$s/episodes.csv") - 1))
  [[ $n -eq 5 ]] || { echo "FAIL: $s has $n rows, expected 5"; exit 1; }
done
echo "PASS: the Slurm array job's merged table equals the local run's (20 episodes, 4 shards)"
