#!/usr/bin/env bash
# A single-node Slurm cluster in a temporary directory, for tests and measurements that submit real
# job arrays (Debian 12: slurm-wlm 22.05 and munge; run as root; no systemd, no cgroups).
#
# Sourced:
#   source tests/slurm_cluster.sh
#   slurm_cluster_missing && exit 77     # prints why and succeeds when something is missing
#   slurm_cluster_start                  # munged, slurmctld, slurmd; returns once the node is idle
#   sbatch --wait ...                    # SLURM_CONF is exported: every client uses this cluster
#   # slurm_cluster_stop runs on EXIT (also on failure, HUP, INT, PIPE, TERM); after a non-zero
#   # exit status it first prints the daemons' logs and the files in SLURM_CLUSTER_EXTRA_LOGS.
# Run:
#   bash tests/slurm_cluster.sh check    # start, run a 4-task array of `echo`, check it, stop
#
# Everything the cluster writes lives in one directory, SLURM_CLUSTER_DIR (mktemp -d under /tmp,
# removed by slurm_cluster_stop): the MUNGE key, socket, seed, log and PID file; slurm.conf;
# slurmctld's state save directory, slurmd's spool directory, both daemons' logs and PID files.
# Nothing under /etc/slurm, /etc/munge, /run/munge, /var/lib/slurm or /var/log is read or written:
# munged gets every path on its command line, slurmctld and slurmd get `-f slurm.conf`, clients get
# SLURM_CONF, and every Slurm component finds the MUNGE socket through `AuthInfo=socket=...`.
# The daemons are this shell's children and are stopped by their PIDs, never by name.

# slurm_cluster_missing: prints what prevents a cluster from starting here (one line) and returns 0;
# returns 1 when everything is in place.
slurm_cluster_missing() {
  local c
  for c in munged mungekey munge unmunge slurmctld slurmd sbatch sinfo squeue scancel scontrol sdiag; do
    if ! command -v "$c" >/dev/null 2>&1; then
      echo "slurm_cluster: $c not installed (Debian packages slurm-wlm and munge;" \
        "bash tools/setup.sh test installs them)"
      return 0
    fi
  done
  if [ ! -x /usr/bin/python3 ]; then
    echo "slurm_cluster: /usr/bin/python3 not installed (it picks the daemons' free ports)"
    return 0
  fi
  if [ "$(id -u)" -ne 0 ]; then
    echo "slurm_cluster: needs root (slurmd starts jobs as their owner; SlurmdUser=root)"
    return 0
  fi
  return 1
}

# _slurm_cluster_free_ports N: N TCP ports that nothing listens on now, one a line.
_slurm_cluster_free_ports() {
  /usr/bin/python3 - "$1" <<'EOF'
import socket, sys
held = []
for _ in range(int(sys.argv[1])):
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    held.append(s)
    print(s.getsockname()[1])
EOF
}

# _slurm_cluster_wait SECONDS PID WHAT COMMAND...: runs COMMAND every 0.1 s until it succeeds;
# fails (printing WHAT) when PID exits or SECONDS pass first.
_slurm_cluster_wait() {
  local seconds=$1 pid=$2 what=$3 tries
  shift 3
  for ((tries = 0; tries < seconds * 10; tries++)); do
    if "$@" >/dev/null 2>&1; then
      return 0
    fi
    if ! kill -0 "$pid" 2>/dev/null; then
      echo "slurm_cluster: $what: the daemon (PID $pid) exited" >&2
      return 1
    fi
    sleep 0.1
  done
  echo "slurm_cluster: $what: not ready after $seconds s" >&2
  return 1
}

_slurm_cluster_node_idle() {
  [ "$(sinfo --noheader --nodes="$SLURM_CLUSTER_NODE" --format=%t)" = "idle" ]
}

# slurmctld's main scheduler makes its first pass about 3 s after the start; a job submitted before
# waits for it. Ready once sdiag counts a cycle.
_slurm_cluster_scheduler_ran() {
  sdiag | awk '/Total cycles:/ {found = 1; exit !($3 >= 1)} END {if (!found) exit 1}'
}

_slurm_cluster_munge_works() {
  munge --socket="$SLURM_CLUSTER_DIR/munge.socket" --no-input |
    unmunge --socket="$SLURM_CLUSTER_DIR/munge.socket" --output=/dev/null
}

# slurm_cluster_since T0: seconds (2 decimals) from T0 (`date +%s.%N`) to now.
slurm_cluster_since() {
  awk -v t0="$1" -v t1="$(date +%s.%N)" 'BEGIN { printf "%.2f", t1 - t0 }'
}

# slurm_cluster_start: starts munged, slurmctld and slurmd in a new temporary directory and returns
# 0 once the node is idle and slurmctld's scheduler has made its first pass (about 3 s). Exports
# SLURM_CONF, SLURM_CLUSTER_DIR, SLURM_CLUSTER_NODE, SLURM_CLUSTER_CPUS. Installs the traps that
# stop it (EXIT; HUP, INT, PIPE and TERM exit). Returns 1 when a daemon does not come up within
# 30 s (the EXIT trap then prints the logs).
slurm_cluster_start() {
  SLURM_CLUSTER_DIR="$(mktemp -d "${TMPDIR:-/tmp}/dati-slurm.XXXXXX")"
  export SLURM_CLUSTER_DIR
  SLURM_CLUSTER_PIDS=()
  # A signal that would end the shell ends it through exit, so that the EXIT trap still runs.
  trap 'slurm_cluster_stop' EXIT
  trap 'exit 129' HUP
  trap 'exit 130' INT
  trap 'exit 141' PIPE
  trap 'exit 143' TERM
  local d="$SLURM_CLUSTER_DIR"
  chmod 711 "$d"
  mkdir -m 700 "$d/state" "$d/spool"

  # MUNGE: a fresh 1024-bit key readable by root only, and a socket in this directory; munged
  # checks that the key, the socket directory and their parents are not writable by others, and
  # that everyone may search the socket's directory (hence 711).
  mungekey --create --bits=1024 --keyfile="$d/munge.key"
  chmod 400 "$d/munge.key"
  munged --foreground --key-file="$d/munge.key" --socket="$d/munge.socket" \
    --pid-file="$d/munged.pid" --seed-file="$d/munged.seed" --log-file="$d/munged.log" \
    >"$d/munged.stderr" 2>&1 &
  SLURM_CLUSTER_PIDS+=($!)
  _slurm_cluster_wait 30 $! "munged" _slurm_cluster_munge_works || return 1

  local host cpus mem_mib ports
  host="$(hostname -s)"
  cpus="$(nproc)"
  mem_mib=$(($(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024))
  mapfile -t ports < <(_slurm_cluster_free_ports 2)
  SLURM_CLUSTER_NODE="$host"
  SLURM_CLUSTER_CPUS="$cpus"
  export SLURM_CLUSTER_NODE SLURM_CLUSTER_CPUS

  cat >"$d/slurm.conf" <<EOF
# Single-node cluster written by tests/slurm_cluster.sh; every path is inside $d.
ClusterName=dati
# slurmctld refuses to start unless the short host name is a controller; clients and slurmd
# reach it on the loopback address.
SlurmctldHost=$host(127.0.0.1)
# Free ports picked at start, so that another cluster (or a packaged one) on this host is no bother.
SlurmctldPort=${ports[0]}
SlurmdPort=${ports[1]}
# Both daemons run as root (slurmd must, to start jobs as their owner; one user keeps it simple).
SlurmUser=root
SlurmdUser=root
# MUNGE credentials for messages (auth) and job steps (cred), through this directory's munged.
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$d/munge.socket
# State, spool, logs and PID files in this directory.
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups (no systemd to delegate them): processes tracked by parent PID through /proc, tasks
# neither bound nor confined, no per-job accounting samples.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
# No accounting database, no job completion log, no MPI, no interconnect switch.
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
# Jobs are placed on single CPUs (cons_tres, CPUs as the consumable; memory is not consumed, so
# --mem only has to fit RealMemory), scheduled first in, first out. batch_sched_delay=0: batch jobs
# are not held back up to 3 s (the default) for more submissions to gather; slurmctld still
# schedules at most once a second, so an array starts one wave of tasks a second.
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
SchedulerParameters=batch_sched_delay=0
# A node that registers is idle at once (also after having been down), and the node's size below
# is taken as written rather than checked against the detected hardware.
ReturnToService=2
SlurmdParameters=config_overrides
# Finished jobs' records stay 300 s (the default): sbatch --wait takes the array tasks' exit codes
# from them, polling 2, 10, 42, 74, ... s after the submission (its sleeps grow x4 up to 32 s while
# below MinJobAge/2).
MinJobAge=300
# No mail.
MailProg=/bin/true
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mib State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$d/slurm.conf"

  # -D: stay in the foreground (this shell holds the PID; what the daemon prints before its log file
  # is open goes to *.stderr); -i: ignore any saved state.
  slurmctld -D -i -f "$d/slurm.conf" >"$d/slurmctld.stderr" 2>&1 &
  SLURM_CLUSTER_PIDS+=($!)
  _slurm_cluster_wait 30 $! "slurmctld" scontrol ping || return 1
  slurmd -D -N "$host" -f "$d/slurm.conf" >"$d/slurmd.stderr" 2>&1 &
  SLURM_CLUSTER_PIDS+=($!)
  _slurm_cluster_wait 30 $! "slurmd (node $host idle)" _slurm_cluster_node_idle || return 1
  _slurm_cluster_wait 30 "${SLURM_CLUSTER_PIDS[1]}" "slurmctld (first scheduling pass)" \
    _slurm_cluster_scheduler_ran || return 1
}

# slurm_cluster_logs: prints each daemon's log (what it printed on stderr when its log file is
# empty: in the foreground munged logs there alone, slurmctld and slurmd there too) and the last
# lines of the files matching SLURM_CLUSTER_EXTRA_LOGS.
slurm_cluster_logs() {
  local f daemon
  [ -n "${SLURM_CLUSTER_DIR:-}" ] || return 0
  for daemon in munged slurmctld slurmd; do
    f="$SLURM_CLUSTER_DIR/$daemon.log"
    [ -s "$f" ] || f="$SLURM_CLUSTER_DIR/$daemon.stderr"
    [ -s "$f" ] || continue
    echo "===== $f" >&2
    tail -n 200 "$f" >&2
  done
  # shellcheck disable=SC2086 # the globs are meant to expand
  for f in ${SLURM_CLUSTER_EXTRA_LOGS:-}; do
    [ -s "$f" ] || continue
    echo "===== $f" >&2
    tail -n 50 "$f" >&2
  done
}

# slurm_cluster_stop: cancels what is still queued or running, stops slurmd, slurmctld and munged
# (TERM, then KILL after 10 s) by PID and removes SLURM_CLUSTER_DIR. Prints the logs first when
# called on a non-zero exit status. Safe to call twice.
slurm_cluster_stop() {
  local status=$? pid i t
  # Ignored while stopping: a closed output pipe (what may have brought us here) or another signal
  # must not leave the daemons running.
  trap - EXIT
  trap '' HUP INT PIPE TERM
  [ -n "${SLURM_CLUSTER_DIR:-}" ] || return "$status"
  if [ "$status" -ne 0 ]; then
    slurm_cluster_logs
  fi
  # Jobs first, so that no slurmstepd (nor what it started) outlives slurmd.
  if [ ${#SLURM_CLUSTER_PIDS[@]} -ge 2 ] && kill -0 "${SLURM_CLUSTER_PIDS[1]}" 2>/dev/null; then
    scancel --user="$(id -un)" 2>/dev/null || true
    for ((i = 0; i < 100; i++)); do
      [ -z "$(squeue --noheader --format=%i 2>/dev/null)" ] && break
      sleep 0.1
    done
  fi
  for ((i = ${#SLURM_CLUSTER_PIDS[@]} - 1; i >= 0; i--)); do
    pid=${SLURM_CLUSTER_PIDS[i]}
    kill -TERM "$pid" 2>/dev/null || continue
    for ((t = 0; t < 100; t++)); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  SLURM_CLUSTER_PIDS=()
  rm -rf "$SLURM_CLUSTER_DIR"
  unset SLURM_CLUSTER_DIR SLURM_CONF
  trap - HUP INT PIPE TERM
  return "$status"
}

# Run as a command: the cluster's own check.
if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  set -euo pipefail
  case "${1:-}" in
    check)
      if slurm_cluster_missing; then
        exit 77
      fi
      started=$(date +%s.%N)
      slurm_cluster_start
      echo "slurm_cluster: node $SLURM_CLUSTER_NODE idle with $SLURM_CLUSTER_CPUS CPUs after" \
        "$(slurm_cluster_since "$started") s ($SLURM_CLUSTER_DIR)"
      out="$SLURM_CLUSTER_DIR/check"
      mkdir "$out"
      SLURM_CLUSTER_EXTRA_LOGS="$out/*.out"
      # --chdir: the array's working directory (the job starts there); %A job id, %a task id.
      # shellcheck disable=SC2016 # expanded by the job's shell
      sbatch --wait --array=0-3 --chdir="$out" --output="$out/%A_%a.out" \
        --wrap 'echo "task $SLURM_ARRAY_TASK_ID"'
      for i in 0 1 2 3; do
        grep -qx "task $i" "$out"/*_"$i".out || {
          echo "slurm_cluster: array task $i wrote no 'task $i'" >&2
          exit 1
        }
      done
      echo "slurm_cluster: 4-task array ran; stopping"
      ;;
    *)
      sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
      exit 2
      ;;
  esac
fi
