#!/bin/bash
# Starts a one-node Slurm on this machine (Debian's slurm-wlm and munge, installed when
# missing), for trying the cluster recipes without a cluster and for CI:
#
#   eval "$(docs/cluster/local-slurm.sh start /tmp/modex-slurm)"   # exports SLURM_CONF
#   sbatch --wrap "hostname" ...
#   docs/cluster/local-slurm.sh stop /tmp/modex-slurm
#
# The node is this machine with all its CPUs; no accounting, proctrack/linuxproc and
# task/none (works in a container without cgroup delegation). Everything lives under the
# given folder (config, state, logs); `stop` ends the daemons it started.
set -euo pipefail
cmd=${1:?usage: local-slurm.sh start|stop DIR}
dir=${2:?usage: local-slurm.sh start|stop DIR}
mkdir -p "$dir"
dir=$(realpath "$dir")
stop() {
  for p in slurmd slurmctld; do
    if [ -f "$dir/$p.pid" ]; then kill "$(cat "$dir/$p.pid")" 2>/dev/null || true; fi
  done
  if [ -f "$dir/munged.pid" ]; then kill "$(cat "$dir/munged.pid")" 2>/dev/null || true; fi
}
if [ "$cmd" = stop ]; then stop; exit 0; fi
[ "$cmd" = start ] || { echo "usage: local-slurm.sh start|stop DIR" >&2; exit 2; }
# The daemons (slurmd runs jobs as their users) and the install need root.
as_root() { if [ "$(id -u)" = 0 ]; then "$@"; else sudo "$@"; fi; }
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "installing slurm-wlm and munge" >&2
  as_root apt-get update -q >&2
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >&2
fi
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
user=$(id -un)
mkdir -p "$dir/state" "$dir/spool" "$dir/munge"
cat > "$dir/slurm.conf" <<CONF
ClusterName=modex-local
SlurmctldHost=$host
SlurmUser=$user
SlurmdUser=root
AuthType=auth/munge
CryptoType=crypto/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=600
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
# munge: the package's key, a socket under the folder.
key=/etc/munge/munge.key
[ -f "$key" ] || { mkdir -p /etc/munge; dd if=/dev/urandom bs=1 count=1024 of="$key" 2>/dev/null; chmod 400 "$key"; }
socket="$dir/munge/munge.socket.2"
munged --force --key-file="$key" --socket="$socket" --pid-file="$dir/munged.pid" \
  --log-file="$dir/munged.log" --seed-file="$dir/munge/seed" >&2
export SLURM_CONF="$dir/slurm.conf"
# The daemons and the clients reach munge through this socket (auth/munge's option).
sed -i "s|^AuthType=auth/munge|AuthType=auth/munge\nAuthInfo=socket=$socket|" "$dir/slurm.conf"
slurmctld -f "$dir/slurm.conf" >&2
slurmd -f "$dir/slurm.conf" >&2
for _ in $(seq 1 60); do
  if sinfo -h -o '%T' 2>/dev/null | grep -qE 'idle|mixed|allocated'; then
    echo "export SLURM_CONF=$dir/slurm.conf"
    exit 0
  fi
  sleep 1
done
echo "slurm did not come up; logs in $dir" >&2
exit 1
