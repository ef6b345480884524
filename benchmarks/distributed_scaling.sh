#!/usr/bin/env bash
# Data-parallel scaling on this machine (docs/distributed.md): every trainer at its shipped
# size (the `cpu` presets and defaults), 2–4 epochs on a synth-motion corpus, in one process
# with one thread and on 2 ranks (scripts/launch.sh) with one thread each. Prints a Markdown
# table of step time and samples/s from each run's train_log (`train_seconds`: the steps
# alone, without evaluation and checkpoints; the first epoch left out) and the gradient bytes
# each step all-reduces.
#
#   benchmarks/distributed_scaling.sh [BUILD_DIR] [WORK_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
work=${2:-$(mktemp -d /tmp/oad2d-dist-XXXXXX)}
oad2d="$build/apps/oad2d/oad2d"
mkdir -p "$work"
echo "work folder: $work" >&2

[[ -d $work/data ]] || "$oad2d" -q synth-motion --out "$work/data" --clips 240 --seed 5 >/dev/null

vq=(train-vqvae --data "$work/data" --preset cpu --epochs 4 --gan-start-epoch -1)
m2t=(train-m2t --data "$work/data" --vqvae "$work/vq-1" --preset cpu --epochs 2)
traj=(train-trajectory --data "$work/data" --epochs 4)
det=(train-detector --data "$work/data" --m2t "$work/m2t-1" --vqvae "$work/vq-1" --epochs 4)

run_pair() {  # NAME OUT_FLAG ARGS...
  local name=$1 flag=$2
  shift 2
  echo "== $name: 1 process" >&2
  "$oad2d" -q --threads 1 "$@" "$flag" "$work/$name-1" >/dev/null
  echo "== $name: 2 ranks" >&2
  OAD2D_THREADS=1 "$here/scripts/launch.sh" 2 "$oad2d" -q "$@" "$flag" "$work/$name-2" >/dev/null
}
run_pair vq --out "${vq[@]}"
run_pair m2t --out "${m2t[@]}"
run_pair traj --out "${traj[@]}"
run_pair det --visual-out "${det[@]}"

python3 - "$work" <<'EOF'
import json, sys, os
work = sys.argv[1]
def log(path):
    j = json.load(open(path))
    return j if isinstance(j, list) else j["train_log"]
rows = []
for name, label, log_file, meta_file in [
        ("vq", "train-vqvae", "train_log.json", "meta.json"),
        ("m2t", "train-m2t", "train_log.json", "meta.json"),
        ("traj", "train-trajectory", "train_log.json", "meta.json"),
        ("det", "train-detector (visual)", "meta.json", "meta.json")]:
    out = []
    for n in (1, 2):
        d = os.path.join(work, f"{name}-{n}")
        meta = json.load(open(os.path.join(d, meta_file)))
        epochs = log(os.path.join(d, log_file))
        train = meta.get("train") or meta.get("config") or {}
        batch = train.get("batch") or meta.get("config", {}).get("batch")
        steps = epochs[-1].get("step")
        if steps is None:  # the visual classifier logs no step count: batches of its clips
            steps = len(epochs) * -(-meta["data"]["train_clips"] // batch)
        # Steady state: the first epoch (first-touch of every buffer, codebook set-up) left out.
        used = epochs[1:] if len(epochs) > 1 else epochs
        out.append((sum(e["train_seconds"] for e in used), steps * len(used) // len(epochs), batch))
    params = json.load(open(os.path.join(work, f"{name}-1", meta_file))).get("parameters", 0)
    rows.append((label, params, out))
print("| trainer | parameters | gradient MB / step | 1 process: step ms, samples/s | 2 ranks: step ms, samples/s | speed-up |")
print("|---|---:|---:|---:|---:|---:|")
for label, params, ((s1, n1, b), (s2, n2, _)) in rows:
    if not n1 or not n2:
        print(f"| {label} | {params} | {params*4/1e6:.2f} | {s1:.1f} s | {s2:.1f} s | {s1/s2:.2f}× |")
        continue
    print(f"| {label} | {params} | {params*4/1e6:.2f} | {1000*s1/n1:.0f} ms, {n1*b/s1:.0f}/s | "
          f"{1000*s2/n2:.0f} ms, {n2*b/s2:.0f}/s | {s1/s2:.2f}× |")
EOF
