#!/usr/bin/env bash
# Starts a one-node Slurm cluster for the tests: writes slurm.conf into DIR,
# starts slurmctld and slurmd directly (no systemd), records their process ids
# in DIR/*.pid and waits until `sinfo` shows the node idle. Stop it with
# tests/slurm/stop.sh DIR.
#
#   tests/slurm/start.sh DIR     then   export SLURM_CONF=DIR/slurm.conf
#
# Installs Debian's Slurm packages if they are missing (needs root), unless
# SKID_SLURM_NO_INSTALL=1 (the test suite sets it: a test never installs).
# The node gets all of this machine's cores, AuthType=auth/none (a test
# cluster on one machine needs no munge), no accounting. Ports: SKID_SLURM_PORT
# (slurmctld, default 6817) and the next one (slurmd).
# Exit status: 0 started, 1 failed (reason on stderr).
set -euo pipefail

dir=${1:?usage: tests/slurm/start.sh DIR}
port=${SKID_SLURM_PORT:-6817}
fail() { echo "slurm: $*" >&2; exit 1; }

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null; then
  [ "${SKID_SLURM_NO_INSTALL:-0}" = 1 ] && fail "slurmctld, slurmd or sbatch is not installed (tests/slurm/start.sh installs them as root)"
  [ "$(id -u)" = 0 ] || fail "Slurm is not installed and installing it needs root: apt-get install slurmctld slurmd slurm-client"
  echo "slurm: installing slurmctld slurmd slurm-client" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >&2 || fail "apt-get update failed"
  apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client >&2 \
    || fail "apt-get install slurmctld slurmd slurm-client failed"
fi
# Slurm daemons run as SlurmUser (root here) and must be able to switch to the job's user.
[ "$(id -u)" = 0 ] || fail "slurmd must run as root to start jobs (running as $(id -un))"

mkdir -p "$dir/state" "$dir/spool" "$dir/log"
dir=$(cd "$dir" && pwd)
host=$(hostname -s)
cpus=$(nproc)
mem=$(free -m | awk '/^Mem:/ { print int($2 * 0.9) }')
cat >"$dir/slurm.conf" <<EOF
# Written by tests/slurm/start.sh: a one-node test cluster.
ClusterName=skidtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/none
CredType=cred/none
# A requeued task waits cred_expire seconds before it starts again (default 120).
AuthInfo=cred_expire=5
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.daemon.pid
SlurmdPidFile=$dir/slurmd.daemon.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
# bf_interval=1: a task the main pass leaves waits 1 s for backfill, not 30 s.
SchedulerParameters=sched_interval=1,bf_interval=1
KillWait=5
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$dir/slurm.conf

for d in slurmctld slurmd; do
  if [ -f "$dir/$d.pid" ] && kill -0 "$(cat "$dir/$d.pid")" 2>/dev/null; then
    fail "$d already runs from $dir (pid $(cat "$dir/$d.pid")); stop it with tests/slurm/stop.sh $dir"
  fi
done
# -c: clear any state an earlier cluster left in DIR; -D: stay in the foreground so $! is the daemon.
slurmctld -D -c -f "$dir/slurm.conf" >"$dir/log/slurmctld.out" 2>&1 &
echo $! >"$dir/slurmctld.pid"
slurmd -D -f "$dir/slurm.conf" -N "$host" >"$dir/log/slurmd.out" 2>&1 &
echo $! >"$dir/slurmd.pid"

for _ in $(seq 1 60); do
  for d in slurmctld slurmd; do
    kill -0 "$(cat "$dir/$d.pid")" 2>/dev/null || {
      tail -n 20 "$dir/log/$d.out" "$dir/log/$d.log" >&2 2>/dev/null || true
      "$(dirname "$0")/stop.sh" "$dir" || true
      fail "$d exited during start-up (logs in $dir/log)"
    }
  done
  state=$(sinfo -h -n "$host" -o '%T' 2>/dev/null || true)
  if [ "$state" = idle ]; then
    sinfo -h -o '%P %a %D %T %c %N'
    exit 0
  fi
  sleep 1
done
"$(dirname "$0")/stop.sh" "$dir" || true
fail "the node did not become idle within 60 s (last state: ${state:-none}; logs in $dir/log)"
