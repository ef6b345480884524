#!/usr/bin/env bash
# Starts N ranks of one oad2d command on this machine, with torchrun's environment
# (docs/distributed.md):
#
#   scripts/launch.sh N CMD [ARGS...]
#   scripts/launch.sh 2 build/apps/oad2d/oad2d train-vqvae --data D --out M
#
# Each rank gets MASTER_ADDR (default 127.0.0.1), MASTER_PORT (default: the first free port
# from 29500), WORLD_SIZE=N, RANK=LOCAL_RANK=r and OAD2D_THREADS = cores / N (at least 1)
# unless those are set already. On several hosts, as torchrun's --nnodes / --node_rank: run
# it on each with NNODES=H, NODE_RANK=h and MASTER_ADDR=<host 0> (and one MASTER_PORT):
# WORLD_SIZE = H·N, RANK = h·N + r.
#
#   host 0:  NNODES=2 NODE_RANK=0 MASTER_ADDR=node0 MASTER_PORT=29500 scripts/launch.sh 4 oad2d ...
#   host 1:  NNODES=2 NODE_RANK=1 MASTER_ADDR=node0 MASTER_PORT=29500 scripts/launch.sh 4 oad2d ... Rank 0's standard output passes through unchanged (the
# command's JSON result); every other line, and every rank's log, goes to standard error
# prefixed with "[rank r]". When a rank fails, the others are stopped (SIGTERM), as torchrun
# does, and the launcher exits with the failed rank's status; SIGINT/SIGTERM to the launcher
# are passed on to every rank.
set -u

usage() {
  echo "usage: $0 N CMD [ARGS...]   (N ≥ 1 ranks of CMD on this machine)" >&2
  exit 2
}
[[ $# -ge 2 ]] || usage
n=$1
shift
[[ $n =~ ^[0-9]+$ && $n -ge 1 ]] || usage

port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

nnodes=${NNODES:-1}
node_rank=${NODE_RANK:-0}
[[ $nnodes =~ ^[0-9]+$ && $nnodes -ge 1 && $node_rank =~ ^[0-9]+$ && $node_rank -lt $nnodes ]] || {
  echo "launch.sh: NNODES=$nnodes NODE_RANK=$node_rank: need 0 ≤ NODE_RANK < NNODES" >&2
  exit 2
}
if ((nnodes > 1)) && [[ -z ${MASTER_ADDR:-} || -z ${MASTER_PORT:-} ]]; then
  echo "launch.sh: NNODES=$nnodes needs MASTER_ADDR (host 0) and MASTER_PORT, the same on every host" >&2
  exit 2
fi
export MASTER_ADDR=${MASTER_ADDR:-127.0.0.1}
if [[ -z ${MASTER_PORT:-} ]]; then
  MASTER_PORT=29500
  while ! port_free "$MASTER_PORT"; do MASTER_PORT=$((MASTER_PORT + 1)); done
fi
export MASTER_PORT
export WORLD_SIZE=$((nnodes * n))
cores=$(nproc 2>/dev/null || echo 1)
threads=$((cores / n))
((threads >= 1)) || threads=1
export OAD2D_THREADS=${OAD2D_THREADS:-$threads}

# Job control: every rank runs in a process group of its own, so that stopping one stops the
# command and its log filter together.
set -m
pids=()
stop_all() {
  for p in "${pids[@]}"; do kill -TERM -- "-$p" 2>/dev/null; done
}
trap 'stop_all' INT TERM

for ((r = 0; r < n; r++)); do
  (
    export RANK=$((node_rank * n + r)) LOCAL_RANK=$r
    set -o pipefail
    if ((RANK == 0)); then
      { "$@" 2>&1 1>&3 3>&- | sed -u "s/^/[rank $RANK] /" >&2; } 3>&1
    else
      "$@" 2>&1 | sed -u "s/^/[rank $RANK] /" >&2
    fi
  ) &
  pids+=($!)
done
set +m  # the groups are made; no job-status chatter from here on

status=0
remaining=$n
while ((remaining > 0)); do
  wait -n
  rc=$?
  remaining=$((remaining - 1))
  if ((rc != 0 && status == 0)); then
    status=$rc
    echo "launch.sh: a rank exited with status $rc; stopping the others" >&2
    stop_all
  fi
done
exit "$status"
