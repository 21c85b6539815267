#!/usr/bin/env bash
# Runs a small grainline sweep for real on a single-node SLURM cluster started on this
# machine (as root), merges the array results, and checks they equal the same sweep run
# locally (every point is deterministic, so the tables must be identical).
#   bash scripts/slurm-test.sh          # installs slurm-wlm + munge with apt-get if missing
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "installing slurm-wlm and munge (apt-get)"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
nice -n 15 cargo build --release -q
bin="$root/target/release/grainline"
work=$(mktemp -d /tmp/grainline-slurm.XXXXXX)
pids=()
started_munge=""
# Stop only what this script started, by process id.
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  if [ -n "$started_munge" ] && [ -s /var/run/munge/munged.pid ]; then
    kill "$(cat /var/run/munge/munged.pid)" 2>/dev/null || true
  fi
}
trap cleanup EXIT

host=$(hostname)
cpus=$(nproc)
# munge: a key owned by munge, mode 400, daemon run as munge.
mkdir -p /etc/munge /var/run/munge /var/lib/munge /var/log/munge
[ -s /etc/munge/munge.key ] || dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
chown -R munge:munge /etc/munge /var/run/munge /var/lib/munge /var/log/munge
chmod 400 /etc/munge/munge.key
if ! pgrep -x munged >/dev/null; then
  su -s /bin/sh munge -c "munged --force"
  started_munge=1
fi
mkdir -p /etc/slurm "$work/spool/ctld" "$work/spool/d"
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=grainline
SlurmctldHost=$host
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/spool/ctld
SlurmdSpoolDir=$work/spool/d
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -c > "$work/slurmctld.log" 2>&1 & pids+=($!)
sleep 2
slurmd -D > "$work/slurmd.log" 2>&1 & pids+=($!)
for i in $(seq 1 30); do
  sinfo -h -o %T 2>/dev/null | grep -qE 'idle|mix' && break
  sleep 1
done
sinfo
scene=gas-m-3-6
args=(--vary "effects.walls.t_right=6,9,12,15" --seeds 2 --set gas.grains=50 --set gas.length=50 --set run.t_end=200)
"$bin" sweep "$scene" "${args[@]}" --out "$work/cluster" --emit-slurm "$work/job.sbatch"
job=$(sbatch --parsable "$work/job.sbatch")
echo "submitted array job $job"
for i in $(seq 1 300); do
  left=$(squeue -h -j "$job" 2>/dev/null | wc -l)
  [ "$left" = 0 ] && break
  sleep 1
done
[ "$left" = 0 ] || { echo "FAIL: the array job did not finish in 300 s"; squeue; exit 1; }
sacct -j "$job" 2>/dev/null || true
"$bin" sweep --merge "$work/cluster" > /dev/null
"$bin" sweep "$scene" "${args[@]}" --out "$work/local" --jobs 2 > /dev/null
if cmp -s "$work/cluster/results.csv" "$work/local/results.csv"; then
  echo "PASS: SLURM array ($(ls "$work/cluster/tasks" | wc -l) task results) and local sweep give identical tables ($(wc -l < "$work/local/results.csv") rows)"
else
  echo "FAIL: cluster and local tables differ"; diff "$work/cluster/results.csv" "$work/local/results.csv" | head; exit 1
fi
