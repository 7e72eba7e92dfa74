# shellcheck shell=bash
# A private single-node Slurm cluster in a temporary folder, for slurm_test.sh (sourced).
# Needs root and Debian's munge and slurm-wlm (slurmctld, slurmd, the client commands).
#   cluster_start DIR   starts munged, slurmctld and slurmd with everything (key, socket,
#                       config, spool, logs, pid files) inside DIR and exports SLURM_CONF;
#                       returns when the node is idle
#   cluster_stop        stops the three daemons by the pids they wrote, waits until they are
#                       gone, and fails if one is still running
# Ports are picked at random above 20000 (not Slurm's 6817/6818), so the test can run beside a
# real Slurm or beside another copy of itself.

cluster_daemons=()  # "name pid" of every daemon started

_cluster_wait_pid_file() {  # file: waits up to 20 s for a daemon's pid file
  local i
  for ((i = 0; i < 200; ++i)); do
    [[ -s $1 ]] && return 0
    sleep 0.1
  done
  return 1
}

cluster_start() {
  local d=$1 host port
  host=$(hostname -s)
  mkdir -p "$d/munge" "$d/ctld" "$d/slurmd" "$d/log"
  chmod 700 "$d/munge"
  head -c 1024 /dev/urandom >"$d/munge/munge.key"
  chmod 400 "$d/munge/munge.key"
  munged --force --key-file="$d/munge/munge.key" --socket="$d/munge/socket" \
    --log-file="$d/munge/munged.log" --pid-file="$d/munge/munged.pid" \
    --seed-file="$d/munge/munged.seed" || return 1
  _cluster_wait_pid_file "$d/munge/munged.pid" || { echo "munged wrote no pid file" >&2; return 1; }
  cluster_daemons+=("munged $(cat "$d/munge/munged.pid")")
  port=$((20000 + RANDOM % 20000))
  cat >"$d/slurm.conf" <<CONF
ClusterName=paprsektest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$d/munge/socket
CredType=cred/munge
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$d/ctld
SlurmdSpoolDir=$d/slurmd
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/log/slurmctld.log
SlurmdLogFile=$d/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SchedulerParameters=sched_interval=2
MinJobAge=600
NodeName=$host CPUs=2 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$d/slurm.conf
  slurmctld -c -f "$SLURM_CONF" || return 1
  _cluster_wait_pid_file "$d/slurmctld.pid" || { echo "slurmctld wrote no pid file" >&2; return 1; }
  cluster_daemons+=("slurmctld $(cat "$d/slurmctld.pid")")
  slurmd -c -f "$SLURM_CONF" || return 1
  _cluster_wait_pid_file "$d/slurmd.pid" || { echo "slurmd wrote no pid file" >&2; return 1; }
  cluster_daemons+=("slurmd $(cat "$d/slurmd.pid")")
  local i state=""
  for ((i = 0; i < 300; ++i)); do
    state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
    [[ $state == idle ]] && return 0
    sleep 0.1
  done
  echo "the node did not become idle (state '$state'); slurmctld log:" >&2
  tail -20 "$d/log/slurmctld.log" >&2
  return 1
}

# Pids of the processes started under this cluster (they inherit SLURM_CONF from it), other
# than this shell and its ancestors: job steps and slurmstepd processes.
_cluster_processes() {
  local f p
  # (grep without SLURM_CONF, or it would find itself)
  for f in $(env -u SLURM_CONF grep -lzxF "SLURM_CONF=$SLURM_CONF" /proc/[0-9]*/environ 2>/dev/null); do
    p=${f#/proc/}
    p=${p%/environ}
    [[ $p == "$$" || $p == "$BASHPID" || $p == "$PPID" ]] || echo "$p"
  done
}

_cluster_wait_gone() {  # pid: waits up to 10 s
  local i
  for ((i = 0; i < 100; ++i)); do
    kill -0 "$1" 2>/dev/null || return 0
    sleep 0.1
  done
  return 1
}

cluster_stop() {
  local name pid i left=0
  # Jobs first, so no job step outlives slurmd.
  if ((${#cluster_daemons[@]} >= 2)); then
    scancel --user=root 2>/dev/null || true
    for ((i = 0; i < 100; ++i)); do
      [[ -z $(squeue -h -o %i 2>/dev/null) ]] && break
      sleep 0.2
    done
  fi
  # slurmd (it runs the jobs), then the controller, then munge.
  for ((i = ${#cluster_daemons[@]} - 1; i >= 0; --i)); do
    read -r name pid <<<"${cluster_daemons[i]}"
    kill "$pid" 2>/dev/null || true
    local t0=$SECONDS
    if _cluster_wait_gone "$pid"; then
      echo "stopped $name (pid $pid) in $((SECONDS - t0)) s"
    else
      echo "$name (pid $pid) did not stop on SIGTERM; killing it" >&2
      kill -KILL "$pid" 2>/dev/null || true
      left=1
    fi
  done
  cluster_daemons=()
  for pid in $(_cluster_processes); do
    echo "process $pid of the cluster was still running: $(tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null)" >&2
    kill -KILL "$pid" 2>/dev/null || true
    left=1
  done
  return "$left"
}
