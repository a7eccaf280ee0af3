#!/bin/sh
# A one-node Slurm cluster on this machine for the tests (issue 6): munge,
# slurmctld and slurmd on localhost, Debian's slurm-wlm. Idempotent: a
# running cluster is left as it is. Needs root (daemons, /etc/slurm) and,
# the first time, apt-get. Exit 0 when `sbatch` works; otherwise exit 77
# with the reason on stderr, so that callers skip rather than fail.
set -u

skip() {
    echo "slurm unavailable: $*" >&2
    exit 77
}

# A job must actually run, not just be accepted: a node that registers but
# never starts jobs would leave `sbatch --wait` blocked for ever.
probe() {
    dir=$(mktemp -d)
    printf '#!/bin/sh\ntrue\n' >"$dir/probe.sh"
    if timeout 120 sbatch --wait --time=1 --job-name=probe -o /dev/null "$dir/probe.sh" >/dev/null 2>&1; then
        rm -rf "$dir"
        exit 0
    fi
    scancel --name=probe >/dev/null 2>&1
    rm -rf "$dir"
    skip "the cluster accepted a probe job but did not run it within 120 s (see /var/log/slurm)"
}

# Already up (here, or a real cluster this machine submits to)?
if sinfo -h -o %t 2>/dev/null | grep -Eq '^(idle|mix|alloc)'; then
    probe
fi

[ "$(id -u)" = 0 ] || skip "needs root to run slurmctld/slurmd (uid $(id -u))"

if ! command -v slurmctld >/dev/null 2>&1 || ! command -v munged >/dev/null 2>&1 || ! command -v pgrep >/dev/null 2>&1; then
    command -v apt-get >/dev/null 2>&1 || skip "slurm-wlm is not installed and there is no apt-get"
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends slurm-wlm munge procps >/tmp/slurm-apt.log 2>&1 \
        || skip "apt-get install slurm-wlm munge failed (see /tmp/slurm-apt.log)"
fi

host=$(hostname -s)
cpus=$(nproc)

# munge: a key, its run directory, the daemon as user munge.
mkdir -p /etc/munge /run/munge /var/log/munge /var/lib/munge
if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
fi
chown -R munge:munge /etc/munge /run/munge /var/log/munge /var/lib/munge 2>/dev/null
chmod 0700 /etc/munge
chmod 0400 /etc/munge/munge.key
if ! pgrep -x munged >/dev/null 2>&1; then
    runuser -u munge -- /usr/sbin/munged || skip "munged did not start"
fi

mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat >/etc/slurm/slurm.conf <<CONF
# Written by tests/slurm/start-local-slurm.sh: one node, no accounting.
ClusterName=local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF

pgrep -x slurmctld >/dev/null 2>&1 || slurmctld || skip "slurmctld did not start (see /var/log/slurm/slurmctld.log)"
pgrep -x slurmd >/dev/null 2>&1 || slurmd || skip "slurmd did not start (see /var/log/slurm/slurmd.log)"

i=0
while [ $i -lt 60 ]; do
    state=$(sinfo -h -o %t 2>/dev/null | head -n1)
    case "$state" in
        idle*|mix*|alloc*) probe ;;
        down*|drain*) scontrol update nodename="$host" state=resume >/dev/null 2>&1 ;;
    esac
    sleep 1
    i=$((i + 1))
done
skip "the node did not become idle within 60 s (sinfo: ${state:-nothing}; see /var/log/slurm)"
