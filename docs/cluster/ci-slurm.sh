#!/bin/bash
# CI: the cluster recipes on a real (one-node) Slurm. Starts Slurm (local-slurm.sh), then
#  1. the Monte Carlo sweep as an array of 4 with a dependent merge (slurm-array.sh), one task
#     cancelled while it runs and re-submitted alone the documented way, the merge re-submitted;
#     the merged table must equal a single-process run's byte for byte and the manifest must
#     hold every task once;
#  2. a small controller tuning as a chain of arrays and merges (slurm-tune.sh); its front and
#     population must equal one `xtask tune` process's.
# Stops the daemons it started. Uses MODEX_XTASK (default target/release/xtask, built if
# missing).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
export MODEX_XTASK=${MODEX_XTASK:-$root/target/release/xtask}
[ -x "$MODEX_XTASK" ] || cargo build --release -p xtask
work=$(mktemp -d /tmp/modex-ci-slurm.XXXXXX)
trap 'docs/cluster/local-slurm.sh stop "$work/slurm"' EXIT
start=$(date +%s)
eval "$(docs/cluster/local-slurm.sh start "$work/slurm")"
echo "slurm up in $(($(date +%s) - start)) s"

wait_for() { # job ids...: until none is pending or running
  while [ -n "$(squeue -h -j "$(IFS=,; echo "$*")" 2>/dev/null)" ]; do sleep 1; done
}
fail() { echo "ci-slurm: $*" >&2; exit 1; }

# 1. Monte Carlo sweep.
mc=docs/cluster/monte-carlo-sweep.toml
"$MODEX_XTASK" sweep "$mc" --shard 0/1 --out "$work/mc-single" >/dev/null 2>&1
"$MODEX_XTASK" merge "$work/mc-single" --config "$mc" >/dev/null
out="$work/mc"
mkdir -p "$out"
array=$(sbatch --parsable --array=0-3 --output="$out/slurm-%A_%a.out" \
  docs/cluster/slurm-array.sh "$mc" "$out" 4)
merge=$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes \
  --output="$out/merge-%j.out" --wrap "$MODEX_XTASK merge $out --config $mc")
# Cancel task 2 once it runs (if it finished first, its shard file stands and the
# re-submission below is skipped by the shard's own check).
cancelled=false
for _ in $(seq 1 240); do
  state=$(squeue -h -j "${array}_2" -o %T 2>/dev/null || true)
  if [ "$state" = RUNNING ]; then scancel "${array}_2"; cancelled=true; break; fi
  [ -z "$state" ] && break
  sleep 0.25
done
wait_for "$array" "$merge"
if $cancelled; then
  [ -f "$out/merged.json" ] && fail "the merge ran although task 2 was cancelled"
  echo "task ${array}_2 cancelled while running; its merge was cancelled with it"
fi
again=$(sbatch --parsable --array=2 --output="$out/slurm-%A_%a.out" \
  docs/cluster/slurm-array.sh "$mc" "$out" 4)
merge=$(sbatch --parsable --dependency=afterok:"$again" --kill-on-invalid-dep=yes \
  --output="$out/merge-%j.out" --wrap "$MODEX_XTASK merge $out --config $mc")
wait_for "$again" "$merge"
cmp "$out/table.csv" "$work/mc-single/table.csv" || fail "the array's table differs from one process's"
python3 - "$out/manifest.json" <<'PY' || fail "manifest"
import json, sys
m = json.load(open(sys.argv[1]))
assert m["shard_count"] == 4 and len(m["shard_files"]) == 4, m
print("manifest: %d tasks in %d shards, hash %s" % (m["task_count"], m["shard_count"], m["config_hash"]))
PY
echo "monte carlo: array with a cancelled and re-submitted task = one process (table.csv identical)"

# 2. Tuning chain.
tune="$work/tune.toml"
cat > "$tune" <<'TOML'
name = "ci-slurm"
[task]
robot = "e8"
reference = "e8"
duration_s = 2.5
step_s = 1e-4
disturbance = "eq78"
uncertainty = 0.1
draws = 2
seed = 3
[controller]
law = "smc"
sliding_slope = 5.0
switching_gain = [4.0, 2.0, 1.5]
boundary_layer = [0.05, 0.5, 0.5]
[[parameter]]
name = "boundary_layer"
relative = true
lower = 0.01
upper = 10.0
scale = "log"
[scoring]
error_scale = [0.001, 0.01, 0.01]
gain_condition = "diagonal"
[search]
population = 4
generations = 1
seed = 2
TOML
"$MODEX_XTASK" tune "$tune" --out "$work/tune-single" >/dev/null 2>&1
docs/cluster/slurm-tune.sh "$tune" "$work/tune-slurm" 3 > "$work/tune-chain.txt"
# "generation G: shards ARRAY, merge MERGE"
jobs=$(awk '/^generation/ {gsub(",", "", $4); print $4, $6}' "$work/tune-chain.txt")
# shellcheck disable=SC2086
wait_for $jobs
python3 - "$work/tune-single/report.json" "$work/tune-slurm/report.json" <<'PY' || fail "tuning chain"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for k in ["config_hash", "front", "population", "baseline", "evaluations"]:
    assert a[k] == b[k], k
print("tuning: %d generations through Slurm = one process (%d on the front)" % (a["generations"] + 1, len(a["front"])))
PY
cmp "$work/tune-single/front.csv" "$work/tune-slurm/front.csv" || fail "tuning front.csv differs"
echo "ci-slurm: passed in $(($(date +%s) - start)) s"
