#!/bin/bash
# A Slurm job array running one shard per array task; submit with
#   sbatch --array=0-15 docs/cluster/slurm-array.sh docs/cluster/design-sweep.toml /shared/sweep
# then merge once every task has finished (e.g. a dependent job):
#   sbatch --dependency=afterok:<jobid> --wrap "cargo xtask merge /shared/sweep --config docs/cluster/design-sweep.toml"
#SBATCH --job-name=modex-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
set -euo pipefail
config=${1:?usage: slurm-array.sh CONFIG OUT_DIR}
out=${2:?usage: slurm-array.sh CONFIG OUT_DIR}
# The shard index comes from SLURM_ARRAY_TASK_ID (minus SLURM_ARRAY_TASK_MIN) and the count from
# SLURM_ARRAY_TASK_COUNT: no --shard needed. A re-submitted task whose shard file exists is skipped.
cargo xtask sweep "$config" --out "$out"
