#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for trying the job-array recipe and for its test
# (tests/slurm.rs): munge, slurmctld and slurmd, with their configuration, state and logs in DIR.
#
#   scripts/slurm/single-node.sh install      # Debian's slurm-wlm and munge (needs root or sudo)
#   scripts/slurm/single-node.sh start DIR    # then: export SLURM_CONF=DIR/slurm.conf
#   scripts/slurm/single-node.sh stop DIR
#
# The daemons run as root with process tracking by parent process (proctrack/linuxproc), so no
# cgroups or systemd are needed; accounting is off.
set -euo pipefail
command=${1:?usage: single-node.sh install | start DIR | stop DIR}
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo=sudo; fi

case "$command" in
install)
    if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
        echo "== installing slurm-wlm and munge from Debian's packages"
        $sudo apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
            slurm-wlm munge >/dev/null
    fi
    ;;
start)
    root=$(realpath -m "${2:?usage: single-node.sh start DIR}")
    mkdir -p "$root"/{state,spool,log}
    host=$(hostname -s)
    cat >"$root/slurm.conf" <<CONF
ClusterName=covplan
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$root/state
SlurmdSpoolDir=$root/spool
SlurmctldPidFile=$root/slurmctld.pid
SlurmdPidFile=$root/slurmd.pid
SlurmctldLogFile=$root/log/slurmctld.log
SlurmdLogFile=$root/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
MinJobAge=3600
KillWait=10
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
    export SLURM_CONF="$root/slurm.conf"
    $sudo mkdir -p /run/munge /var/lib/munge /var/log/munge
    if [ ! -s /etc/munge/munge.key ]; then $sudo mungekey --create; fi
    pgrep -x munged >/dev/null || $sudo munged --force
    $sudo slurmctld -c -f "$SLURM_CONF"
    $sudo slurmd -c -f "$SLURM_CONF"
    for _ in $(seq 60); do
        if sinfo -h -o %T 2>/dev/null | grep -q idle; then
            echo "Slurm is up: export SLURM_CONF=$SLURM_CONF"
            exit 0
        fi
        sleep 1
    done
    echo "Slurm did not come up; the end of its logs:" >&2
    tail -n 30 "$root"/log/*.log >&2
    exit 1
    ;;
stop)
    root=$(realpath -m "${2:?usage: single-node.sh stop DIR}")
    for daemon in slurmd slurmctld; do
        if [ -s "$root/$daemon.pid" ]; then $sudo kill "$(cat "$root/$daemon.pid")" 2>/dev/null || true; fi
    done
    ;;
*)
    echo "usage: single-node.sh install | start DIR | stop DIR" >&2
    exit 2
    ;;
esac
