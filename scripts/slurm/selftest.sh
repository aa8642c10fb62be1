#!/usr/bin/env bash
# The Slurm job chain end to end on this machine: installs slurm-wlm and munge if missing
# (Debian; sudo only when not root), starts a one-node cluster of its own under a temporary
# folder (its own munge key and socket, a slurm.conf with ProctrackType=proctrack/linuxproc,
# TaskPlugin=task/none and the node's real CPUs and memory, ports of its own), runs
# scripts/slurm/render.sh on the Cornell box with indirect light at 4 tiles, compares the
# merged EXR with a single-process render byte for byte, stops every daemon it started (by
# pid, also on failure) and prints one summary line.
#
#   scripts/slurm/selftest.sh [LIGHTCUTS_BINARY]   (default: builds target/debug/lightcuts)
#
# The temporary folder is under $TMPDIR (default /tmp); it is removed on success and kept,
# with every daemon's and job's log, on failure.
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$(pwd)
start=$SECONDS
scene=scenes/cornell-box/indirect.toml
size=(--width 64 --height 48)
tiles=4

say() { echo "slurm selftest: $*" >&2; }
fail() {
  echo "slurm selftest: FAILED: $*" >&2
  exit 1
}
as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

# Installing. Debian's packages would start their own daemons (the system munge with the
# system key); a policy-rc.d that refuses keeps them stopped, and is removed after.
if ! command -v slurmctld > /dev/null || ! command -v slurmd > /dev/null ||
  ! command -v sbatch > /dev/null || ! command -v munged > /dev/null; then
  say "installing slurm-wlm and munge"
  policy=
  if [ ! -e /usr/sbin/policy-rc.d ]; then
    policy=/usr/sbin/policy-rc.d
    printf '#!/bin/sh\nexit 101\n' | as_root tee "$policy" > /dev/null
    as_root chmod +x "$policy"
  fi
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    slurm-wlm munge > /dev/null
  [ -z "$policy" ] || as_root rm -f "$policy"
fi

if [ $# -ge 1 ]; then
  bin=$(realpath "$1")
else
  CARGO_BUILD_JOBS=${CARGO_BUILD_JOBS:-1} nice -n 19 cargo build --quiet --bin lightcuts
  bin="$repo/target/debug/lightcuts"
fi
[ -x "$bin" ] || fail "$bin is not executable"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/lightcuts-slurm.XXXXXX")
chmod 755 "$tmp"
pids=()
ok=0
cleanup() {
  local rc=$?
  set +e
  # Jobs first, while slurmctld can still cancel them; then the daemons, newest first.
  if [ -n "${SLURM_CONF:-}" ] && [ ${#pids[@]} -ge 2 ]; then
    scancel --quiet --user="$(id -un)" 2> /dev/null
    for _ in $(seq 50); do
      [ -z "$(squeue -h -o %i 2> /dev/null)" ] && break
      sleep 0.2
    done
  fi
  for ((k = ${#pids[@]} - 1; k >= 0; k--)); do
    kill "${pids[k]}" 2> /dev/null
  done
  for ((k = ${#pids[@]} - 1; k >= 0; k--)); do
    for _ in $(seq 50); do
      kill -0 "${pids[k]}" 2> /dev/null || break
      sleep 0.1
    done
    kill -9 "${pids[k]}" 2> /dev/null
    wait "${pids[k]}" 2> /dev/null
  done
  if [ "$ok" = 1 ]; then
    rm -rf "$tmp"
  else
    echo "slurm selftest: logs kept in $tmp" >&2
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# munge: a key of our own, a socket in the folder, in the foreground so that $! is its pid.
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/out"
chmod 700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
socket="$tmp/munge/munge.socket"
munged --foreground --force --key-file="$tmp/munge/munge.key" --socket="$socket" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munge/munged.log" \
  --seed-file="$tmp/munge/munged.seed" 2> "$tmp/munge/stderr.log" &
pids+=($!)
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || fail "munged did not start ($(tail -n 3 "$tmp/munge/munged.log" 2> /dev/null))"

# slurm.conf: this host as controller and only node, with what slurmd finds on it.
host=$(hostname -s)
node=$(slurmd -C 2> /dev/null | head -n 1)
case "$node" in
  NodeName=*) node="NodeName=$host ${node#NodeName=* }" ;;
  *) node="NodeName=$host CPUs=$(nproc) RealMemory=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024))" ;;
esac
# Ports of our own, away from a system cluster's 6817 and 6818.
base=$((20000 + $$ % 20000))
user=$(id -un)
cat > "$tmp/slurm.conf" << EOF
ClusterName=lightcuts-selftest
SlurmctldHost=$host
SlurmctldPort=$base
SlurmdPort=$((base + 1))
SlurmUser=$user
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MinJobAge=600
$node State=UNKNOWN
PartitionName=selftest Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$tmp/slurm.conf"

slurmctld -D -c -f "$SLURM_CONF" > "$tmp/slurmctld.stderr" 2>&1 &
pids+=($!)
nice -n 19 slurmd -D -f "$SLURM_CONF" -N "$host" > "$tmp/slurmd.stderr" 2>&1 &
pids+=($!)
for _ in $(seq 150); do
  state=$(sinfo -h -n "$host" -o %T 2> /dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || fail "the node is '$state', not idle ($(tail -n 3 "$tmp/slurmd.log" "$tmp/slurmctld.log" 2> /dev/null))"

# The chain, then the same render in one process.
ids=$(scripts/slurm/render.sh "$scene" "$tmp/out" --tiles "$tiles" --lightcuts "$bin" \
  "${size[@]}" -- --partition=selftest --time=10) || fail "render.sh failed"
merge_id=$(awk '/^merge / {print $2}' <<< "$ids")
jobs=$(awk '{printf "%s%s", sep, $2; sep=" "}' <<< "$ids")
for _ in $(seq 600); do
  [ -z "$(squeue -h -o %i 2> /dev/null)" ] && break
  sleep 0.2
done
[ -z "$(squeue -h -o %i)" ] || fail "jobs still queued after 2 minutes: $(squeue -h)"
merge_state=$(scontrol show job "$merge_id" 2> /dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
[ "$merge_state" = COMPLETED ] ||
  fail "merge job $merge_id is ${merge_state:-gone}; logs: $(tail -n 5 "$tmp"/out/logs/*.log)"
for i in $(seq "$tiles"); do
  [ -f "$tmp/out/tiles/tile-$i-of-$tiles.exr" ] || fail "tile $i is missing"
done
"$bin" render "$scene" -o "$tmp/single.exr" "${size[@]}" --quiet
cmp -s "$tmp/out/frame.exr" "$tmp/single.exr" ||
  fail "the merged frame differs from the single-process render ($tmp/out/frame.exr, $tmp/single.exr)"
ok=1
echo "slurm selftest: passed: $tiles tiles of $scene at ${size[1]}x${size[3]} on a one-node cluster (jobs $jobs) merged into the same bytes as one process, in $((SECONDS - start)) s"
