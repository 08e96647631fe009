# A throw-away one-node SLURM cluster on localhost, for tests (source this file from bash; needs root).
#
#   source tests/cluster/local_slurm.sh
#   slurm_start DIR [TOP]  # munged, slurmctld and slurmd under DIR, loopback only; exports SLURM_CONF
#   ...                    # sbatch, squeue, scontrol, scancel now talk to it
#   slurm_stop             # cancels every job, stops the daemons, kills what they left and the reaper (by id)
#   slurm_leftovers        # prints the processes of this cluster still alive (nothing after slurm_stop)
#
# The daemons and the jobs carry GCMAP_SLURM_TEST=DIR in their environment, and slurmstepd (which slurmd
# double-forks away from itself and which clears its environment) keeps slurmd's log under DIR open, so every
# process of the cluster is found by id in /proc, whoever its parent is now.
# slurm_reaper PID DIR TOP is started detached by slurm_start: when PID (the test) dies without cleaning up, e.g.
# killed by ctest's TIMEOUT, the reaper kills what is left and removes DIR and TOP.

_slurm_log() { echo "local_slurm: $*" >&2; }

# Free TCP port on the loopback (bound, read, released: the daemons take it a moment later).
_slurm_free_port() {
  /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# True when process $1 descends from this shell (walks the parent ids in /proc/PID/stat).
_slurm_is_ours() {
  local p=$1 line rest
  while [ -n "$p" ] && [ "$p" -gt 1 ]; do
    [ "$p" = "$$" ] && return 0
    { read -r line <"/proc/$p/stat"; } 2>/dev/null || return 1
    rest=${line##*) }
    set -- $rest
    p=$2
  done
  return 1
}

# Process ids of the cluster in DIR but the listed ones, this shell and its descendants (the helpers of the scan
# itself carry the mark too): those whose environment holds GCMAP_SLURM_TEST=DIR (the daemons, the jobs) or that
# hold a file under DIR open (slurmstepd clears its environment but keeps slurmd's log open).
_slurm_marked_pids() {
  local dir=$1
  shift
  local f p seen=" "
  for f in $(grep -lzxF "GCMAP_SLURM_TEST=$dir" /proc/[0-9]*/environ 2>/dev/null) \
    $(find /proc/[0-9]*/fd -maxdepth 1 -lname "$dir/*" 2>/dev/null); do
    p=${f#/proc/}
    p=${p%%/*}
    case " $* $seen " in *" $p "*) continue ;; esac
    seen="$seen$p "
    if _slurm_is_ours "$p"; then continue; fi
    if [ -d "/proc/$p" ]; then echo "$p"; fi
  done
  return 0  # (callers run under set -e: a process gone during the scan is no error)
}

# Kills (TERM, then KILL after a grace period) every marked process of DIR but the listed ones.
_slurm_kill_marked() {
  local dir=$1
  shift
  local pids i
  pids=$(_slurm_marked_pids "$dir" "$@")
  [ -z "$pids" ] && return 0
  kill -TERM $pids 2>/dev/null || true
  for i in $(seq 1 20); do
    pids=$(_slurm_marked_pids "$dir" "$@")
    [ -z "$pids" ] && return 0
    sleep 0.25
  done
  kill -KILL $pids 2>/dev/null || true
  sleep 0.5
}

slurm_reaper() {
  local watched=$1 dir=$2 also=${3:-}
  while kill -0 "$watched" 2>/dev/null; do sleep 1; done
  [ -d "$dir" ] || exit 0
  _slurm_kill_marked "$dir" $$
  rm -rf "$dir" ${also:+"$also"}
}

slurm_start() {
  SLURM_DIR=$1
  local also=${2:-}  # a folder the reaper removes as well (the test's)
  mkdir -p "$SLURM_DIR"/{munge,run,state,spool,log}
  # munged wants its socket's folder (and the folders above) searchable by everyone, its key private.
  chmod 755 "$SLURM_DIR" "$SLURM_DIR/run"
  chmod 700 "$SLURM_DIR/munge"
  export GCMAP_SLURM_TEST=$SLURM_DIR
  # The reaper: detached (double fork, own session) so a kill of the test's process tree does not take it along.
  local me=$$
  (setsid bash -c "source '${BASH_SOURCE[0]}'; slurm_reaper $me '$SLURM_DIR' '$also'" </dev/null >/dev/null 2>&1 &)

  # MUNGE with its own key and socket.
  local m=$SLURM_DIR/munge
  dd if=/dev/urandom of="$m/munge.key" bs=1024 count=1 status=none
  chmod 400 "$m/munge.key"
  munged --foreground --socket="$SLURM_DIR/run/munge.socket" --key-file="$m/munge.key" --pid-file="$m/munged.pid" \
    --log-file="$m/munged.log" --seed-file="$m/munged.seed" --num-threads=2 >"$SLURM_DIR/log/munged.out" 2>&1 &
  SLURM_MUNGED_PID=$!
  local i
  for i in $(seq 1 50); do
    [ -S "$SLURM_DIR/run/munge.socket" ] && break
    sleep 0.1
  done
  if ! munge -n -S "$SLURM_DIR/run/munge.socket" | unmunge -S "$SLURM_DIR/run/munge.socket" >/dev/null; then
    _slurm_log "munged did not start:"
    cat "$SLURM_DIR/log/munged.out" >&2 || true
    return 1
  fi

  # slurm.conf: this host only, loopback, free ports, no cgroups, no accounting.
  local host mem ctl_port d_port
  host=$(hostname -s)
  mem=$(awk '/^MemTotal:/ { m = int($2 / 1024) - 2048; if (m < 1024) m = int($2 / 2048); print m }' /proc/meminfo)
  ctl_port=$(_slurm_free_port)
  d_port=$(_slurm_free_port)
  while [ "$d_port" = "$ctl_port" ]; do d_port=$(_slurm_free_port); done
  SLURM_NODE=$host
  cat >"$SLURM_DIR/slurm.conf" <<CONF
ClusterName=gcmaptest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SLURM_DIR/run/munge.socket
StateSaveLocation=$SLURM_DIR/state
SlurmdSpoolDir=$SLURM_DIR/spool
SlurmctldPidFile=$SLURM_DIR/slurmctld.pid
SlurmdPidFile=$SLURM_DIR/slurmd.pid
SlurmctldLogFile=$SLURM_DIR/log/slurmctld.log
SlurmdLogFile=$SLURM_DIR/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/backfill
ReturnToService=2
SlurmdParameters=config_overrides
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=600
MessageTimeout=20
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host CPUs=2 RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$SLURM_DIR/slurm.conf
  slurmctld -D -i -f "$SLURM_CONF" >"$SLURM_DIR/log/slurmctld.out" 2>&1 &
  SLURM_CTLD_PID=$!
  slurmd -D -N "$host" -f "$SLURM_CONF" >"$SLURM_DIR/log/slurmd.out" 2>&1 &
  SLURM_D_PID=$!
  local state=""
  for i in $(seq 1 120); do
    state=$(sinfo -h -N -n "$host" -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    if ! kill -0 "$SLURM_CTLD_PID" 2>/dev/null || ! kill -0 "$SLURM_D_PID" 2>/dev/null; then break; fi
    sleep 0.5
  done
  if [ "$state" != idle ]; then
    _slurm_log "the node did not come up (state '$state'); logs:"
    tail -n 30 "$SLURM_DIR"/log/* >&2 || true
    return 1
  fi
  _slurm_log "node $host up: 2 CPUs, ${mem} MB, slurmctld port $ctl_port, slurmd port $d_port, conf $SLURM_CONF"
}

slurm_stop() {
  [ -n "${SLURM_DIR:-}" ] || return 0
  if [ -n "${SLURM_CTLD_PID:-}" ] && kill -0 "$SLURM_CTLD_PID" 2>/dev/null; then
    scancel --full --quiet --partition=debug 2>/dev/null || true
    local i
    for i in $(seq 1 40); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.25
    done
  fi
  local p
  for p in ${SLURM_D_PID:-} ${SLURM_CTLD_PID:-} ${SLURM_MUNGED_PID:-}; do kill -TERM "$p" 2>/dev/null || true; done
  for p in ${SLURM_D_PID:-} ${SLURM_CTLD_PID:-} ${SLURM_MUNGED_PID:-}; do
    for _ in $(seq 1 40); do
      kill -0 "$p" 2>/dev/null || break
      sleep 0.25
    done
    kill -KILL "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  _slurm_kill_marked "$SLURM_DIR"
}

# Prints what of this cluster is still running: processes marked with its folder, or naming it on their command line.
slurm_leftovers() {
  [ -n "${SLURM_DIR:-}" ] || return 0
  local p cmd seen=" "
  for p in ${SLURM_D_PID:-} ${SLURM_CTLD_PID:-} ${SLURM_MUNGED_PID:-}; do
    if kill -0 "$p" 2>/dev/null; then echo "$p (a daemon of this cluster)"; fi
  done
  for p in $(_slurm_marked_pids "$SLURM_DIR") $(pgrep -f -- "$SLURM_DIR" || true); do
    case "$seen" in *" $p "*) continue ;; esac
    seen="$seen$p "
    if _slurm_is_ours "$p"; then continue; fi
    cmd=$({ tr '\0' ' ' <"/proc/$p/cmdline"; } 2>/dev/null) || continue
    echo "$p $cmd"
  done
  return 0
}
