#!/bin/sh
# slurm_test.sh - data/studies/study_slurm.sbatch on a one-node Slurm cluster that this
# script starts itself (munged, slurmctld and slurmd from Debian's munge and slurm-wlm,
# all state in a temporary folder, on private ports), then the merge compared byte for
# byte with one run (TAP). make study-slurm; needs root (slurmd) or the daemons' users.
BUILD=${1:-build}
V=$(cd "$(dirname "${VCOIL:-$BUILD/vcoil}")" && pwd)/$(basename "${VCOIL:-$BUILD/vcoil}")
SRC=$(pwd)
T=$(mktemp -d /tmp/vc_slurm.XXXXXX)
chmod 755 "$T"
H=$(hostname -s)
PIDS=""
cleanup() {
    for p in $PIDS; do kill "$p" 2>/dev/null; done
    sleep 1
    rm -rf "$T"
}
trap cleanup EXIT
echo "1..4"
for b in munged mungekey slurmctld slurmd sbatch squeue; do
    command -v $b >/dev/null 2>&1 || PATH=$PATH:/usr/sbin
done
mkdir -p "$T/munge" "$T/state" "$T/spool" "$T/out"
chmod 700 "$T/munge"
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$T/munge/munge.key"
SOCK="$T/munge/munge.socket"
munged --force --key-file="$T/munge/munge.key" --socket="$SOCK" --pid-file="$T/munge/munged.pid" \
    --log-file="$T/munge/munged.log" --seed-file="$T/munge/munged.seed" 2>"$T/munged.err"
sleep 1
[ -f "$T/munge/munged.pid" ] && PIDS="$(cat "$T/munge/munged.pid")"
PORT=$((20000 + $$ % 20000))
cat >"$T/slurm.conf" <<CONF
ClusterName=vcoiltest
SlurmctldHost=$H
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCK
CredType=cred/munge
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
NodeName=$H CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$H Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$T/slurm.conf"
slurmctld -D -f "$SLURM_CONF" >"$T/slurmctld.out" 2>&1 &
PIDS="$PIDS $!"
sleep 2
slurmd -D -f "$SLURM_CONF" >"$T/slurmd.out" 2>&1 &
PIDS="$PIDS $!"
up=0
for i in $(seq 1 30); do
    if sinfo -h -o %T 2>/dev/null | grep -q idle; then up=1; break; fi
    sleep 1
done
if [ $up = 1 ]; then echo "ok 1 one-node cluster up"; else
    echo "not ok 1 one-node cluster up"; tail -5 "$T/slurmctld.log" "$T/slurmd.log" "$T/munged.err" 2>/dev/null | sed 's/^/# /'
    exit 0
fi
N=4
ARGS="--vary magnet.br=normal(1.3T,0.013T) --vary coil.clearance=uniform(0.95mm,1.05mm) --samples 8 --seed 5 --set fem.size_scale=2"
cd "$T/out" || exit 1
# the settings through the environment (--export=ALL): --export's own list splits on commas
jid=$(VCOIL="$V" N=$N OUT="$T/out" DESIGN=data/designs/grand_key.ini ARGS="$ARGS" \
    sbatch --parsable --array=0-$((N - 1)) --chdir="$SRC" --export=ALL \
    "$SRC/data/studies/study_slurm.sbatch" 2>"$T/sbatch.err")
if [ -n "$jid" ]; then echo "ok 2 sbatch --array=0-$((N - 1)) (job $jid)"; else
    echo "not ok 2 sbatch"; sed 's/^/# /' "$T/sbatch.err"; exit 0; fi
for i in $(seq 1 300); do
    [ -z "$(squeue -h -j "$jid" 2>/dev/null)" ] && break
    sleep 1
done
cd "$SRC" || exit 1
# shellcheck disable=SC2086
"$V" study data/designs/grand_key.ini $ARGS -o "$T/single" >/dev/null 2>&1
if "$V" study merge "$T/out/shard0" "$T/out/shard1" "$T/out/shard2" "$T/out/shard3" -o "$T/merged" >"$T/merge.log" 2>&1; then
    echo "ok 3 the four array tasks' shards merged"
else
    echo "not ok 3 merge"; sed 's/^/# /' "$T/merge.log"; ls "$T/out" | sed 's/^/# /'; cat "$SRC"/vcoil-study-*.log 2>/dev/null | sed 's/^/# /'
fi
if cmp -s "$T/single/study.csv" "$T/merged/study.csv" && cmp -s "$T/single/study.json" "$T/merged/study.json"; then
    echo "ok 4 merged files identical to one run"
else
    echo "not ok 4 merged files differ from one run"
fi
rm -f "$SRC"/vcoil-study-"$jid"_*.log
