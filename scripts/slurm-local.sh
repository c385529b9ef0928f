#!/usr/bin/env bash
# A one-node Slurm on this machine, for the sweep's cluster test (run as root).
#
#   scripts/slurm-local.sh start   install (Debian packages) and start munge, slurmctld, slurmd
#   scripts/slurm-local.sh stop    stop the three daemons (by their pid files)
#
# The configuration lives in $SLURM_LOCAL (default /tmp/thermofrac-slurm): the node line
# comes from `slurmd -C`, with proctrack/linuxproc, task/none and no accounting, so
# nothing beyond the packages is needed. A munge key is created if there is none.
set -euo pipefail
dir="${SLURM_LOCAL:-/tmp/thermofrac-slurm}"
conf="$dir/slurm.conf"

stop() {
    for file in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munge/munged.pid"; do
        local pid
        pid=$(cat "$file" 2>/dev/null) || continue
        [[ -n "$pid" ]] || continue
        kill "$pid" 2>/dev/null || true
        for _ in $(seq 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        rm -f "$file"
    done
}

start() {
    if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
        || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
    fi
    stop
    mkdir -p "$dir/state" "$dir/spool" "$dir/log"
    # munge: a key readable by the munge user only, and a socket where the tools look.
    if [[ ! -s /etc/munge/munge.key ]]; then
        mungekey --create --keyfile=/etc/munge/munge.key --force
    fi
    chown munge:munge /etc/munge/munge.key
    chmod 400 /etc/munge/munge.key
    mkdir -p /run/munge /var/lib/munge /var/log/munge "$dir/munge"
    chown munge:munge /run/munge /var/lib/munge /var/log/munge "$dir/munge"
    runuser -u munge -- munged --pid-file="$dir/munge/munged.pid" --force
    node=$(slurmd -C | head -n 1)
    host=$(hostname -s)
    cat >"$conf" <<CONF
ClusterName=thermofrac-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
SchedulerType=sched/backfill
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
    export SLURM_CONF="$conf"
    slurmctld -f "$conf"
    slurmd -f "$conf"
    # Ready when the node is idle.
    for _ in $(seq 100); do
        if sinfo -h -o '%T' 2>/dev/null | grep -qx 'idle'; then
            echo "slurm: one node up (SLURM_CONF=$conf)"
            return 0
        fi
        sleep 0.2
    done
    echo "slurm: the node did not come up; logs in $dir/log" >&2
    sinfo >&2 || true
    tail -n 20 "$dir/log/"*.log >&2 || true
    return 1
}

case "${1:-}" in
    start) start ;;
    stop) stop ;;
    *) echo "usage: $0 start|stop" >&2; exit 2 ;;
esac
