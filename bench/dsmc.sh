#!/usr/bin/env bash
# The simulation's speed and scaling: writes bench/DSMC.md (make bench, or
# make bench-dsmc alone; about 4 minutes on 2 cores, one of them under
# callgrind for the instruction counts).
#
#   bash bench/dsmc.sh [DSMC_BENCH [BIN_DIR]]
#
# "Before" is `granmix simulate` built from GM_BENCH_BASE (default 86dc52c,
# the code before the binned majorant and the candidate clock) in
# build/bench/base; "after" is BIN_DIR/granmix simulate; both are counted
# over the whole process (collisions / CPU seconds of all its threads), the
# median of GM_BENCH_REPEAT (default 3) runs, in the same run of this
# script so that the machine's load is shared alike.  The binned majorant
# (not the default) is timed through DSMC_BENCH.  Strong scaling runs
# bin/granmix-mpi under mpirun.  Instructions per collision (callgrind,
# one replica, before and after) do not depend on the load.
set -euo pipefail
cd "$(dirname "$0")/.."
BENCH=${1:-build/bench/dsmc_bench}
BIN=${2:-bin}
BASE=${GM_BENCH_BASE:-86dc52c}
OUT=build/bench/dsmc
mkdir -p "$OUT"
if [ ! -x "$OUT/base/bin/granmix" ] || [ "$(cat "$OUT/base/commit" 2>/dev/null)" != "$BASE" ]; then
    rm -rf "$OUT/base"
    mkdir -p "$OUT/base"
    git archive "$BASE" | tar -x -C "$OUT/base"
    make -C "$OUT/base" -j2 bin/granmix >"$OUT/base.log" 2>&1
    echo "$BASE" >"$OUT/base/commit"
fi
/usr/bin/python3 bench/dsmc_report.py "$BENCH" "$BIN" "$OUT/base/bin/granmix" "$BASE" bench/DSMC.md
