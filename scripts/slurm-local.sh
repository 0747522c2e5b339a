#!/usr/bin/env bash
# A one-node Slurm on this machine, for the sweep executor's tests and for trying
# `remedi sweep --slurm` (docs/sweeps.md). Debian's slurm-wlm and munge
# (scripts/install-deps.sh), no systemd: the daemons are started here, as root.
#   scripts/slurm-local.sh start    munge key, munged, slurm.conf, slurmctld, slurmd; waits
#                                   until sinfo shows the node idle
#   scripts/slurm-local.sh stop     stops the three daemons (by their pid files)
#   scripts/slurm-local.sh status   what runs, and sinfo
# Idempotent: start leaves running daemons alone and replaces stale pid files; stop is a
# no-op when nothing runs. It writes /etc/slurm/slurm.conf only when that file is absent or
# was written by this script (it says so in its first line); state lives under
# /var/spool/remedi-slurm, logs under /var/log/remedi-slurm, pid files under
# /run/remedi-slurm.
set -euo pipefail

STATE=/var/spool/remedi-slurm
LOGS=/var/log/remedi-slurm
RUN=/run/remedi-slurm
CONF=${SLURM_CONF:-/etc/slurm/slurm.conf}
MARK="# Written by remedi scripts/slurm-local.sh (a one-node Slurm for this host)."
MUNGE_KEY=/etc/munge/munge.key
MUNGE_PID=/run/munge/munged.pid
WAIT_S=${SLURM_LOCAL_WAIT_S:-60}

say() { echo "slurm-local: $*"; }
die() { echo "slurm-local: $*" >&2; exit 1; }

need_root() { [ "$(id -u)" -eq 0 ] || die "expected to run as root, got uid $(id -u)"; }

# The pid in FILE if that process is alive and is NAME, else nothing (a stale file is removed).
alive_pid() {
  local file=$1 name=$2 pid
  [ -f "$file" ] || return 0
  pid=$(tr -dc '0-9' <"$file")
  if [ -n "$pid" ] && [ -r "/proc/$pid/comm" ] && [ "$(cat "/proc/$pid/comm")" = "$name" ] &&
    [ "$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null)" != Z ]; then
    echo "$pid"
  else
    rm -f "$file"
  fi
}

write_conf() {
  local host cpus mem_kb mem
  host=$(hostname -s)
  cpus=$(nproc)
  mem_kb=$(awk '/^MemTotal:/ {print $2}' /proc/meminfo)
  mem=$((mem_kb / 1024 * 95 / 100))  # MB, leaving 5 % to the system
  if [ -f "$CONF" ] && ! head -1 "$CONF" | grep -qF "$MARK"; then
    die "$CONF: expected a file written by this script (or none), got another one: leave it, or move it away"
  fi
  mkdir -p "$(dirname "$CONF")"
  local tmp
  tmp=$(mktemp "$CONF.XXXXXX")
  cat >"$tmp" <<CONF
$MARK
ClusterName=remedi
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# Start the next array tasks as soon as a CPU is free (the defaults wait up to 3 s).
SchedulerParameters=sched_min_interval=0,batch_sched_delay=0,sched_interval=1
PrologEpilogTimeout=10
ReturnToService=2
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/d
SlurmctldPidFile=$RUN/slurmctld.pid
SlurmdPidFile=$RUN/slurmd.pid
SlurmctldLogFile=$LOGS/slurmctld.log
SlurmdLogFile=$LOGS/slurmd.log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MaxArraySize=100001
MaxJobCount=200000
SlurmdTimeout=120
InactiveLimit=0
KillWait=10
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  chmod 644 "$tmp"
  if [ -f "$CONF" ] && cmp -s "$tmp" "$CONF"; then
    rm -f "$tmp"
  else
    mv "$tmp" "$CONF"
    say "wrote $CONF ($host, $cpus CPUs, $mem MB)"
  fi
}

start_munge() {
  if [ ! -s "$MUNGE_KEY" ]; then
    mkdir -p /etc/munge
    if command -v mungekey >/dev/null; then
      mungekey --create --keyfile="$MUNGE_KEY" --force
    else
      dd if=/dev/urandom of="$MUNGE_KEY" bs=1 count=1024 status=none
    fi
    say "generated $MUNGE_KEY"
  fi
  chown munge:munge /etc/munge "$MUNGE_KEY"
  chmod 700 /etc/munge
  chmod 400 "$MUNGE_KEY"
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge
  chmod 755 /run/munge
  if [ -n "$(alive_pid "$MUNGE_PID" munged)" ]; then
    return
  fi
  rm -f /run/munge/munge.socket.2 /run/munge/munge.socket.2.lock
  runuser -u munge -- /usr/sbin/munged
  for _ in $(seq 50); do
    munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && return
    sleep 0.1
  done
  die "munged did not answer (see /var/log/munge/munged.log)"
}

start() {
  need_root
  command -v slurmctld >/dev/null || die "expected slurm-wlm installed (scripts/install-deps.sh), got no slurmctld"
  mkdir -p "$STATE/ctld" "$STATE/d" "$LOGS" "$RUN"
  write_conf
  start_munge
  if [ -z "$(alive_pid "$RUN/slurmctld.pid" slurmctld)" ]; then
    SLURM_CONF=$CONF slurmctld
  fi
  if [ -z "$(alive_pid "$RUN/slurmd.pid" slurmd)" ]; then
    SLURM_CONF=$CONF slurmd
  fi
  local host state=""
  host=$(hostname -s)
  for _ in $(seq $((WAIT_S * 4))); do
    state=$(SLURM_CONF=$CONF sinfo -h -N -n "$host" -o %T 2>/dev/null | head -1 || true)
    case "$state" in
      idle|mixed|allocated) say "node $host $state"; return 0 ;;
      down*|drain*) SLURM_CONF=$CONF scontrol update nodename="$host" state=resume >/dev/null 2>&1 || true ;;
    esac
    sleep 0.25
  done
  die "expected node $host idle within ${WAIT_S} s, got '${state:-no answer}' (logs in $LOGS)"
}

stop_one() {
  local file=$1 name=$2 pid
  pid=$(alive_pid "$file" "$name")
  [ -n "$pid" ] || return 0
  kill "$pid" 2>/dev/null || true
  for _ in $(seq 100); do
    [ -d "/proc/$pid" ] || break
    sleep 0.1
  done
  if [ -d "/proc/$pid" ]; then kill -9 "$pid" 2>/dev/null || true; fi
  rm -f "$file"
  say "stopped $name ($pid)"
}

stop() {
  need_root
  stop_one "$RUN/slurmd.pid" slurmd
  stop_one "$RUN/slurmctld.pid" slurmctld
  stop_one "$MUNGE_PID" munged
}

status() {
  local rc=0 pid
  for d in "$MUNGE_PID munged" "$RUN/slurmctld.pid slurmctld" "$RUN/slurmd.pid slurmd"; do
    set -- $d
    pid=$( [ -f "$1" ] && tr -dc '0-9' <"$1" || true)
    if [ -n "$pid" ] && [ -r "/proc/$pid/comm" ] && [ "$(cat "/proc/$pid/comm")" = "$2" ] &&
      [ "$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null)" != Z ]; then
      say "$2 running ($pid)"
    else
      say "$2 not running"
      rc=3
    fi
  done
  SLURM_CONF=$CONF sinfo 2>/dev/null || true
  return $rc
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) status ;;
  *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
