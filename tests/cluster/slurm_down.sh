#!/usr/bin/env bash
# Stop the cluster tests/cluster/slurm_up.sh started in DIR (default /tmp/morphdev-slurm):
# cancel its jobs, stop slurmd, slurmctld and munged by their pid files, remove DIR.
# Safe to run twice, or on a half-started cluster.
set -uo pipefail
DIR=${1:-/tmp/morphdev-slurm}
[ -d "$DIR" ] || exit 0
export SLURM_CONF="$DIR/slurm.conf"

if [ -e "$SLURM_CONF" ] && [ -e "$DIR/slurmctld.pid" ]; then
    scancel --full --quiet --state=pending --state=running --state=suspended --user=root 2>/dev/null || true
fi
stop() {  # stop the daemon whose pid file is $1: SIGTERM, then SIGKILL after 15 s
    local pid
    [ -s "$1" ] || return 0
    pid=$(cat "$1")
    kill -0 "$pid" 2>/dev/null || return 0
    kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 30); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.5; done
    kill -KILL "$pid" 2>/dev/null
}
stop "$DIR/slurmd.pid"
# A job step's slurmstepd outlives slurmd; it is ours if its command names our spool.
for pid in $(pgrep -f "slurmstepd" 2>/dev/null); do
    if tr '\0' ' ' < "/proc/$pid/environ" 2>/dev/null | grep -q "SLURM_CONF=$SLURM_CONF"; then
        kill -KILL "$pid" 2>/dev/null
    fi
done
stop "$DIR/slurmctld.pid"
stop "$DIR/munge/munged.pid"
rm -rf "$DIR"
