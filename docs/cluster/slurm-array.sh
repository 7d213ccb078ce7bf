#!/bin/bash
# A Slurm job array running one shard per array task. Submit the whole range 0..N-1:
#   N=16
#   jid=$(sbatch --parsable --array=0-$((N - 1)) --output=/shared/sweep/slurm-%A_%a.out \
#     docs/cluster/slurm-array.sh docs/cluster/design-sweep.toml /shared/sweep $N)
# then merge once every task has finished (the merge is cancelled, not left waiting, when a
# task fails):
#   sbatch --parsable --dependency=afterok:$jid --kill-on-invalid-dep=yes \
#     --wrap "$MODEX_XTASK merge /shared/sweep --config docs/cluster/design-sweep.toml"
# A failed or cancelled task I is re-submitted alone with the same N — it runs shard I of N:
#   sbatch --array=I --output=/shared/sweep/slurm-%A_%a.out docs/cluster/slurm-array.sh CONFIG /shared/sweep $N
# and the merge submitted again after it. A task whose shard file exists is skipped.
#
# MODEX_XTASK names the binary to run (built once with `cargo build --release -p xtask`, on
# storage every node sees; sbatch passes the variable on): the nodes then need no toolchain,
# and a checkout changed while the array waits does not change what runs. Without it the
# tasks run `cargo xtask` (each node builds, and they share the build lock).
# Shared: the config and the output folder, at the same path on every node, on one
# filesystem (shard files are renamed into place atomically).
#SBATCH --job-name=modex-sweep
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=01:00:00
set -euo pipefail
config=${1:?usage: slurm-array.sh CONFIG OUT_DIR SHARDS}
out=${2:?usage: slurm-array.sh CONFIG OUT_DIR SHARDS}
shards=${3:?usage: slurm-array.sh CONFIG OUT_DIR SHARDS}
# The shard count comes from the submitter, not from SLURM_ARRAY_TASK_COUNT: a task
# re-submitted alone (--array=I) sees a count of 1 and would otherwise run the whole sweep.
shard="${SLURM_ARRAY_TASK_ID:?not a Slurm array task}/$shards"
# The sweep's worker threads: the CPUs Slurm gave the task, not the ones the node has.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
if [ -n "${MODEX_XTASK:-}" ]; then
  "$MODEX_XTASK" sweep "$config" --shard "$shard" --out "$out"
else
  cargo xtask sweep "$config" --shard "$shard" --out "$out"
fi
