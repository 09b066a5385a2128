#!/bin/bash
# Queues a sharded sweep: an array job of N shards, then the merge job,
# which starts only when every shard succeeded (afterok).
#   deploy/slurm/submit-sweep.sh N REQUEST OUTDIR [--csv|--ndjson] [-- SBATCH-OPTIONS...]
# Prints the two job ids.  GRANMIX names the granmix program (default:
# granmix on the PATH of the jobs).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
n=$1 request=$2 outdir=$3
shift 3
format=
if [ $# -gt 0 ] && [ "$1" != -- ]; then
    format=$1
    shift
fi
[ $# -gt 0 ] && [ "$1" = -- ] && shift
mkdir -p "$outdir"
array=$(sbatch --parsable "$@" --array="1-$n" --output="$outdir/shard-%a.log" \
    "$here/sweep-array.sbatch" "$request" "$outdir" $format)
array=${array%%;*}
merge=$(sbatch --parsable "$@" --dependency="afterok:$array" --output="$outdir/merge.log" \
    "$here/sweep-merge.sbatch" "$outdir")
merge=${merge%%;*}
echo "$array $merge"
