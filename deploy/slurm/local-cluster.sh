#!/bin/bash
# A one-node SLURM cluster on this machine, for running and testing deploy/slurm/paper.sbatch
# through the real scheduler (issue 28). Debian's slurm-wlm 22.05 + munge.
#
#   deploy/slurm/local-cluster.sh check          # up, the job-array check below, down
#   deploy/slurm/local-cluster.sh shell          # up, a shell with SLURM_CONF set, down on exit
#
# Needs root (apt-get when the packages are missing; slurmd runs jobs as their submitter) and
# a built binary: target/release/onedemo, or ONEDEMO=path. Everything the daemons write (key,
# sockets, pid files, state, logs) lives in one temporary directory; the daemons are stopped on
# exit by the pids in their own pid files, never by name, so nothing else on the machine is
# touched. Ports: SLURM_LOCAL_PORT (default 46817) and the next one.
#
# The check (`check`): experiments/examples/small.toml (MANIFEST to change it) at smoke size as a
# 3-task array (`sbatch --array=0-2 --wait`), every task's exit code 0 in the job completion log
# and its log where paper.sbatch says; `onedemo report` over the three shard directories equals
# the report of the same manifest run unsharded in one process; then a second array in which
# task 1 is cancelled mid-run (`scancel`) once its first run has written a checkpoint, the same
# index resubmitted, and the merged report again equal to the unsharded one.
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
mode="${1:-check}"
case "$mode" in check | shell) ;; *)
  echo "usage: $0 [check|shell]" >&2
  exit 2
  ;;
esac
fail() {
  echo "local-cluster: $*" >&2
  exit 1
}

[[ $(id -u) == 0 ]] || fail "needs root (to install slurm-wlm and munge, and for slurmd)"
if ! command -v slurmctld > /dev/null || ! command -v slurmd > /dev/null || ! command -v munged > /dev/null; then
  echo "== installing Debian's slurm-wlm and munge"
  apt-get update -qq || fail "apt-get update failed"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge > /dev/null ||
    fail "apt-get install slurm-wlm munge failed"
fi
bin="${ONEDEMO:-$repo/target/release/onedemo}"
[[ -x "$bin" ]] || fail "no onedemo binary at $bin: build it (cargo build --release -p onedemo-cli) or set ONEDEMO"

state=$(mktemp -d /tmp/onedemo-slurm.XXXXXX)
chmod 755 "$state"
stop() {
  local rc=$?
  for daemon in slurmd slurmctld munged; do
    local pidfile="$state/$daemon.pid"
    if [[ -s "$pidfile" ]]; then
      kill "$(cat "$pidfile")" 2> /dev/null || true
    fi
  done
  # Give them a moment to leave, then report where their logs were.
  sleep 1
  if [[ $rc != 0 ]]; then
    echo "local-cluster: failed (exit $rc); daemon logs:" >&2
    tail -n 20 "$state"/*.log >&2 2> /dev/null || true
  fi
  exit $rc
}
trap stop EXIT

echo "== munge (key, socket, pid file under $state)"
mkdir -p "$state/munge"
chmod 711 "$state/munge"
dd if=/dev/urandom of="$state/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$state/munge/munge.key"
socket="$state/munge/munge.socket"
munged --force --key-file="$state/munge/munge.key" --socket="$socket" \
  --pid-file="$state/munged.pid" --log-file="$state/munged.log" \
  --seed-file="$state/munge/munged.seed" || fail "munged did not start ($state/munged.log)"
for _ in $(seq 50); do [[ -S "$socket" ]] && break; sleep 0.1; done
[[ -S "$socket" ]] || fail "munged made no socket"

echo "== slurm.conf: one node, $(nproc) cores"
host=$(hostname -s)
port="${SLURM_LOCAL_PORT:-46817}"
# RealMemory a little under what the kernel reports, so slurmd never drains the node for it.
mem_mb=$(awk '/MemTotal/ { print int($2 / 1024 * 0.9) }' /proc/meminfo)
mkdir -p "$state/ctld" "$state/d"
export SLURM_CONF="$state/slurm.conf"
cat > "$SLURM_CONF" << EOF
ClusterName=onedemo-local
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
# No cgroups (containers rarely delegate them): processes tracked by parentage.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
# sacct needs slurmdbd and a database; the completion log records each task's exit code.
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$state/jobcomp.log
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
NodeName=$host CPUs=$(nproc) RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

echo "== slurmctld, slurmd"
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start ($state/slurmctld.log)"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start ($state/slurmd.log)"
for _ in $(seq 60); do
  [[ $(sinfo -h -o %t 2> /dev/null) == idle ]] && break
  sleep 1
done
[[ $(sinfo -h -o %t 2> /dev/null) == idle ]] || fail "the node never became idle: $(sinfo 2>&1)"
sinfo

if [[ $mode == shell ]]; then
  echo "SLURM is up (SLURM_CONF=$SLURM_CONF); exit the shell to stop it"
  (cd "$repo" && bash -i) || true
  exit 0
fi

# ---- the check --------------------------------------------------------------------------
manifest="${MANIFEST:-experiments/examples/small.toml}"
work=$(mktemp -d /tmp/onedemo-slurm-work.XXXXXX)
cd "$repo"
# The sbatch file's logs go to logs/ under the submission directory; SLURM opens them before
# the script runs, so the directory must exist at submission.
mkdir -p logs
export ONEDEMO="$bin" MANIFEST="$manifest" ONEDEMO_ARGS="--smoke"

# The completion log has one line per array task: "... JobState=COMPLETED ... ArrayJobId=J
# ArrayTaskId=I ... ExitCode=0:0". Prints "I STATE EXIT" per task of array job J.
task_states() {
  awk -v job="$1" '{
    delete f
    for (i = 1; i <= NF; i++) { split($i, kv, "="); f[kv[1]] = kv[2] }
    if (f["ArrayJobId"] == job) print f["ArrayTaskId"], f["JobState"], f["ExitCode"]
  }' "$state/jobcomp.log" | sort -n
}
exit_codes_zero() {
  local job=$1 n=$2 ok
  ok=$(task_states "$job" | awk '$2 == "COMPLETED" && $3 == "0:0"' | wc -l)
  [[ $ok == "$n" ]] || fail "job $job: $ok of $n array tasks completed with exit code 0: $(task_states "$job")"
}

echo "== the manifest unsharded, in one process"
"$bin" experiment --manifest "$manifest" --smoke --threads 1 --out "$work/whole" > "$work/whole.log" 2>&1 ||
  fail "the unsharded run failed ($work/whole.log)"
"$bin" report --manifest "$manifest" --out "$work/report-whole" "$work/whole" > /dev/null

echo "== the same manifest as a 3-task job array through sbatch --wait"
job=$(OUT="$work/array" sbatch --parsable --array=0-2 --cpus-per-task=1 --mem=1G --wait deploy/slurm/paper.sbatch) ||
  fail "sbatch --wait reported a failed task"
job=${job%%;*}
sleep 1
exit_codes_zero "$job" 3
for i in 0 1 2; do
  [[ -s "logs/onedemo-paper-${job}_$i.out" ]] || fail "no log logs/onedemo-paper-${job}_$i.out"
done
"$bin" report --manifest "$manifest" --out "$work/report-array" "$work/array"/shard-* > /dev/null
cmp "$work/report-whole/report.md" "$work/report-array/report.md" ||
  fail "the merged report of the array differs from the unsharded one"
echo "merged report of 3 array tasks = unsharded report"

echo "== cancel task 1 mid-run, resubmit index 1, merge"
# Long enough to be caught mid-run: 40 iterations per run (smoke networks), checkpoints every 2.
export ONEDEMO_ARGS="--smoke --iterations 40 --set checkpoint_every=2"
"$bin" experiment --manifest "$manifest" $ONEDEMO_ARGS --threads 1 --out "$work/whole-long" > "$work/whole-long.log" 2>&1 ||
  fail "the long unsharded run failed ($work/whole-long.log)"
"$bin" report --manifest "$manifest" --out "$work/report-whole-long" "$work/whole-long" > /dev/null
job=$(OUT="$work/killed" sbatch --parsable --array=0-2 --cpus-per-task=1 --mem=1G deploy/slurm/paper.sbatch)
job=${job%%;*}
# Wait for task 1's first checkpoint, then cancel that task alone.
for _ in $(seq 600); do
  compgen -G "$work/killed/shard-1/*/*/*/seed-*/checkpoint/MANIFEST.json" > /dev/null && break
  sleep 0.2
done
compgen -G "$work/killed/shard-1/*/*/*/seed-*/checkpoint/MANIFEST.json" > /dev/null ||
  fail "task 1 wrote no checkpoint to cancel after"
scancel "${job}_1"
# The others finish; task 1 is CANCELLED.
for _ in $(seq 600); do
  [[ -z $(squeue -h -j "$job" 2> /dev/null) ]] && break
  sleep 1
done
[[ $(task_states "$job" | awk '$1 == 1 { print $2 }') == CANCELLED ]] ||
  fail "task 1 was not recorded as cancelled: $(task_states "$job")"
[[ $(task_states "$job" | awk '$1 != 1 && $2 == "COMPLETED" && $3 == "0:0"' | wc -l) == 2 ]] ||
  fail "the other tasks did not complete: $(task_states "$job")"
echo "task ${job}_1 cancelled mid-run; resubmitting index 1 (SHARDS=3: the array's size)"
again=$(SHARDS=3 OUT="$work/killed" sbatch --parsable --array=1 --cpus-per-task=1 --mem=1G --wait deploy/slurm/paper.sbatch) ||
  fail "the resubmitted task failed"
again=${again%%;*}
sleep 1
exit_codes_zero "$again" 1
# The cancelled task stopped at a checkpoint (SIGTERM, docs/reliability.md) and the
# resubmitted one went on from it rather than from iteration 0.
grep -q "SIGTERM received" "logs/onedemo-paper-${job}_1.out" ||
  fail "the cancelled task's log says nothing of the SIGTERM: logs/onedemo-paper-${job}_1.out"
first=$(tr '\r' '\n' < "logs/onedemo-paper-${again}_1.out" | grep -o -m1 "iteration [0-9]*/" | tr -dc 0-9)
stopped=$(tr '\r' '\n' < "logs/onedemo-paper-${job}_1.out" | grep -o "iteration [0-9]*/" | tail -1 | tr -dc 0-9)
((first > 2)) || fail "the resubmitted task started again from iteration ${first:-?} instead of resuming"
echo "task 1 stopped after iteration $stopped; the resubmitted task's first record is iteration $first"
"$bin" report --manifest "$manifest" --out "$work/report-killed" "$work/killed"/shard-* > /dev/null
cmp "$work/report-whole-long/report.md" "$work/report-killed/report.md" ||
  fail "after the cancel and resubmission the merged report differs from the unsharded one"
echo "cancelled + resubmitted array = unsharded report"
rm -rf "$work"
echo "local-cluster: the SLURM check passed"
