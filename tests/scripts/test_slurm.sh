#!/usr/bin/env bash
# Slurm, for real: starts a single-node cluster of its own (munged with a
# fresh key and socket, slurmctld -D and slurmd -D with their own
# slurm.conf, folders and free ports, one node with CPUs=2), then submits
# what deploy/slurm/ holds: a sweep of simulations as an array job of 3
# shards with a merge job after it (afterok), and one simulation as an MPI
# job of 3 ranks; waits, and compares the bytes with one process's answers
# (granmix sweep, granmix simulate).  Everything it started is stopped by
# PID.  Needs slurm-wlm, munge and Open MPI (make deps-mpi) and bin/granmix-mpi
# (make mpi); runs as root.  About 30-60 s.
# Ends with "N passed, M failed"; exits non-zero on failure.
set -u

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
bin=$(cd "${GM_BIN:-$root/bin}" && pwd)
d=$(mktemp -d /tmp/granmix-slurm.XXXXXX)
chmod 755 "$d"
pids=()
passed=0
failed=0
ok() { passed=$((passed + 1)); echo "ok   $1"; }
no() { failed=$((failed + 1)); echo "FAIL $1${2:+: $2}"; }

cleanup() {
    # the daemons, newest first, by the PIDs this script started
    local i
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        kill -TERM "${pids[$i]}" 2>/dev/null
    done
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        for _ in $(seq 50); do kill -0 "${pids[$i]}" 2>/dev/null || break; sleep 0.1; done
        kill -KILL "${pids[$i]}" 2>/dev/null
        wait "${pids[$i]}" 2>/dev/null
    done
    rm -rf "$d"
}
trap cleanup EXIT
trap 'exit 1' INT TERM
finish() {
    echo "$passed passed, $failed failed"
    [ "$failed" -eq 0 ]
    exit
}
logs() { # the tail of every log, on failure
    for f in "$d"/log/*.log "$d"/out/*.log; do
        [ -f "$f" ] && { echo "# $f"; tail -n 15 "$f" | sed 's/^/#   /'; }
    done
}

for tool in munged slurmctld slurmd sbatch squeue scontrol mpirun; do
    command -v "$tool" >/dev/null || { no "$tool is installed" "run 'make deps-mpi'"; finish; }
done
if [ ! -x "$bin/granmix-mpi" ] || [ "$(id -u)" != 0 ]; then
    no "bin/granmix-mpi built and root" "run 'make mpi' as root"
    finish
fi

# Built with SAN=1, granmix-mpi would report Open MPI's own allocations at
# exit (its plugins are unloaded, so they cannot be suppressed by name):
# leak checking stays with the suites that run the same api/ and core/ code
# without MPI (SAN and valgrind); every other sanitizer check stays on.
export ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0

# ---- the cluster ----------------------------------------------------------
mkdir -p "$d/munge" "$d/log" "$d/ctld" "$d/spool" "$d/out" "$d/run"
chmod 700 "$d/munge"
head -c 1024 /dev/urandom >"$d/munge/munge.key"
chmod 400 "$d/munge/munge.key"
munged -F --force --key-file="$d/munge/munge.key" --socket="$d/munge/munge.sock" \
    --pid-file="$d/munge/munged.pid" --log-file="$d/log/munged.log" \
    --seed-file="$d/munge/munged.seed" 2>>"$d/log/munged.log" &
pids+=($!)
for _ in $(seq 100); do [ -S "$d/munge/munge.sock" ] && break; sleep 0.05; done
[ -S "$d/munge/munge.sock" ] && ok "munged runs with its own key and socket" ||
    { no "munged runs with its own key and socket"; logs; finish; }

# free ports: bound by the kernel, then released for the daemons
read -r ctld_port d_port < <(python3 -c '
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks:
    s.bind(("127.0.0.1", 0))
print(*[s.getsockname()[1] for s in socks])')

node=gmnode
cat >"$d/slurm.conf" <<CONF
ClusterName=granmixtest
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$d/munge/munge.sock
CredType=cred/munge
StateSaveLocation=$d/ctld
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/run/slurmctld.pid
SlurmdPidFile=$d/run/slurmd.pid
SlurmctldLogFile=$d/log/slurmctld.log
SlurmdLogFile=$d/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SlurmctldTimeout=30
SlurmdTimeout=30
MinJobAge=600
NodeName=$node NodeHostname=$(hostname) NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=main Nodes=$node Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
export SLURM_CONF="$d/slurm.conf"
slurmctld -D -i -f "$SLURM_CONF" >>"$d/log/slurmctld.out.log" 2>&1 &
pids+=($!)
slurmd -D -N "$node" -f "$SLURM_CONF" >>"$d/log/slurmd.out.log" 2>&1 &
pids+=($!)
state=
for _ in $(seq 150); do
    state=$(sinfo -h -n "$node" -o %t 2>/dev/null)
    case "$state" in idle*) break ;; esac
    sleep 0.2
done
case "$state" in
idle*) ok "slurmctld and slurmd run; the node is idle" ;;
*) no "slurmctld and slurmd run; the node is idle" "state '$state'"; logs; finish ;;
esac

# ---- the jobs ---------------------------------------------------------------
cat >"$d/sweep.json" <<'JSON'
{"endpoint": "simulate",
 "base": {"species": [{"name": "light", "mass": 1, "diameter": 1, "density": 0.01},
                      {"name": "heavy", "mass": 4, "diameter": 1.5, "density": 0.005}],
          "restitution": {"normal": 0.8, "tangential": 0.4},
          "times": [0, 5, 50],
          "simulation": {"particles": 2000, "replicas": 2, "seed": 3}},
 "axes": [{"path": "/restitution/tangential", "values": [0.4, -0.2, 0.8, 0]},
          {"path": "/simulation/seed", "values": [1, 2]}]}
JSON
cat >"$d/sim.json" <<'JSON'
{"species": [{"name": "light", "mass": 1, "diameter": 1, "density": 0.01},
             {"name": "heavy", "mass": 4, "diameter": 1.5, "density": 0.005}],
 "restitution": {"normal": 0.8, "tangential": 0.4},
 "times": [0, 5, 50, 200],
 "simulation": {"particles": 4000, "replicas": 5, "seed": 9}}
JSON

export GRANMIX="$bin/granmix" GRANMIX_MPI="$bin/granmix-mpi"
export MPIRUN="mpirun --allow-run-as-root --oversubscribe --bind-to none"
t0=$(date +%s)
ids=$(bash "$root/deploy/slurm/submit-sweep.sh" 3 "$d/sweep.json" "$d/out/ndjson" --ndjson \
    -- --chdir="$d")
read -r array merge <<<"$ids"
mpi=$(sbatch --parsable --chdir="$d" --ntasks=3 --cpus-per-task=1 --overcommit \
    --output="$d/out/mpi.log" "$root/deploy/slurm/simulate-mpi.sbatch" "$d/sim.json" \
    "$d/out/sim.out")
mpi=${mpi%%;*}
if [ -n "$array" ] && [ -n "$merge" ] && [ -n "$mpi" ]; then
    ok "submitted: array job $array (3 shards), merge job $merge after it, MPI job $mpi"
else
    no "the jobs are submitted" "'$ids' '$mpi'"
    logs
    finish
fi

# meanwhile, the one-process answers
"$bin/granmix" --ndjson sweep "$d/sweep.json" >"$d/sweep.one"
"$bin/granmix" simulate "$d/sim.json" >"$d/sim.one"

left=
for _ in $(seq 480); do
    left=$(squeue -h -o %i 2>/dev/null | wc -l)
    [ "$left" -eq 0 ] && break
    sleep 0.25
done
echo "# the jobs took $(($(date +%s) - t0)) s"
[ "$left" = 0 ] && ok "every job left the queue" || { no "every job left the queue"; logs; }

job_state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | sort -u | tr '\n' ' '; }
for j in "$array" "$merge" "$mpi"; do
    s=$(job_state "$j")
    [ "$s" = "COMPLETED " ] && ok "job $j completed" || no "job $j completed" "state '$s'"
done
dep=$(scontrol show job "$merge" | sed -n 's/.*Dependency=\([^ ]*\).*/\1/p')
sub_merge=$(scontrol show job "$merge" | sed -n 's/.*StartTime=\([^ ]*\).*/\1/p')
end_array=$(scontrol show job "$array" | sed -n 's/.*EndTime=\([^ ]*\).*/\1/p' | sort | tail -n 1)
if [ -n "$sub_merge" ] && [ -n "$end_array" ] && [[ ! "$sub_merge" < "$end_array" ]]; then
    ok "the merge started after the last shard ended ($sub_merge >= $end_array)"
else
    no "the merge started after the last shard ended" "'$sub_merge' '$end_array' $dep"
fi
if [ -f "$d/out/ndjson/sweep.out" ] && cmp -s "$d/out/ndjson/sweep.out" "$d/sweep.one"; then
    ok "array + merge: the bytes of the sweep in one process"
else
    no "array + merge: the bytes of the sweep in one process"
    logs
fi
if [ -f "$d/out/sim.out" ] && cmp -s "$d/out/sim.out" "$d/sim.one"; then
    ok "MPI job of 3 ranks: the bytes of granmix simulate"
else
    no "MPI job of 3 ranks: the bytes of granmix simulate"
    logs
fi
# the shards really ran as separate tasks
n_shards=$(ls "$d"/out/ndjson/[0-9].shard 2>/dev/null | wc -l)
[ "$n_shards" -eq 3 ] && ok "3 shard files, one per array task" || no "3 shard files" "$n_shards"
finish
