#!/usr/bin/env bash
# A real single-node Slurm cluster runs a sweep as a job array of 4 shards; one shard is
# killed midway and resubmitted; the merged results must hold every run exactly once and
# equal a local `dacr sweep` of the same file byte for byte.
#
# Usage (as root, on Debian): tests/cluster/slurm.sh [path/to/dacr]
# Installs slurmctld, slurmd, slurm-client and munge from Debian's packages if missing,
# starts munged, slurmctld and slurmd by hand (no systemd) and stops them on exit.
set -euo pipefail
cd "$(dirname "$0")/../.."
DACR=$(realpath "${1:-target/debug/dacr}")
SWEEP=$(realpath tests/fixtures/sweeps/cluster.ron)
WORK=$(mktemp -d)
ts() { date +%s.%N; }
el() { awk -v a="$1" -v b="$(ts)" 'BEGIN{printf "%.1f", b-a}'; }
fail() { echo "cluster test FAILED: $*"; tail -n 20 /var/log/slurm/*.log 2>/dev/null || true; exit 1; }
[ -x "$DACR" ] || fail "no dacr binary at $DACR (build it first)"

# ---- install -----------------------------------------------------------------
t=$(ts)
export DEBIAN_FRONTEND=noninteractive
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
fi
echo "install: $(el "$t") s"

# ---- configure ---------------------------------------------------------------
mkdir -p /etc/slurm /var/log/slurm
rm -rf /var/spool/slurmctld /var/spool/slurmd /var/log/slurm/*
mkdir -p /var/spool/slurmctld /var/spool/slurmd
CPUS=$(nproc)
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=ci
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=/var/log/slurm/jobcomp.log
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=localhost CPUs=$CPUS Sockets=1 CoresPerSocket=$CPUS ThreadsPerCore=1 RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF

# ---- start the daemons (no systemd) --------------------------------------------
t=$(ts)
[ -s /etc/munge/munge.key ] || { mungekey --create --force; chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key; }
mkdir -p /run/munge && chown munge:munge /run/munge && chmod 755 /run/munge
runuser -u munge -- /usr/sbin/munged
munge -n | unmunge >/dev/null
/usr/sbin/slurmctld
/usr/sbin/slurmd -N localhost
alive() { local s; s=$(ps -o stat= -p "$1" 2>/dev/null) && [ "${s#Z}" = "$s" ]; }
stop_slurm() {
  local d n p i
  for d in slurmd:/run/slurmd.pid slurmctld:/run/slurmctld.pid munged:/run/munge/munged.pid; do
    n=${d%%:*}; d=${d#*:}
    [ -s "$d" ] || continue
    p=$(cat "$d")
    [ "$(cat /proc/$p/comm 2>/dev/null)" = "$n" ] || continue
    kill -TERM "$p" 2>/dev/null || continue
    for i in $(seq 1 100); do alive "$p" || break; sleep 0.1; done
    if alive "$p"; then kill -KILL "$p"; fi
  done
  rm -rf "$WORK"
}
trap stop_slurm EXIT
up=0
for i in $(seq 1 60); do
  if sinfo -h -o '%T' 2>/dev/null | grep -qx idle; then up=1; break; fi
  sleep 0.5
done
[ "$up" = 1 ] || fail "slurm did not come up"
echo "start: $(el "$t") s"

# ---- plan, then run the shards as a job array ---------------------------------
t=$(ts)
DIR=$WORK/cluster
"$DACR" sweep plan "$SWEEP" --out "$DIR"
RUNS=$(wc -l < "$DIR/manifest.jsonl")
wait_for() {  # wait_for JOB [seconds]: until squeue no longer lists it
  local i
  for i in $(seq 1 $((${2:-300} * 2))); do
    [ -z "$(squeue -h -j "$1" 2>/dev/null)" ] && return 0
    sleep 0.5
  done
  return 1
}
# finished runs of shard $1 (run i belongs to shard i mod 4)
shard_done() { find "$DIR/runs" -mindepth 2 -maxdepth 2 -name run.json | awk -F/ -v s="$1" '($(NF-1) % 4) == s' | wc -l; }
JOB=$(sbatch --parsable --array=0-3 -o "$WORK/slurm-%A_%a.log" \
        --wrap "$DACR sweep run $DIR --shard 4 --jobs 1")
echo "submitted array job $JOB ($RUNS runs in 4 shards)"

# kill shard 1 midway: once it has finished two of its runs
killed=0
for i in $(seq 1 600); do
  n=$(shard_done 1)
  if [ "$n" -ge 2 ]; then
    scancel --signal=KILL "${JOB}_1" && killed=1
    break
  fi
  sleep 0.1
done
[ "$killed" = 1 ] || fail "shard 1 did not get going"
wait_for "$JOB" || fail "array job $JOB did not finish"
partial=$(shard_done 1)
[ "$partial" -lt $((RUNS / 4)) ] || fail "shard 1 finished before it was killed ($partial runs)"
echo "shard 1 killed after $partial of $((RUNS / 4)) runs"
if "$DACR" sweep merge "$DIR" > "$WORK/merge1.txt"; then fail "merge passed with shard 1 incomplete"; fi
grep -q missing "$WORK/merge1.txt" || fail "merge did not list the missing runs"

# resubmit shard 1: it does only what is missing
JOB2=$(sbatch --parsable --array=1 -o "$WORK/slurm-%A_%a.log" \
        --wrap "$DACR sweep run $DIR --shard 4 --jobs 1")
wait_for "$JOB2" || fail "resubmitted job $JOB2 did not finish"
grep -q "$partial skipped" "$WORK"/slurm-"$JOB2"_1.log || fail "the resubmitted shard redid finished runs: $(cat "$WORK"/slurm-"$JOB2"_1.log)"
"$DACR" sweep merge "$DIR" || fail "merge after the resubmission"
echo "cluster runs: $(el "$t") s"

# every run present exactly once
present=$(find "$DIR/runs" -mindepth 2 -maxdepth 2 -name run.json | wc -l)
unique=$(find "$DIR/runs" -mindepth 2 -maxdepth 2 -name run.json | awk -F/ '{print $(NF-1)}' | sort -u | wc -l)
[ "$present" = "$RUNS" ] && [ "$unique" = "$RUNS" ] || fail "$present results, $unique distinct, for $RUNS runs"
[ "$(($(wc -l < "$DIR/results.csv") - 1))" = "$RUNS" ] || fail "results.csv does not have one row a run"

# the same sweep run locally gives the same bytes
t=$(ts)
"$DACR" sweep "$SWEEP" --out "$WORK/local" > /dev/null
cmp "$DIR/results.csv" "$WORK/local/results.csv" || fail "cluster and local results differ"
echo "local sweep: $(el "$t") s"
echo "cluster test passed: $RUNS runs in 4 shards, one killed and resubmitted, results equal a local sweep"
