#!/usr/bin/env bash
# examples/cluster/slurm-local.sh N RENDER-ARGS...: starts a private one-node Slurm cluster
# (munged, slurmctld and slurmd on this machine, their state, sockets and logs in a temporary
# folder, nothing in /etc touched), submits examples/cluster/slurm.sh as a job array of N
# tasks with RENDER-ARGS, waits for every task, prints each task's output, and stops the
# cluster. The exit status is non-zero if any task failed. For trying the job array without
# a cluster, and for the tests; on a real cluster run `sbatch` yourself. Needs the Debian
# packages slurm-wlm and munge; run as root (the daemons run as this user). Paths in
# RENDER-ARGS are taken from the current folder. With VKSHADE_SLURM_CANCEL=K, task K is
# cancelled (scancel: SIGTERM, as a preemption) once it has said its first image, and the
# status is 1 (the run is incomplete): for showing that a resubmission renders only what is
# missing.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 N RENDER-ARGS..." >&2
  exit 2
fi
n="$1"
shift
for tool in munged slurmctld slurmd sbatch; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "$0: $tool is missing (apt-get install slurm-wlm munge)" >&2
    exit 3
  fi
done
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d /tmp/vkshade-slurm.XXXXXX)"
pids=()
stop() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  done
  rm -rf "$work"
}
trap stop EXIT
mkdir -p "$work/state" "$work/spool" "$work/log"
# A key of its own: this cluster trusts no other.
head -c 1024 /dev/urandom > "$work/munge.key"
chmod 600 "$work/munge.key"
# Where the cluster cannot start (no root, no name for this host, a daemon that refuses),
# status 3 says so, apart from a task's failure.
cannot_start() {
  echo "$0: the private Slurm cluster cannot start: $1 (logs in $work/log)" >&2
  tail -n 5 "$work"/log/*.log "$work"/munged.log 2>/dev/null | sed 's/^/  /' >&2 || true
  exit 3
}
munged --force --socket="$work/munge.socket" --key-file="$work/munge.key" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munge.seed" ||
  cannot_start "munged did not start"
pids+=("$(cat "$work/munged.pid")")
# Ports of this run's own, so that two runs on one machine do not meet.
port=$((20000 + $$ % 20000))
host="$(hostname)"
cat > "$work/slurm.conf" <<CONF
ClusterName=vkshade
SlurmctldHost=$host
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
AuthType=auth/munge
AuthInfo=socket=$work/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldPort=$port
SlurmdPort=$((port + 1))
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=main Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -i || cannot_start "slurmctld did not start"
for _ in $(seq 100); do [ -s "$work/slurmctld.pid" ] && break; sleep 0.1; done
[ -s "$work/slurmctld.pid" ] || cannot_start "slurmctld wrote no pid file"
pids+=("$(cat "$work/slurmctld.pid")")
slurmd || cannot_start "slurmd did not start"
for _ in $(seq 100); do [ -s "$work/slurmd.pid" ] && break; sleep 0.1; done
[ -s "$work/slurmd.pid" ] || cannot_start "slurmd wrote no pid file"
pids+=("$(cat "$work/slurmd.pid")")
# The node is up once the controller says it is idle.
idle=""
for _ in $(seq 150); do
  if sinfo -h -o %t 2>/dev/null | grep -q idle; then idle=1; break; fi
  sleep 0.2
done
[ -n "$idle" ] || cannot_start "the node never became idle"
status=0
submit=(--array="0-$((n - 1))" --cpus-per-task=1 --chdir="$PWD" --output="$work/log/task-%a.out"
  --export=ALL "$here/slurm.sh" "$@")
if [ -n "${VKSHADE_SLURM_CANCEL:-}" ]; then
  cancel="$VKSHADE_SLURM_CANCEL"
  job="$(sbatch --parsable "${submit[@]}")"
  job="${job%%;*}"
  for _ in $(seq 600); do
    grep -q '"rendered"' "$work/log/task-$cancel.out" 2>/dev/null && break
    sleep 0.1
  done
  scancel "${job}_${cancel}"
  for _ in $(seq 1200); do
    [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
    sleep 0.1
  done
  status=1
else
  sbatch --wait --quiet "${submit[@]}" || status=$?
fi
for task in $(seq 0 $((n - 1))); do
  if [ -f "$work/log/task-$task.out" ]; then
    sed "s/^/task $task: /" "$work/log/task-$task.out" >&2
  fi
done
exit "$status"
