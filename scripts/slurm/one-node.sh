#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for testing the batch scripts beside this one
# against a real scheduler: munged, slurmctld and slurmd from Debian's packages (munge,
# slurmctld, slurmd, slurm-client), started without systemd, configured in a folder of their
# own (no /etc/slurm/slurm.conf is written), and stopped by their process ids.
#
#   scripts/slurm/one-node.sh start DIR   # then: export SLURM_CONF=DIR/slurm.conf
#   scripts/slurm/one-node.sh stop DIR
#
# Runs as root (the daemons' users are root and munge).
set -euo pipefail
cmd=${1:?start or stop}
dir=$(realpath -m "${2:?a folder for the configuration, state and logs}")
conf="$dir/slurm.conf"

stop() {
    for pid in "$dir"/slurmd.pid "$dir"/slurmctld.pid /run/munge/munged.pid; do
        if [ -s "$pid" ]; then
            kill "$(cat "$pid")" 2>/dev/null || true
        fi
    done
    # Each daemon removes its pid file as it ends.
    for _ in $(seq 50); do
        if ! ls "$dir"/slurmd.pid "$dir"/slurmctld.pid /run/munge/munged.pid >/dev/null 2>&1; then
            return 0
        fi
        sleep 0.1
    done
}

case "$cmd" in
stop)
    stop
    exit 0
    ;;
start) ;;
*)
    echo "usage: $0 start|stop DIR" >&2
    exit 2
    ;;
esac

mkdir -p "$dir/state" "$dir/spool" "$dir/log"
host=$(hostname -s)
# The node as slurmd sees it (CPUs, sockets, memory), so that it registers as it is.
node=$(slurmd -C | head -n 1 | sed "s/^NodeName=[^ ]*/NodeName=$host/")
cat >"$conf" <<CONF
ClusterName=nlcsg-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MaxArraySize=100001
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
$node State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

# munged: its key comes with the package; its socket folder is made by systemd elsewhere.
if [ ! -s /etc/munge/munge.key ]; then
    /usr/sbin/mungekey --create --keyfile=/etc/munge/munge.key
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
fi
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
chmod 0755 /run/munge
if ! [ -S /run/munge/munge.socket.2 ] || ! munge -n >/dev/null 2>&1; then
    runuser -u munge -- /usr/sbin/munged --force
fi
slurmctld -f "$conf"
slurmd -f "$conf"
export SLURM_CONF="$conf"
for _ in $(seq 100); do
    state=$(sinfo -h -o %T 2>/dev/null || true)
    if [ "$state" = idle ]; then
        echo "one-node Slurm up: export SLURM_CONF=$conf"
        exit 0
    fi
    sleep 0.2
done
echo "Slurm did not come up (node state: ${state:-none}); logs in $dir/log" >&2
tail -n 20 "$dir"/log/*.log >&2 || true
stop
exit 1
