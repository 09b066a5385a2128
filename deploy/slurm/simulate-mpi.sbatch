#!/bin/bash
# One large simulation as an MPI job: the replicas are spread over the
# ranks, each rank runs its replicas on its CPUs as threads, and rank 0
# writes exactly what `granmix simulate` would write:
#   sbatch --ntasks=R --cpus-per-task=T simulate-mpi.sbatch REQUEST OUTPUT
# Use as many ranks x threads as there are replicas at most (a replica is
# the unit of work).  GRANMIX_MPI names the program (default granmix-mpi);
# MPIRUN the launcher (default mpirun; add --allow-run-as-root
# --oversubscribe where jobs run as root or with more ranks than cores).
#SBATCH --job-name=granmix-mpi
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
set -euo pipefail
request=$1 output=$2
prog=${GRANMIX_MPI:-granmix-mpi}
${MPIRUN:-mpirun} -n "${SLURM_NTASKS:-1}" "$prog" --threads "${SLURM_CPUS_PER_TASK:-1}" \
    simulate "$request" >"$output.part"
mv "$output.part" "$output"
