#!/usr/bin/env bash
# Shows that the study workflow runs on a real SLURM: starts a single-node SLURM on this machine
# (Debian slurm-wlm + munge; root), runs the quick tier through it (every parabench run is an
# sbatch job), checks that the jobs went through SLURM, and stops the daemons.
#   studies/check_slurm.sh [--study NAME,...]   (default: every study of the quick tier)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ "$(id -u)" -ne 0 ]; then echo "check_slurm: root is needed (packages, munge key, daemons)" >&2; exit 1; fi

missing=()
for p in slurm-wlm munge; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

work="$(mktemp -d /tmp/parabench-slurm.XXXXXX)"
mkdir -p "$work"/{state,spool,log,run}
host="$(hostname -s)"
cpus="$(nproc)"
mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 9 / 10 ))
cat > "$work/slurm.conf" <<CONF
ClusterName=parabench
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=3600
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"

# munge: a key of its own if there is none, then the daemon.
if [ ! -s /etc/munge/munge.key ]; then
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key
mkdir -p /run/munge && chown munge:munge /run/munge
started_munge=0
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  runuser -u munge -- /usr/sbin/munged --force 2>/dev/null || /usr/sbin/munged --force
  started_munge=1
fi
munge -n | unmunge | grep -q Success || { echo "check_slurm: munge does not work" >&2; exit 1; }

stop() {
  for pid in "$work/run/slurmd.pid" "$work/run/slurmctld.pid"; do
    [ -f "$pid" ] && kill "$(cat "$pid")" 2>/dev/null || true
  done
  if ((started_munge)); then pkill -x munged 2>/dev/null || true; fi
  sleep 1
}
trap stop EXIT

/usr/sbin/slurmctld -f "$SLURM_CONF"
/usr/sbin/slurmd -f "$SLURM_CONF"
for _ in $(seq 60); do
  sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed)' && break
  sleep 1
done
sinfo -h -o "%P %T %D %c" | grep -qE 'idle|mixed' || { echo "check_slurm: the node did not come up:" >&2; sinfo >&2; cat "$work/log/slurmctld.log" >&2; exit 1; }
echo "check_slurm: SLURM up ($(sinfo -h -o '%P %T %c cpus' | head -1)); running the quick tier through sbatch"

before=$(scontrol show jobs 2>/dev/null | grep -c '^JobId=' || true)
bash "$here/run.sh" quick --slurm debug "$@" -- --forceall  # every run through SLURM, even if done before
jobs=$(scontrol show jobs 2>/dev/null | grep -c '^JobId=' || true)
failed=$(scontrol show jobs 2>/dev/null | grep -cE 'JobState=(FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY)' || true)
echo "check_slurm: $((jobs - before)) SLURM jobs ran, $failed failed"
if (( jobs - before < 1 || failed > 0 )); then echo "check_slurm: FAILED" >&2; exit 1; fi
echo "check_slurm: OK (logs in $work/log)"
