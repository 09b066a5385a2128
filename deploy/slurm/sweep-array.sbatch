#!/bin/bash
# One shard of a sweep per array task: task K of N runs
#   granmix [FORMAT] sweep --shard K/N REQUEST > OUTDIR/K.shard
# Submit with submit-sweep.sh (which also queues the merge), or by hand:
#   sbatch --array=1-N sweep-array.sbatch REQUEST OUTDIR [--csv|--ndjson]
# Each task is one process on one CPU (a sweep's points run one after the
# other; a simulate point uses the task's CPUs as threads).
#SBATCH --job-name=granmix-shard
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail
request=$1 outdir=$2
format=${3:-}
granmix=${GRANMIX:-granmix}
k=${SLURM_ARRAY_TASK_ID:?run this as an array job (sbatch --array=1-N)}
n=${SLURM_ARRAY_TASK_COUNT:?}
mkdir -p "$outdir"
# written aside and renamed: a shard that exists is complete
$granmix --threads "${SLURM_CPUS_PER_TASK:-1}" $format sweep --shard "$k/$n" "$request" \
    >"$outdir/$k.shard.part"
mv "$outdir/$k.shard.part" "$outdir/$k.shard"
