#!/usr/bin/env bash
# A one-node SLURM cluster on loopback for the integration test (tests/test_slurm.py).
#
#   tests/slurm/start.sh STATE_DIR    # writes STATE_DIR/slurm.conf, starts munged (if none runs), slurmctld, slurmd
#   export SLURM_CONF=STATE_DIR/slurm.conf
#   tests/slurm/stop.sh STATE_DIR     # stops exactly the daemons this script started, by PID
#
# Needs root and Debian's slurm-wlm + munge (Slurm 22.05). The settings are the ones that work in a container
# without systemd or a writable cgroup tree: process tracking by /proc (proctrack/linuxproc), no task plugin,
# and no cgroup.conf at all (22.05 has no "disabled" cgroup plugin; slurmd fails if one is configured).
# Accounting is off, so `sacct` fails: the Snakemake profile must use `--slurm-status-command squeue`.
set -euo pipefail

state=$(realpath -m "${1:?usage: start.sh STATE_DIR}")
mkdir -p "$state/spool" "$state/ctld"
: > "$state/started.pids"

host=$(hostname -s)
cpus=$(nproc)
real_memory_mb=$(( $(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024 * 3 / 4 ))  # below the machine's

cat > "$state/slurm.conf" <<CONF
ClusterName=harness-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
ReturnToService=2
# squeue is the job-status source without accounting: keep finished jobs visible long enough to be seen.
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$real_memory_mb State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$state/slurm.conf"

# The job step's own `srun` must find the configuration without SLURM_CONF: snakemake-executor-plugin-slurm-jobstep
# (0.6.1) strips every SLURM_* variable but the job's identity before calling srun. So the cluster's config is also
# where Slurm looks by default -- unless this host already has one, which is never touched.
if [ -e /etc/slurm/slurm.conf ] && [ "$(readlink /etc/slurm/slurm.conf)" != "$SLURM_CONF" ]; then
  echo "/etc/slurm/slurm.conf exists: this host has its own SLURM; not starting a test cluster over it" >&2
  exit 1
fi
mkdir -p /etc/slurm
ln -sfn "$SLURM_CONF" /etc/slurm/slurm.conf
echo /etc/slurm/slurm.conf > "$state/linked.files"

# munged runs as the munge user; an already running one (a host's own) is used and left alone.
if ! pgrep -x munged > /dev/null; then
  install -d -o munge -g munge -m 0755 /run/munge
  [ -s /etc/munge/munge.key ] || { /usr/sbin/mungekey --create 2>/dev/null || /usr/sbin/create-munge-key -f; }
  chown munge:munge /etc/munge/munge.key && chmod 0400 /etc/munge/munge.key
  runuser -u munge -- /usr/sbin/munged
  for _ in $(seq 50); do [ -s /run/munge/munged.pid ] && break; sleep 0.1; done
  cat /run/munge/munged.pid >> "$state/started.pids"
fi

/usr/sbin/slurmctld -f "$SLURM_CONF"
for _ in $(seq 100); do [ -s "$state/slurmctld.pid" ] && break; sleep 0.1; done
cat "$state/slurmctld.pid" >> "$state/started.pids"
/usr/sbin/slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do [ -s "$state/slurmd.pid" ] && break; sleep 0.1; done
cat "$state/slurmd.pid" >> "$state/started.pids"

# Ready when the node accepts work.
for _ in $(seq 120); do
  if sinfo -h -N -o "%T" 2>/dev/null | grep -qE "^idle"; then
    echo "SLURM is up: SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 0.5
done
echo "SLURM did not come up; logs in $state" >&2
tail -n 20 "$state"/slurmctld.log "$state"/slurmd.log >&2 || true
exit 1
