#!/usr/bin/env bash
# A practice session (or a federation's archive) on a Slurm cluster: one
# `divelab batch` shard per array task, then the session report and the
# athlete store collected from the shards' shared folder.
#
#   jid=$(sbatch --parsable --array=0-7 scripts/slurm/session.sbatch SESSION OUT [batch options])
#   sbatch --dependency=afterany:$jid scripts/slurm/session.sbatch --collect OUT [--athletes DIR]
#
# SESSION is a folder of videos or a manifest; OUT must be on a file system
# every node sees. Task I of an array of N analyses the videos i with
# i mod N = I (divelab reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT),
# with as many videos at once as the task has CPUs. A task that is killed or
# preempted can simply be run again: finished videos are kept. afterany, not
# afterok: a shard with a failed video ends with exit status 1, and the
# collection still reports the rest.
#SBATCH --job-name=divelab-session
#SBATCH --cpus-per-task=2
#SBATCH --mem-per-cpu=2G
#SBATCH --time=04:00:00
#SBATCH --output=divelab-%x-%A_%a.log
set -euo pipefail
divelab="${DIVELAB:-divelab}"
if [ "${1:-}" = "--collect" ]; then
  [ $# -ge 2 ] || { echo "usage: session.sbatch --collect OUT [options]" >&2; exit 2; }
  exec "$divelab" batch --collect "$2" "${@:3}"
fi
[ $# -ge 2 ] || { echo "usage: session.sbatch SESSION OUT [batch options]" >&2; exit 2; }
session="$1"
out="$2"
shift 2
exec "$divelab" batch "$session" --out "$out" --jobs "${SLURM_CPUS_PER_TASK:-1}" "$@"
