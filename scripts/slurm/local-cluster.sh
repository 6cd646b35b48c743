#!/usr/bin/env bash
# A real single-node Slurm on this machine, for the tests and for trying the scripts.
#
#   scripts/slurm/local-cluster.sh start    install (apt-get, when missing) and start
#                                           munged, slurmctld and slurmd; prints the
#                                           line that points the Slurm commands at it
#   scripts/slurm/local-cluster.sh stop     stop the daemons (by their pids)
#   scripts/slurm/local-cluster.sh status   sinfo of the running cluster
#
# Everything lives in $DUBINS_SLURM_DIR (default /tmp/dubins-slurm): slurm.conf, the
# state and spool folders, the logs and the daemons' pids. The node is this machine on
# 127.0.0.1 with the CPUs and memory `slurmd -C` reads; no accounting, no cgroups
# (proctrack/linuxproc, task/none), and a one-second scheduler so that small arrays do
# not wait seconds per wave. Needs root (apt-get, and the daemons run as root, munged
# as the munge user). The Slurm commands find the cluster through SLURM_CONF:
#
#   export SLURM_CONF=/tmp/dubins-slurm/slurm.conf
set -euo pipefail

DIR=${DUBINS_SLURM_DIR:-/tmp/dubins-slurm}
CONF=$DIR/slurm.conf
NODE=localnode

log() { echo "local-cluster: $*" >&2; }

install_packages() {
    local missing=()
    command -v slurmctld >/dev/null || missing+=(slurmctld)
    command -v slurmd >/dev/null || missing+=(slurmd)
    command -v sbatch >/dev/null || missing+=(slurm-client)
    command -v munged >/dev/null || missing+=(munge)
    if ((${#missing[@]})); then
        log "installing ${missing[*]}"
        local t0=$SECONDS
        DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}" >"$DIR/apt.log" 2>&1 || {
            # The package lists may be missing on a fresh machine.
            DEBIAN_FRONTEND=noninteractive apt-get update -q >>"$DIR/apt.log" 2>&1
            DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}" >>"$DIR/apt.log" 2>&1
        } || { log "apt-get failed; see $DIR/apt.log"; tail -5 "$DIR/apt.log" >&2; exit 1; }
        log "installed in $((SECONDS - t0)) s"
    fi
}

start_munge() {
    if [[ -f /run/munge/munged.pid ]] && kill -0 "$(cat /run/munge/munged.pid)" 2>/dev/null; then
        return
    fi
    if [[ ! -s /etc/munge/munge.key ]]; then
        (command -v mungekey >/dev/null && mungekey --create) ||
            dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
        chown munge:munge /etc/munge/munge.key
        chmod 400 /etc/munge/munge.key
    fi
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    chmod 755 /run/munge
    runuser -u munge -- /usr/sbin/munged
    echo munged >"$DIR/munge.started"
}

write_conf() {
    local node cpus
    node=$(slurmd -C | head -1)
    node=${node/NodeName=* CPUs/NodeName=$NODE NodeAddr=127.0.0.1 CPUs}
    cpus=$(nproc)
    mkdir -p "$DIR/state" "$DIR/spool"
    cat >"$CONF" <<EOF
# Written by scripts/slurm/local-cluster.sh: a single-node cluster on 127.0.0.1.
ClusterName=dubins-local
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=6817
SlurmdPort=6818
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/slurmctld.log
SlurmdLogFile=$DIR/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1,bf_interval=1
MessageTimeout=30
ReturnToService=2
MpiDefault=none
SwitchType=switch/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MinJobAge=600
$node State=UNKNOWN
PartitionName=local Nodes=$NODE Default=YES MaxTime=INFINITE State=UP MaxCPUsPerNode=$cpus
EOF
}

wait_for_node() {
    local t0=$SECONDS
    while ((SECONDS - t0 < 30)); do
        local state
        state=$(SLURM_CONF=$CONF sinfo -h -n "$NODE" -o %t 2>/dev/null || true)
        case $state in
        idle* | mix* | alloc*) return 0 ;;
        esac
        sleep 0.2
    done
    log "the node did not come up in 30 s: $(SLURM_CONF=$CONF sinfo -h -n "$NODE" -o '%t %E' 2>&1)"
    tail -5 "$DIR/slurmctld.log" "$DIR/slurmd.log" >&2 || true
    return 1
}

start() {
    mkdir -p "$DIR"
    if [[ -f $DIR/slurmctld.fg.pid ]] && kill -0 "$(cat "$DIR/slurmctld.fg.pid")" 2>/dev/null; then
        log "already running (export SLURM_CONF=$CONF)"
        echo "export SLURM_CONF=$CONF"
        return
    fi
    install_packages
    local t0=$SECONDS
    start_munge
    write_conf
    # Foreground mode (-D), in the background, stopped by these pids.
    slurmctld -D -c -f "$CONF" >"$DIR/slurmctld.out" 2>&1 &
    echo $! >"$DIR/slurmctld.fg.pid"
    slurmd -D -N "$NODE" -f "$CONF" >"$DIR/slurmd.out" 2>&1 &
    echo $! >"$DIR/slurmd.fg.pid"
    wait_for_node || { stop; exit 1; }
    log "up in $((SECONDS - t0)) s: node $NODE, $(nproc) CPUs, partition local"
    echo "export SLURM_CONF=$CONF"
}

stop_pid() {
    local file=$1
    [[ -f $file ]] || return 0
    local pid
    pid=$(cat "$file")
    if kill -0 "$pid" 2>/dev/null; then
        kill "$pid" 2>/dev/null || true
        for _ in $(seq 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$file"
}

stop() {
    stop_pid "$DIR/slurmd.fg.pid"
    stop_pid "$DIR/slurmctld.fg.pid"
    if [[ -f $DIR/munge.started ]]; then
        stop_pid /run/munge/munged.pid
        rm -f "$DIR/munge.started"
    fi
    log "stopped"
}

case ${1:-} in
start) start ;;
stop) stop ;;
status) SLURM_CONF=$CONF sinfo ;;
*)
    echo "usage: $0 start|stop|status" >&2
    exit 2
    ;;
esac
