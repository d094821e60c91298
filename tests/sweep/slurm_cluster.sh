# A one-node SLURM cluster on this machine for a test, from Debian's slurm-wlm
# and munge, sourced by test_sweep.sh (case slurm). Everything private: a
# temporary directory for munged's key, socket, pid and log and for slurm's
# state, spool, pid and log files; a free port pair; SLURM_CONF pointing at its
# own slurm.conf (no file of /etc is read or changed). As root: munged runs as
# the munge user, slurmctld and slurmd as root (SlurmUser=root),
# ProctrackType=proctrack/linuxproc, TaskPlugin=task/none (no cgroups needed).
#   cluster_start DIR   start munged, slurmctld, slurmd; wait for the node to be idle
#   cluster_stop        stop the three daemons (by their pid files) and wait for them
#   cluster_watchdog P DIR  stop them and remove DIR once process P has gone, even if it was killed
#   cluster_wait JOB S  wait up to S seconds until job JOB (an array too) has left the queue

# The first of two free TCP ports on 127.0.0.1 from a start picked by the pid ($1: tries).
free_ports() {
  p=$((20000 + ($$ % 15000) * 2))
  for _ in $(seq 1 "$1"); do
    if ! ss -Hltn "( sport = :$p or sport = :$((p + 1)) )" 2>/dev/null | grep -q .; then
      echo "$p"
      return 0
    fi
    p=$((p + 2)); [ $p -gt 64000 ] && p=20000
  done
  return 1
}

cluster_log() { # the daemons' logs, for a failure's message
  for f in "$cl_dir"/munge/log "$cl_dir"/log/slurmctld.log "$cl_dir"/log/slurmd.log; do
    [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }
  done
}

cluster_start() {
  cl_dir=$1
  [ "$(id -u)" = 0 ] || { echo "slurm test: needs root (munged as the munge user, slurmd as root)" >&2; return 1; }
  for b in /usr/sbin/munged /usr/sbin/slurmctld /usr/sbin/slurmd /usr/bin/sbatch /usr/bin/squeue; do
    [ -x "$b" ] || { echo "slurm test: $b missing (Debian packages munge, slurm-wlm: .ci/setup installs them)" >&2; return 1; }
  done
  id munge > /dev/null 2>&1 || { echo "slurm test: no user munge" >&2; return 1; }
  mkdir -p "$cl_dir/munge" "$cl_dir/state" "$cl_dir/spool" "$cl_dir/log" || return 1
  chmod 755 "$cl_dir"
  # munged: its own key, socket and files; the directory open to all for the socket, writable by munge only
  chown munge:munge "$cl_dir/munge" && chmod 711 "$cl_dir/munge" || return 1
  if [ -x /usr/sbin/mungekey ]; then
    /usr/sbin/mungekey --create --keyfile="$cl_dir/munge/munge.key" || return 1
  else
    dd if=/dev/urandom of="$cl_dir/munge/munge.key" bs=1024 count=1 2> /dev/null || return 1
  fi
  chown munge:munge "$cl_dir/munge/munge.key" && chmod 600 "$cl_dir/munge/munge.key" || return 1
  m=$cl_dir/munge
  su -s /bin/sh munge -c "/usr/sbin/munged --socket=$m/sock --key-file=$m/munge.key --log-file=$m/log \
    --pid-file=$m/pid --seed-file=$m/seed" || { echo "slurm test: munged did not start"; cluster_log; return 1; } >&2
  ports=$(free_ports 200) || { echo "slurm test: no free port pair" >&2; return 1; }
  host=$(hostname -s)
  cores=$(nproc)
  export SLURM_CONF=$cl_dir/slurm.conf
  cat > "$SLURM_CONF" << EOF
ClusterName=kssweep$$
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ports
SlurmdPort=$((ports + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$m/sock
CredType=cred/munge
StateSaveLocation=$cl_dir/state
SlurmdSpoolDir=$cl_dir/spool
SlurmctldPidFile=$cl_dir/slurmctld.pid
SlurmdPidFile=$cl_dir/slurmd.pid
SlurmctldLogFile=$cl_dir/log/slurmctld.log
SlurmdLogFile=$cl_dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cores State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=10 State=UP
EOF
  /usr/sbin/slurmctld -f "$SLURM_CONF" || { echo "slurm test: slurmctld did not start"; cluster_log; return 1; } >&2
  /usr/sbin/slurmd -f "$SLURM_CONF" -N "$host" || { echo "slurm test: slurmd did not start"; cluster_log; return 1; } >&2
  for _ in $(seq 1 80); do
    [ "$(sinfo -h -o %T 2> /dev/null)" = idle ] && return 0
    sleep 0.25
  done
  { echo "slurm test: the node did not become idle in 20 s: $(sinfo 2>&1)"; cluster_log; } >&2
  return 1
}

# A watchdog in its own session that outlives a test killed without running its traps (SIGKILL,
# a ctest timeout): when process $1 is gone it stops the daemons whose pid files are in the
# directory $2, each only if its command line names that directory, and removes it.
cluster_watchdog() {
  (setsid sh -c 'while kill -0 "$1" 2> /dev/null; do sleep 1; done
    for f in "$2/slurmd.pid" "$2/slurmctld.pid" "$2/munge/pid"; do
      p=$(cat "$f" 2> /dev/null) || continue
      tr "\0" " " < "/proc/$p/cmdline" 2> /dev/null | grep -qF "$2" && kill "$p"
    done
    sleep 2
    rm -rf "$2"' watchdog "$1" "$2" < /dev/null > /dev/null 2>&1 &) # the subshell's exit leaves it to init
}

# Stop one daemon by its pid file ($1), waiting up to 5 s before SIGKILL.
stop_pidfile() {
  [ -s "$1" ] || return 0
  pid=$(cat "$1")
  kill "$pid" 2> /dev/null || return 0
  for _ in $(seq 1 50); do
    kill -0 "$pid" 2> /dev/null || return 0
    sleep 0.1
  done
  kill -9 "$pid" 2> /dev/null
}

cluster_stop() {
  [ -n "${cl_dir:-}" ] || return 0
  stop_pidfile "$cl_dir/slurmd.pid"
  stop_pidfile "$cl_dir/slurmctld.pid"
  stop_pidfile "$cl_dir/munge/pid"
}

cluster_wait() {
  n=$(($2 * 4))
  for _ in $(seq 1 "$n"); do
    [ -z "$(squeue -h -j "$1" 2> /dev/null)" ] && return 0
    sleep 0.25
  done
  { echo "slurm test: job $1 still queued after $2 s: $(squeue 2>&1)"; cluster_log; } >&2
  return 1
}
