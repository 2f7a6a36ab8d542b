#!/bin/bash
# A private single-machine Slurm cluster for the tests, from Debian's packages (slurmctld, slurmd,
# slurm-client, munge), on loopback, as root, no systemd, no cgroups; everything under DIR.
#   tests/e2e/slurm_cluster.sh start DIR [NODES [MAX_ARRAY_SIZE]]   # prints "export SLURM_CONF=..."
#   tests/e2e/slurm_cluster.sh stop DIR            # stops every daemon it started, by PID
# Facts behind the configuration: ../shared/SLURM.md (measured on these machines).
set -euo pipefail
cmd=${1:-}; dir=${2:-}
[ -n "$cmd" ] && [ -n "$dir" ] || { sed -n '2,6p' "$0" >&2; exit 2; }

stop() {
  for f in "$dir"/run/*.pid; do
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null || true
  done
  for f in "$dir"/run/*.pid; do
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
    rm -f "$f"
  done
}

free_port() {  # a TCP port nobody listens on (bash's /dev/tcp: no helper to install)
  local p
  for _ in $(seq 100); do
    p=$((20000 + RANDOM % 40000))
    (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null || { echo "$p"; return; }
  done
  echo "slurm_cluster: no free port found" >&2; exit 4
}

start() {
  local nodes=${3:-1} max_array=${4:-1001}
  for b in slurmctld slurmd sbatch squeue scancel munged mungekey; do
    command -v "$b" >/dev/null || [ -x "/usr/sbin/$b" ] || { echo "slurm_cluster: $b is not installed" >&2; exit 3; }
  done
  mkdir -p "$dir"/{etc,run,log,state,spool,munge}
  chmod 755 "$dir" "$dir/munge"
  # munge: its own key, socket and daemon.
  [ -f "$dir/munge/munge.key" ] || /usr/sbin/mungekey -c -k "$dir/munge/munge.key" >/dev/null 2>&1 ||
    dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge/munge.key"
  /usr/sbin/munged -F -f --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
    --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/seed" \
    </dev/null >/dev/null 2>&1 &
  echo $! > "$dir/run/munged.pid"
  for _ in $(seq 50); do [ -S "$dir/munge/munge.socket" ] && break; sleep 0.1; done
  local ctl_port node_port cpus node_line
  ctl_port=$(free_port); cpus=$(nproc)
  if [ "$nodes" -eq 1 ]; then
    node_port=$(free_port)
    node_line="NodeName=n1 NodeHostname=localhost NodeAddr=127.0.0.1 Port=$node_port CPUs=$cpus State=UNKNOWN"
  else
    local p1; p1=$(free_port)
    node_line="NodeName=n[1-$nodes] NodeHostname=localhost NodeAddr=127.0.0.1 Port=$p1-$((p1 + nodes - 1)) CPUs=$cpus State=UNKNOWN"
  fi
  cat > "$dir/etc/slurm.conf" <<CONF
ClusterName=skygraph-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.txt
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/%n
SlurmctldPidFile=$dir/run/slurmctld-real.pid
SlurmdPidFile=$dir/run/slurmd-%n-real.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd-%n.log
MailProg=/bin/true
ReturnToService=2
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
MpiDefault=none
MaxArraySize=$max_array
$node_line
PartitionName=main Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  /usr/sbin/slurmctld -D -i -f "$dir/etc/slurm.conf" </dev/null >"$dir/log/slurmctld.out" 2>&1 &
  echo $! > "$dir/run/slurmctld.pid"
  for i in $(seq 1 "$nodes"); do
    mkdir -p "$dir/spool/n$i"
    /usr/sbin/slurmd -D -N "n$i" -f "$dir/etc/slurm.conf" </dev/null >"$dir/log/slurmd-n$i.out" 2>&1 &
    echo $! > "$dir/run/slurmd-n$i.pid"
  done
  export SLURM_CONF="$dir/etc/slurm.conf"
  for _ in $(seq 100); do
    local idle
    idle=$(sinfo -h -o '%T %D' 2>/dev/null | awk '$1=="idle"{n+=$2} END{print n+0}')
    [ "$idle" -ge "$nodes" ] && { echo "export SLURM_CONF=$SLURM_CONF"; return 0; }
    sleep 0.2
  done
  echo "slurm_cluster: the nodes did not come up idle in 20 s; logs in $dir/log" >&2
  sinfo >&2 || true
  stop
  exit 4
}

case "$cmd" in
  start) start "$@" ;;
  stop) stop ;;
  *) sed -n '2,6p' "$0" >&2; exit 2 ;;
esac
