#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The thick rings and the disc of the finite-size study at R = 120 on a Slurm cluster
# (examples/reference_campaign_r120_thick.toml, docs/reproduction.md). Submit from the top of a
# ringfrag checkout built with scripts/build:
#   sbatch examples/slurm/reference_r120_thick.sh
# One MPI rank per core, one thread per rank. A sweep is resumable: when the allocation ends
# first, the script stops the ranks (every finished run is in a journal already) and requeues
# the job; the next allocation runs only what is left (same results on any number
# of ranks). The campaign is complete when summary.json says "complete": true.
#SBATCH --job-name=ringfrag-r120-thick
#SBATCH --ntasks=64
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=1G
#SBATCH --time=12:00:00
#SBATCH --signal=B:TERM@120
#SBATCH --requeue
#SBATCH --output=ringfrag-r120-thick-%j.log
#SBATCH --open-mode=append         # a requeued job keeps its id: its parts append to one log
set -euo pipefail
out="${RINGFRAG_OUT:-$PWD/out/reference_r120_thick}"
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
srun -c 1 build/ringfrag sweep examples/reference_campaign_r120_thick.toml --set sweep.workers=1 \
  --out "$out" &
pid=$!
# Two minutes before the end: stop the ranks (the runs in flight are run again next time) and
# queue the job again.
trap 'kill -TERM "$pid" 2>/dev/null; wait "$pid" || true; scontrol requeue "$SLURM_JOB_ID"; exit 0' TERM
wait "$pid"
