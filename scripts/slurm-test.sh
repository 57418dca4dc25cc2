#!/bin/bash
# A planned study on a real single-node Slurm: installs slurm-wlm and munge when sbatch is
# missing, starts munged (when not running), slurmctld and slurmd on this host with a
# minimal configuration of its own, plans 3 tiny cases with `coldspray sweep --plan`, runs
# the plan's submit.sh (job array, then collect), waits for the queue to empty and checks
# sweep.csv: 3 rows, all ran, crater depth rising with velocity. Stops the daemons it
# started. Needs root (it installs packages and runs the daemons as root); re-running works.
#
#   scripts/slurm-test.sh            # study in /tmp/coldspray-slurm-test
#   SLURM_TEST_DIR=/some/dir scripts/slurm-test.sh
set -euo pipefail

start=$(date +%s)
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
dir=${SLURM_TEST_DIR:-/tmp/coldspray-slurm-test}
state=/var/spool/slurm-coldspray-test
queue_timeout=${SLURM_TEST_TIMEOUT:-900}
export SLURM_CONF=$state/slurm.conf

fail() {
    echo "slurm-test: FAILED: $*" >&2
    exit 1
}
log() { echo "slurm-test: $*"; }

[ "$(id -u)" = 0 ] || fail "run as root (installs packages, starts the Slurm daemons)"

# --- packages ----------------------------------------------------------------------------
if ! command -v sbatch >/dev/null || ! command -v slurmctld >/dev/null \
    || ! command -v munged >/dev/null; then
    log "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq || fail "apt-get update"
    apt-get install -y -qq slurm-wlm munge >/dev/null || fail "apt-get install slurm-wlm munge"
fi

# --- stopping what this script started -----------------------------------------------------
started_munged=""
stop_pidfile() { # NAME PIDFILE: stop the process in PIDFILE if it is NAME
    local name=$1 file=$2 pid
    [ -f "$file" ] || return 0
    pid=$(cat "$file" 2>/dev/null || true)
    if [ -n "$pid" ] && [ "$(cat "/proc/$pid/comm" 2>/dev/null || true)" = "$name" ]; then
        kill "$pid" 2>/dev/null || true
        for _ in $(seq 50); do
            [ -d "/proc/$pid" ] || break
            sleep 0.2
        done
    fi
    rm -f "$file"
}
cleanup() {
    local rc=$?
    if [ -n "${job_ids:-}" ]; then
        # shellcheck disable=SC2086 # a list of job ids
        scancel $job_ids 2>/dev/null || true
    fi
    stop_pidfile slurmd "$state/slurmd.pid"
    stop_pidfile slurmctld "$state/slurmctld.pid"
    if [ -n "$started_munged" ]; then
        stop_pidfile munged /run/munge/munged.pid
    fi
    if [ "$rc" != 0 ]; then
        for f in "$state/slurmctld.log" "$state/slurmd.log"; do
            [ -f "$f" ] && { echo "--- last lines of $f" >&2; tail -n 15 "$f" >&2; }
        done
    fi
    log "elapsed $(($(date +%s) - start)) s"
}
trap cleanup EXIT

# Daemons left by an earlier run that was killed: ours, by their pid files.
stop_pidfile slurmd "$state/slurmd.pid"
stop_pidfile slurmctld "$state/slurmctld.pid"

# --- munge ---------------------------------------------------------------------------------
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    if [ ! -s /etc/munge/munge.key ]; then
        log "creating /etc/munge/munge.key"
        mkdir -p /etc/munge
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
    fi
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /etc/munge /etc/munge/munge.key /run/munge /var/log/munge /var/lib/munge
    chmod 700 /etc/munge
    chmod 400 /etc/munge/munge.key
    chmod 755 /run/munge
    rm -f /run/munge/munged.pid
    log "starting munged"
    runuser -u munge -- /usr/sbin/munged || fail "munged did not start (see /var/log/munge)"
    started_munged=yes
    for _ in $(seq 50); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.2
    done
    munge -n | unmunge >/dev/null || fail "munge does not work after starting munged"
fi

# --- slurm.conf for this one host ----------------------------------------------------------
host=$(hostname -s)
cpus=$(nproc)
mem_mb=$(awk '/^MemTotal:/ { print int($2 / 1024) }' /proc/meminfo)
real_mb=$((mem_mb * 9 / 10))
mkdir -p "$state/ctld" "$state/d"
cat >"$SLURM_CONF" <<EOF
# Written by scripts/slurm-test.sh: one host, no cgroups, no accounting.
ClusterName=coldspray-test
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
ReturnToService=2
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
SlurmctldTimeout=30
SlurmdTimeout=60
NodeName=$host CPUs=$cpus RealMemory=$real_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
log "slurm.conf in $SLURM_CONF: node $host, $cpus CPUs, RealMemory=$real_mb MB"

# --- daemons -------------------------------------------------------------------------------
log "starting slurmctld and slurmd"
slurmctld || fail "slurmctld did not start"
slurmd || fail "slurmd did not start"
node_state=""
for _ in $(seq 60); do
    node_state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
    case $node_state in
        idle*) break ;;
        down* | drain*) scontrol update nodename="$host" state=resume 2>/dev/null || true ;;
    esac
    sleep 1
done
case $node_state in
    idle*) log "node $host idle" ;;
    *) fail "node $host not idle after 60 s (sinfo state: '${node_state:-none}')" ;;
esac

# --- the study -----------------------------------------------------------------------------
log "building the release binary"
(cd "$repo" && cargo build --release -p coldspray-cli) || fail "cargo build --release"
exe=${CARGO_TARGET_DIR:-$repo/target}/release/coldspray
[ -x "$exe" ] || fail "no binary at $exe"

if [ -e "$dir" ]; then
    [ -f "$dir/plan.json" ] || fail "$dir exists and holds no plan.json; not removing it"
    rm -rf "$dir"
fi
"$exe" sweep --set particle.velocity_m_s=300,450,600 --set mesh.cells_per_diameter=4 \
    --set end_time_ns=40 --set output.paraview=false \
    --plan "$dir" --time 00:10:00 --cpus-per-task 1 --partition debug \
    || fail "coldspray sweep --plan"
submitted=$("$dir/submit.sh") || fail "$dir/submit.sh"
echo "$submitted"
job_ids=$(echo "$submitted" | sed -n 's/^array job \([0-9]*\) .*collect job \([0-9]*\)$/\1 \2/p')
[ -n "$job_ids" ] || fail "submit.sh printed no job ids"

log "waiting for the jobs to leave the queue (at most $queue_timeout s)"
waited=0
while [ -n "$(squeue -h -u "$(id -un)" 2>/dev/null || echo unreachable)" ]; do
    if [ "$waited" -ge "$queue_timeout" ]; then
        squeue -u "$(id -un)" >&2 || true
        fail "jobs still queued after $queue_timeout s"
    fi
    sleep 5
    waited=$((waited + 5))
done
job_ids=""

# --- the table -----------------------------------------------------------------------------
csv=$dir/sweep.csv
if [ ! -f "$csv" ]; then
    tail -n 20 "$dir"/slurm-*.out >&2 2>/dev/null || true
    fail "no $csv: the collect job did not write it"
fi
checked=$(awk -F, '
    NR == 1 {
        for (i = 1; i <= NF; i++) col[$i] = i
        if (!("particle.velocity_m_s" in col) || !("crater_depth_um" in col) || !("status" in col)) {
            print "header lacks particle.velocity_m_s, crater_depth_um or status"; bad = 1; exit
        }
        next
    }
    {
        n++
        v[n] = $col["particle.velocity_m_s"] + 0; d[n] = $col["crater_depth_um"] + 0
        if ($col["status"] != "ran") { print "row " n ": status " $col["status"]; bad = 1 }
    }
    END {
        if (bad) exit 1
        if (n != 3) { print n " rows, expected 3"; exit 1 }
        for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++)
            if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t; t = d[i]; d[i] = d[j]; d[j] = t }
        for (i = 2; i <= n; i++) if (!(d[i] > d[i - 1])) {
            print "crater depth " d[i] " um at " v[i] " m/s is not above " d[i - 1] " um at " v[i - 1] " m/s"
            exit 1
        }
        for (i = 1; i <= n; i++) printf "%s m/s: %s um%s", v[i], d[i], (i < n ? ", " : "\n")
    }' "$csv") || { cat "$csv" >&2; fail "$csv: $checked"; }
log "sweep.csv: 3 cases ran; crater depth rises with velocity ($checked)"
log "PASSED"
