#!/usr/bin/env bash
# A long `oad2d watch` run on live streams, sampled (docs/watch.md, "Memory over time").
#   benchmarks/watch_soak.sh CLIP CAMERAS SECONDS OUT
# Streams CLIP in a loop, in real time, as MPEG-TS over UDP with Debian's ffmpeg (one stream
# per camera), watches them for SECONDS, and every 30 s appends to OUT/samples.tsv the
# process's resident memory and each camera's frames and skipped frames from /metrics.
set -euo pipefail
clip="$1" n="$2" seconds="$3" out="$4"
oad2d="${OAD2D:-$(dirname "$0")/../build/apps/oad2d/oad2d}"
mkdir -p "$out"
port=$((20000 + RANDOM % 20000)) http=$((40000 + RANDOM % 20000))
pids=()
cleanup() { kill "${pids[@]}" 2>/dev/null || true; }
trap cleanup EXIT
sources=()
for ((i = 0; i < n; i++)); do
  ffmpeg -nostdin -v error -re -stream_loop -1 -i "$clip" -an -c:v mpeg2video -q:v 5 -f mpegts \
    "udp://127.0.0.1:$((port + i))?pkt_size=1316" &
  pids+=($!)
  sources+=("udp://127.0.0.1:$((port + i))?overrun_nonfatal=1&fifo_size=50000")
done
"$oad2d" watch "${sources[@]}" --out "$out/run" --duration "$seconds" --http-port "$http" --quiet-events \
  2>"$out/watch.log" &
watch_pid=$!
printf 'elapsed_s\trss_mib\tframes\tskipped\n' >"$out/samples.tsv"
start=$(date +%s)
while kill -0 "$watch_pid" 2>/dev/null; do
  sleep 30
  m=$(curl -s "http://127.0.0.1:$http/metrics" || true)
  [ -n "$m" ] || continue
  rss=$(awk '/^oad2d_resident_memory_bytes /{printf "%.1f", $2 / 1048576}' <<<"$m")
  frames=$(awk '/^oad2d_frames_total\{/{s += $2} END {print s + 0}' <<<"$m")
  skipped=$(awk '/^oad2d_frames_dropped_total\{/{s += $2} END {print s + 0}' <<<"$m")
  printf '%d\t%s\t%s\t%s\n' $(($(date +%s) - start)) "$rss" "$frames" "$skipped" >>"$out/samples.tsv"
done
wait "$watch_pid"
cat "$out/samples.tsv"
