# A one-node Slurm cluster for tests, sourced by scripts/suite-slurm.sh:
# slurm_start writes slurm.conf and a munge key into $SLURM_TEST_DIR, starts
# munged, slurmctld and slurmd (their pids in SLURM_TEST_PIDS) and waits
# until the node is idle; slurm_stop cancels what is left and stops exactly
# those pids. Only loopback, only this host; no cgroups: memory limits
# (--mem) are enforced by polling (jobacct_gather/linux every second with
# OverMemoryKill), time limits (--time) by slurmctld, which checks them
# about every 30 s and kills with SIGTERM, then SIGKILL after KillWait.

# Installs Debian's slurm-wlm and munge where they are missing.
slurm_install() {
  if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null \
    && command -v sbatch >/dev/null; then
    return 0
  fi
  echo "suite-slurm: installing slurm-wlm and munge" >&2
  apt-get update -q >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >&2
}

# A TCP port nobody listens on, from a range above the default Slurm ports.
free_port() {
  local port
  for _ in $(seq 1 50); do
    port=$((20000 + RANDOM % 20000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
      echo "$port"
      return 0
    fi
  done
  return 1
}

SLURM_TEST_PIDS=()

slurm_start() {
  local dir=$SLURM_TEST_DIR host cpus mem ctld_port d_port
  host=$(hostname -s)
  cpus=$(nproc)
  # The memory slurmd sees (a larger RealMemory would drain the node).
  mem=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' | head -n 1)
  mem=${mem:-1024}
  ctld_port=$(free_port)
  d_port=$(free_port)
  mkdir -p "$dir/state" "$dir/spool" "$dir/munge"
  chmod 755 "$dir/munge"

  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge/munge.key"
  munged --foreground --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munge.seed" >"$dir/munge/munged.out" 2>&1 &
  SLURM_TEST_PIDS+=($!)

  cat >"$dir/slurm.conf" <<CONF
ClusterName=strahltest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
DefMemPerCPU=$((mem / cpus))
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=task=1
JobAcctGatherParams=OverMemoryKill
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
OverTimeLimit=0
InactiveLimit=0
KillWait=5
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=strahl Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$dir/slurm.conf

  # munged must answer before the Slurm daemons authenticate with it.
  for _ in $(seq 1 50); do
    [ -S "$dir/munge/munge.socket" ] && break
    sleep 0.1
  done
  slurmctld -D -i -f "$SLURM_CONF" >"$dir/slurmctld.out" 2>&1 &
  SLURM_TEST_PIDS+=($!)
  slurmd -D -f "$SLURM_CONF" -N "$host" >"$dir/slurmd.out" 2>&1 &
  SLURM_TEST_PIDS+=($!)

  for _ in $(seq 1 120); do
    if [ "$(sinfo -h -n "$host" -o %T 2>/dev/null)" = idle ]; then
      return 0
    fi
    for pid in "${SLURM_TEST_PIDS[@]}"; do
      kill -0 "$pid" 2>/dev/null || { slurm_logs; echo "suite-slurm: a daemon (pid $pid) exited" >&2; return 1; }
    done
    sleep 0.5
  done
  slurm_logs
  echo "suite-slurm: the node did not become idle within 60 s" >&2
  return 1
}

slurm_logs() {
  local f
  for f in "$SLURM_TEST_DIR"/slurmctld.log "$SLURM_TEST_DIR"/slurmd.log "$SLURM_TEST_DIR"/*.out "$SLURM_TEST_DIR"/munge/munged.log; do
    [ -s "$f" ] && { echo "--- $f" >&2; tail -n 20 "$f" >&2; }
  done
  return 0
}

# Cancels every job of the test cluster, then stops the daemons started
# above (by pid), newest first.
slurm_stop() {
  local i pid
  if [ -n "${SLURM_CONF:-}" ] && [ "${#SLURM_TEST_PIDS[@]}" -gt 1 ]; then
    scancel --quiet --user="$(id -un)" 2>/dev/null || true
    for _ in $(seq 1 20); do
      [ -z "$(squeue -h 2>/dev/null)" ] && break
      sleep 0.5
    done
  fi
  for ((i = ${#SLURM_TEST_PIDS[@]} - 1; i >= 0; i--)); do
    pid=${SLURM_TEST_PIDS[$i]}
    kill "$pid" 2>/dev/null || continue
    for _ in $(seq 1 50); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -9 "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  SLURM_TEST_PIDS=()
}
