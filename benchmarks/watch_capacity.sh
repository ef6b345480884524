#!/usr/bin/env bash
# How many cameras `oad2d watch` keeps in real time on this machine (docs/watch.md).
#   benchmarks/watch_capacity.sh CLIP N SECONDS [OUT]
# N cameras read CLIP (--realtime: each at the clip's own rate, as a live camera delivers) for
# SECONDS; prints per camera the frames processed, the frames skipped because processing fell
# behind, the mean and last frame-to-verdict latency, and the process's peak resident memory.
set -euo pipefail
clip="$1" n="$2" seconds="$3" out="${4:-$(mktemp -d)}"
oad2d="${OAD2D:-$(dirname "$0")/../build/apps/oad2d/oad2d}"
mkdir -p "$out"
{
  printf '{"cameras": ['
  for ((i = 0; i < n; i++)); do
    ((i)) && printf ', '
    printf '{"name": "cam%d", "source": "%s", "realtime": true}' "$i" "$clip"
  done
  printf ']}\n'
} >"$out/cameras.json"
/usr/bin/time -f '%M' -o "$out/maxrss_kb" "$oad2d" watch --config "$out/cameras.json" --out "$out/run" \
  --duration "$seconds" --no-http --quiet-events --quiet
python3 - "$out" "$seconds" <<'PY'
import json, sys
out, seconds = sys.argv[1], float(sys.argv[2])
stopped = [json.loads(l) for l in open(out + "/run/events.jsonl") if '"type":"stopped"' in l][-1]
for name, c in stopped["cameras"].items():
    total = c["frames"] + c["dropped"]
    print(f"{name}: {c['frames']} frames processed ({c['frames'] / seconds:.1f}/s), {c['dropped']} skipped "
          f"({100.0 * c['dropped'] / max(total, 1):.1f} %), {c['judgements']} verdicts, frame-to-verdict "
          f"{c['verdict_latency_mean_s']:.2f} s mean / {c['verdict_latency_max_s']:.2f} s max")
print(f"peak resident memory: {int(open(out + '/maxrss_kb').read()) / 1024:.0f} MiB")
PY
