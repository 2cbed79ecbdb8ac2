#!/bin/bash
# A juggler campaign as a Slurm array job: each array task runs one shard of the campaign (the
# shard comes from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT), on the task's CPUs.
#
#   sbatch --array=0-9 scripts/campaign.sbatch cfg/campaigns/paper-starts.yaml out/paper-starts
#   # when all tasks are done (or: sbatch --dependency=afterok:JOBID --wrap "..."):
#   juggler campaign merge --out out/paper-starts out/paper-starts/shard-*
#
# The merged episodes.csv and summary.md are byte-identical to a run on one machine
# (`juggler campaign FILE --out DIR`). JUGGLER names the binary (default: juggler on PATH);
# further arguments go to `juggler campaign` (--episodes, --duration, --data-dir ...).
#SBATCH --job-name=juggler-campaign
#SBATCH --cpus-per-task=1
#SBATCH --output=juggler-campaign-%A_%a.log
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: sbatch --array=0-(N-1) $0 CAMPAIGN_FILE OUT_DIR [juggler campaign options]" >&2
  exit 64
fi
file=$1
out=$2
shift 2
exec "${JUGGLER:-juggler}" campaign "$file" --out "$out" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet "$@"
