#!/bin/bash
# One shard of an rfulab sweep per Slurm array task (docs/sweeps.md, "On a cluster"). All tasks share OUT_DIR
# (a shared file system); merge once every task is done. Submit from the directory the paths are relative to:
#
#   id=$(sbatch --parsable --array=1-N study/slurm/sweep_array.sbatch SWEEP.yaml OUT_DIR N)
#   sbatch --dependency=afterok:"${id%%;*}" --wrap "rfulab sweep SWEEP.yaml --out OUT_DIR --merge"
#
# N, the number of shards, is an argument rather than the array's size, so that one failed task is resubmitted
# alone with the same N: sbatch --array=7 study/slurm/sweep_array.sbatch SWEEP.yaml OUT_DIR N (it redoes only
# its missing jobs). rfulab is taken from PATH (sbatch passes the submitting shell's environment on).
# tests/slurm/slurm_sweep_test.py submits this file to a one-node Slurm and compares the merge with one run.
#SBATCH --job-name=rfulab-sweep
#SBATCH --cpus-per-task=4
set -euo pipefail
if [ $# -ne 3 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "usage: sbatch --array=1-N $(basename "$0") SWEEP.yaml OUT_DIR N" >&2
  exit 2
fi
sweep=$1 out=$2 shards=$3
exec rfulab sweep "$sweep" --out "$out" --shard "${SLURM_ARRAY_TASK_ID}/${shards}" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --no-figures
