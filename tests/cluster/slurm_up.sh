#!/usr/bin/env bash
# A real one-node SLURM cluster on this machine: munged, slurmctld and slurmd on localhost,
# one partition "debug" holding this machine's cores. For the cluster tests (make
# cluster-test); needs root and Debian's slurm-wlm and munge (installed here if missing).
#
#   tests/cluster/slurm_up.sh [DIR]     start; prints `export SLURM_CONF=DIR/slurm.conf`
#   tests/cluster/slurm_down.sh [DIR]   stop what this script started, remove DIR
#
# Everything lives in DIR (default /tmp/morphdev-slurm): config, state, spool, logs, pid
# files and a private munge socket and key, so a machine's own SLURM or munge (if any) is
# neither used nor touched. Commands reach this cluster through SLURM_CONF; jobs inherit it.
set -euo pipefail
DIR=${1:-/tmp/morphdev-slurm}
HERE=$(cd "$(dirname "$0")" && pwd)

if [ "$(id -u)" != 0 ]; then
    echo "slurm_up.sh: needs root (slurmd runs jobs as their users)" >&2; exit 1
fi
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    echo "slurm_up.sh: installing slurm-wlm and munge (apt-get)" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
if [ -e "$DIR/slurm.conf" ]; then  # a cluster left from an interrupted run: start afresh
    "$HERE/slurm_down.sh" "$DIR"
fi

mkdir -p "$DIR"/{state,spool,log,munge}
chmod 0755 "$DIR"
# munged runs as user munge and refuses a key or socket directory others may write to
# (clients need to enter the socket's directory).
chown munge:munge "$DIR/munge"
chmod 0755 "$DIR/munge"
dd if=/dev/urandom of="$DIR/munge/munge.key" bs=1024 count=1 status=none
chown munge:munge "$DIR/munge/munge.key"
chmod 0400 "$DIR/munge/munge.key"
runuser -u munge -- munged --socket="$DIR/munge/munge.socket" --key-file="$DIR/munge/munge.key" \
    --pid-file="$DIR/munge/munged.pid" --log-file="$DIR/munge/munged.log" --seed-file="$DIR/munge/munged.seed"

free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
# This machine as slurmd sees it (cores, sockets, memory), under the node name localhost;
# a little less memory than measured, so that the node is never refused for having less.
HW=$(slurmd -C | head -1 | sed -e 's/^NodeName=[^ ]* //' -e 's/ RealMemory=[0-9]*//')
MEM=$(( $(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p') * 9 / 10 ))

cat > "$DIR/slurm.conf" <<EOF
# Written by tests/cluster/slurm_up.sh: a one-node cluster on localhost.
ClusterName=morphdev
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# cred_expire also sets how long a requeued job waits before it may start again (120 s by
# default): short here, so that a requeued test job starts again within seconds.
AuthInfo=socket=$DIR/munge/munge.socket,cred_expire=10
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
# No cgroups (a container may not delegate them): processes tracked by parent pid, jobs
# bound to their cores by affinity, which is what morphdev's workers: 0 reads.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/affinity
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
# A job that ignores SIGTERM is killed soon after.
KillWait=10
MinJobAge=300
NodeName=localhost NodeAddr=127.0.0.1 $HW RealMemory=$MEM State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF

export SLURM_CONF="$DIR/slurm.conf"
slurmctld
slurmd -N localhost
# Up when the controller answers and the node is idle (it registers a moment later).
for _ in $(seq 60); do
    if scontrol ping 2>/dev/null | grep -q UP && sinfo -h -o %t 2>/dev/null | grep -qx idle; then
        echo "export SLURM_CONF=$SLURM_CONF"
        exit 0
    fi
    sleep 1
done
echo "slurm_up.sh: the cluster did not come up; logs in $DIR/log:" >&2
tail -n 20 "$DIR"/log/*.log >&2 || true
"$HERE/slurm_down.sh" "$DIR"
exit 1
