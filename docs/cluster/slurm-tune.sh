#!/bin/bash
# Submits a whole controller tuning run (`cargo xtask tune`) to Slurm, one job array per
# NSGA-II generation: generation g's shards depend on generation g−1's merge, so the chain
# runs unattended and the result is the same bits as `cargo xtask tune CONFIG --out OUT`.
#
#   docs/cluster/slurm-tune.sh fixtures/tuning/e8-law-b.toml /shared/tune/e8-law-b 24
#
# Arguments: the tuning config, the output folder (shared by every node, same path), and the
# shard count N (each shard runs every N-th of the generation's candidates × draws tasks).
# Generations come from the config's [search] generations (+1 for the initial population).
# Every step runs one binary (MODEX_XTASK, or `target/release/xtask` built once here), not
# `cargo xtask`: the nodes need no toolchain and a checkout changed while the chain is queued
# does not change the binary.
# A failed shard cancels its generation's merge and the rest of the chain
# (--kill-on-invalid-dep): run this script again — shards whose file exists are skipped, and
# generations already merged have nothing left to run.
set -euo pipefail
config=${1:?usage: slurm-tune.sh CONFIG OUT_DIR SHARDS}
out=${2:?usage: slurm-tune.sh CONFIG OUT_DIR SHARDS}
shards=${3:?usage: slurm-tune.sh CONFIG OUT_DIR SHARDS}
root=$(cd "$(dirname "$0")/../.." && pwd)
# MODEX_XTASK: a binary built beforehand (on storage every node sees); else built here.
bin=${MODEX_XTASK:-}
if [ -z "$bin" ]; then
  cargo build --release -p xtask --manifest-path "$root/Cargo.toml"
  bin="$root/target/release/xtask"
fi
config=$(realpath "$config")
mkdir -p "$out"
out=$(realpath "$out")
generations=$(sed -n 's/^generations *= *\([0-9]*\).*/\1/p' "$config" | head -n1)
generations=${generations:-20}
dependency=()
for g in $(seq 0 "$generations"); do
  # Each generation's folder holds its shard files, its merge manifest and its Slurm logs.
  logs="$out/generation-$g"
  mkdir -p "$logs"
  # The shard index is passed explicitly (I/N with N fixed here): a task re-submitted alone
  # with --array=I still runs shard I of N, not the whole generation.
  array=$(sbatch --parsable "${dependency[@]}" --job-name="tune-g$g" --array=0-$((shards - 1)) \
    --cpus-per-task=1 --mem=1G --output="$logs/slurm-%a.out" \
    --wrap "RAYON_NUM_THREADS=\${SLURM_CPUS_PER_TASK:-1} $bin tune $config --out $out --shard \${SLURM_ARRAY_TASK_ID}/$shards")
  merge=$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes \
    --job-name="tune-merge-g$g" --cpus-per-task=1 --mem=1G --output="$logs/slurm-merge.out" \
    --wrap "$bin tune $config --out $out --merge")
  echo "generation $g: shards $array, merge $merge"
  dependency=(--dependency=afterok:"$merge" --kill-on-invalid-dep=yes)
done
echo "results in $out once job $merge has finished (front.csv, report.json, *-knee.toml)"
