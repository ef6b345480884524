#!/usr/bin/env bash
# The main job on the embedded defaults (README's first command):
#   1. `oad2d analyze` on a real clip, Debian's opencv-doc vtest.avi (people walking through a
#      hall, seen from above): people found, tracked, lifted to 3-D motion, described and judged
#      → out/demo/vtest/result.json and report.html (expected: normal);
#   2. `oad2d detect` on a synthetic fall from the project's own corpus (expected: abnormal,
#      falling down, with its time span).
#   scripts/demo.sh [OUT_DIR] [MAX_FRAMES]      defaults: out/demo, 300 frames (30 s of vtest.avi)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${1:-out/demo}"
max_frames="${2:-300}"
scripts/setup.sh
oad2d=build/apps/oad2d/oad2d
mkdir -p "$out"

vtest=/usr/share/doc/opencv-doc/examples/data/vtest.avi
if [ ! -f "$vtest" ] && [ -f "$vtest.gz" ]; then
  gunzip -c "$vtest.gz" > "$out/vtest.avi"
  vtest="$out/vtest.avi"
fi
echo "== analyze $vtest (first $max_frames frames)" >&2
"$oad2d" --progress analyze "$vtest" --out "$out/vtest" --max-frames "$max_frames"

echo "== detect on a synthetic fall" >&2
"$oad2d" synth-motion --out "$out/synthetic-fall" --clips 1 --seed 7 --classes falling_down --chain-prob 1 > /dev/null
"$oad2d" detect --in "$out/synthetic-fall/new_joints/000000.npy" --out "$out/synthetic-fall.json"
python_summary='import json,sys
r=json.load(open(sys.argv[1]))
print("%s: %s%s" % (sys.argv[1], r["label"], " (%s)" % r["condition"] if r.get("condition") else ""))
print(r["explanation"])'
if command -v python3 >/dev/null 2>&1; then
  python3 -c "$python_summary" "$out/synthetic-fall.json"
else
  cat "$out/synthetic-fall.json"
fi
echo "demo: open $out/vtest/report.html in a browser" >&2
