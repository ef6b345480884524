#!/bin/bash
# The thread policy idle and under load, side by side in one run (docs/speed.md):
#   the default (every core: coarse workers, one intra-op thread per network) against
#   --threads 1, each idle and beside BUSY busy-looping processes that this script starts
#   itself (and stops on exit), on
#     one person   `oad2d pose` on vtest.avi's first FRAMES frames at --max-side 320 (320×240;
#                  the hall from above: mostly one or two people tracked at a time early on)
#     many people  `oad2d pose` on vtest.avi's first PEOPLE_FRAMES frames, full size (≈ 8
#                  people tracked at once, 5 detector looks a frame)
# Each configuration runs REPEATS times, interleaved; the median wall time is reported with
# the ratio default / --threads 1 (> 1: the default is slower).
#
#   bench/threads_under_load.sh                 # BIN=build/apps/oad2d/oad2d REPEATS=3 BUSY=1
#   REPEATS=5 BUSY=1 FRAMES=150 PEOPLE_FRAMES=150 bench/threads_under_load.sh
set -euo pipefail
BIN=${BIN:-build/apps/oad2d/oad2d}
VIDEO=${VIDEO:-/usr/share/doc/opencv-doc/examples/data/vtest.avi}
REPEATS=${REPEATS:-3}
BUSY=${BUSY:-1}
FRAMES=${FRAMES:-150}
PEOPLE_FRAMES=${PEOPLE_FRAMES:-150}
[ -x "$BIN" ] || { echo "no oad2d binary at $BIN (build first, or set BIN)" >&2; exit 1; }
[ -f "$VIDEO" ] || { echo "no $VIDEO (Debian package opencv-doc)" >&2; exit 1; }
work=$(mktemp -d)
busy_pids=()
stop_busy() { for p in "${busy_pids[@]:-}"; do [ -n "$p" ] && kill "$p" 2>/dev/null || true; done; busy_pids=(); }
trap 'stop_busy; rm -rf "$work"' EXIT

start_busy() { for ((i = 0; i < BUSY; i++)); do (while :; do :; done) & busy_pids+=($!); done; }

# seconds CASE THREADS_ARGS...: wall seconds of one run
seconds() {
  local case=$1; shift
  local args
  if [ "$case" = one ]; then args=(--max-frames "$FRAMES" --max-side 320); else args=(--max-frames "$PEOPLE_FRAMES"); fi
  local t0 t1
  t0=$(date +%s.%N)
  "$BIN" -q pose "$VIDEO" --out "$work/out" --no-video --png-every 0 "${args[@]}" "$@" > /dev/null
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc
}

median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

echo "| clip | machine | default (s) | --threads 1 (s) | default / --threads 1 |"
echo "|---|---|---|---|---|"
for case in one many; do
  for load in idle busy; do
    [ "$load" = busy ] && start_busy
    d=(); s=()
    for ((r = 0; r < REPEATS; r++)); do
      d+=("$(seconds "$case")")
      s+=("$(seconds "$case" --threads 1)")
    done
    stop_busy
    md=$(median "${d[@]}"); ms=$(median "${s[@]}")
    label=$([ "$load" = busy ] && echo "$BUSY busy process(es)" || echo idle)
    what=$([ "$case" = one ] && echo "vtest.avi ${FRAMES} frames, 320×240" || echo "vtest.avi ${PEOPLE_FRAMES} frames, 768×576")
    printf '| %s | %s | %.2f | %.2f | %.2f |\n' "$what" "$label" "$md" "$ms" "$(echo "$md / $ms" | bc -l)"
  done
done
echo
echo "($(nproc) cores; $("$BIN" info | tr -d '\n' | sed 's/  */ /g'))"
