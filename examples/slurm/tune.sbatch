#!/usr/bin/env bash
# A cacc-tune search on a Slurm cluster: rank 0 searches, every other rank compiles and trains
# candidates. Submit from the build tree's parent with
#   sbatch examples/slurm/tune.sbatch                      # 4 nodes, one worker each (+ rank 0)
#   sbatch --nodes=8 examples/slurm/tune.sbatch            # more workers
#   DATASET=/shared/ds.h5 WORK_DIR=/shared/tune-bo OPTIMISER=bayesian sbatch examples/slurm/tune.sbatch
# WORK_DIR and the candidate cache must be on a filesystem every node sees. A job that runs out of
# time or is cancelled is continued by submitting it again: the script passes --resume when the
# work directory already holds the search.
#SBATCH --job-name=cacc-tune
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=8
#SBATCH --time=12:00:00
#SBATCH --output=cacc-tune-%j.out
set -euo pipefail

CACC_BUILD=${CACC_BUILD:-$PWD/build}            # built with libopenmpi-dev present
DATASET=${DATASET:?set DATASET to a thesis-format directory or a dataset .h5}
WORK_DIR=${WORK_DIR:-$PWD/tune-$SLURM_JOB_NAME}
OPTIMISER=${OPTIMISER:-random}
TRIALS=${TRIALS:-100}
EPOCHS=${EPOCHS:-20}

resume=()
[ -f "$WORK_DIR/search.json" ] && resume=(--resume)

# One more task than workers: rank 0 (the search) is light and shares the first node.
# a lost worker does not end the job: not for srun (--kill-on-bad-exit=0), nor for Open MPI
export OMPI_MCA_orte_enable_recovery=1
srun --ntasks=$((SLURM_NTASKS + 1)) --overcommit --kill-on-bad-exit=0 --cpus-per-task="$SLURM_CPUS_PER_TASK" \
  "$CACC_BUILD/bin/cacc-tune" --backend mpi \
  --dataset "$DATASET" --optimiser "$OPTIMISER" --max-trials "$TRIALS" --max-epochs "$EPOCHS" \
  --work-dir "$WORK_DIR" --cache-dir "$WORK_DIR/cache" \
  --threads "$SLURM_CPUS_PER_TASK" --worker-timeout 300 --trial-timeout 7200 --retries 1 \
  "${resume[@]}"
