#!/usr/bin/env bash
# Regenerates the TFLite golden outputs in tests/data/tflite/ with Google's own runtime:
# LiteRT.js (npm @litertjs/core, wasm CPU backend = XNNPack) in headless Chromium, on the
# deterministic synthetic inputs of synthetic.js. Developer tool, not part of setup:
#   apt-get install chromium        (Debian package)
#   (cd tools/goldens && npm install)
#   tools/goldens/run.sh [OUT_DIR]  (default tests/data/tflite)
# The models come from OAD2D_MODEL_DIR or models/mediapipe/node_modules/@mediapipe/pose.
# The detector (pose_detection.tflite) is cut out of pose_solution_packed_assets.data at the
# offsets its loader script lists.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out_dir="${1:-$root/tests/data/tflite}"
model_dir="${OAD2D_MODEL_DIR:-$root/models/mediapipe/node_modules/@mediapipe/pose}"
py=/usr/bin/python3   # Debian's python with numpy
chromium_bin="${CHROMIUM:-chromium}"
patterns="${OAD2D_GOLDEN_PATTERNS:-figure rings}"

[ -d "$here/node_modules/@litertjs/core" ] || (cd "$here" && npm install --no-audit --no-fund --loglevel=error)
command -v "$chromium_bin" >/dev/null || { echo "run.sh: chromium not found (apt-get install chromium)" >&2; exit 1; }

work="$(mktemp -d)"
profile="$(mktemp -d)"
cleanup() {
  if [ -n "${browser_pid:-}" ]; then
    kill "$browser_pid" 2>/dev/null || true
    wait "$browser_pid" 2>/dev/null || true   # let it finish writing its profile before removal
  fi
  rm -rf "$work" "$profile" || true
}
trap cleanup EXIT

# The detector: the byte range that the packed-assets loader names for pose_detection.tflite.
"$py" - "$model_dir" "$work/pose_detection.tflite" <<'PY'
import json, re, sys
d, out = sys.argv[1], sys.argv[2]
js = open(f"{d}/pose_solution_packed_assets_loader.js").read()
files = json.loads(re.search(r'"files"\s*:\s*(\[.*?\])', js, re.S).group(1))
entry = next(f for f in files if f["filename"].endswith("/pose_detection.tflite"))
data = open(f"{d}/pose_solution_packed_assets.data", "rb").read()
blob = data[entry["start"]:entry["end"]]
assert blob[4:8] == b"TFL3", "not a TFLite model"
open(out, "wb").write(blob)
PY

# One job per model and input pattern (synthetic.js); key = <model>_<pattern>. To keep
# tests/data small, only the "rings" runs of lite/full keep the big segmentation (Identity_2)
# and heatmap (Identity_3) outputs; the other landmark runs keep the landmark, presence and
# world outputs.
"$py" - "$model_dir" "$work" "$patterns" > "$work/jobs.json" <<'PY'
import json, sys
model_dir, work, patterns = sys.argv[1], sys.argv[2], sys.argv[3].split()
small = ["Identity", "Identity_1", "Identity_4"]
models = [
    ("pose_landmark_lite", "pose_landmark_lite.tflite", f"{model_dir}/pose_landmark_lite.tflite", "unit", "256x256, u8/255"),
    ("pose_landmark_full", "pose_landmark_full.tflite", f"{model_dir}/pose_landmark_full.tflite", "unit", "256x256, u8/255"),
    ("pose_landmark_heavy", "pose_landmark_heavy.tflite", f"{model_dir}/pose_landmark_heavy.tflite", "unit", "256x256, u8/255"),
    ("pose_detection", "pose_detection.tflite (from pose_solution_packed_assets.data)",
     f"{work}/pose_detection.tflite", "signed", "224x224, u8/127.5-1"),
]
jobs = []
for p in patterns:
    for key, name, path, rng, size in models:
        keep = None if key == "pose_detection" or (p == "rings" and key != "pose_landmark_heavy") else small
        jobs.append({"key": f"{key}_{p}", "model_name": name, "model": f"/model/{key}.tflite", "model_file": path,
                     "range": rng, "pattern": p, "input": f"synthetic '{p}' {size}", "outputs": keep})
print(json.dumps(jobs, indent=1))
PY

port="${OAD2D_GOLDEN_PORT:-8765}"
"$py" "$here/serve.py" --out-dir "$out_dir" --port "$port" --jobs "$work/jobs.json" --timeout 600 &
server_pid=$!
sleep 1
"$chromium_bin" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$profile" "http://127.0.0.1:$port/index.html" >"$work/chromium.log" 2>&1 &
browser_pid=$!
rc=0
wait "$server_pid" || rc=$?
if [ "$rc" -ne 0 ]; then
  echo "run.sh: golden generation failed; chromium log:" >&2
  tail -n 40 "$work/chromium.log" >&2
fi
exit "$rc"
