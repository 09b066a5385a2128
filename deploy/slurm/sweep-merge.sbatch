#!/bin/bash
# Joins the shards of a sweep (after the array job, --dependency=afterok):
#   granmix merge OUTDIR/*.shard > OUTDIR/sweep.out
# The merged bytes are those of the whole sweep run in one process.
#SBATCH --job-name=granmix-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail
outdir=$1
granmix=${GRANMIX:-granmix}
$granmix merge "$outdir"/*.shard >"$outdir/sweep.out.part"
mv "$outdir/sweep.out.part" "$outdir/sweep.out"
