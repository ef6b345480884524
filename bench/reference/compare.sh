#!/bin/bash
# Our describer and tokenizer against the public Python references, in one run, one thread
# each, batch 1 (docs/speed.md, "Describer and tokenizer"):
#   TM2T (tm2t_describe.py: its own greedy sample(), 16 words from 20 codes, TM2T's size)
#     vs bench_m2t BM_DecodeTm2tSize/1 (the same size, our cached decoder) and
#        bench_m2t BM_Describe/1 (the shipped models: VQ-VAE tokens + text, per window)
#   T2M-GPT (t2mgpt_tokenize.py: HumanVQVAE.encode of a 200-frame clip)
#     vs bench_vqvae BM_VqEncodePaper/1 (the same size) and BM_VqEncode/1 (the shipped "cpu" size)
# The references are not part of this project: check them out yourself (bench/reference/README.md)
# and pass their folders. Needs Debian's python3-torch.
#
#   bench/reference/compare.sh /tmp/refs/TM2T /tmp/refs/T2M-GPT [BUILD_DIR]
set -euo pipefail
TM2T=${1:?usage: compare.sh TM2T_DIR T2M_GPT_DIR [BUILD_DIR]}
T2MGPT=${2:?usage: compare.sh TM2T_DIR T2M_GPT_DIR [BUILD_DIR]}
BUILD=${3:-build}
HERE=$(cd "$(dirname "$0")" && pwd)
PY=/usr/bin/python3
commit_args() { git -C "$1" rev-parse HEAD > /dev/null 2>&1 || echo "--commit ${2}"; }

ours() {  # ours BINARY FILTER → "name ms" lines (wall time per iteration, ms)
  OAD2D_BENCH_THREADS=1 "$1" --benchmark_filter="$2" --benchmark_min_time=1 --benchmark_format=json 2> /dev/null |
    $PY -c 'import json,sys
for b in json.load(sys.stdin)["benchmarks"]:
    t = b["real_time"] * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
    per = b.get("items_per_second") or b.get("clips/s")
    print(b["name"], round(t, 3), round(1000.0 / per, 3) if per else "")'
}

echo "== TM2T (Python, 1 thread) =="
tm2t=$(OMP_NUM_THREADS=1 $PY "$HERE/tm2t_describe.py" --repo "$TM2T" $(commit_args "$TM2T" a8adb6f083c15552ba23daddc2d6516cc15485e8) \
  --threads 1 --words 16 --tokens 20 --repeats 10 2> /dev/null)
echo "$tm2t"
echo "== T2M-GPT (Python, 1 thread) =="
t2m=$(OMP_NUM_THREADS=1 $PY "$HERE/t2mgpt_tokenize.py" --repo "$T2MGPT" $(commit_args "$T2MGPT" b1446f1239f0fce579f922b5b10dd1b1103669cc) \
  --threads 1 --frames 200 --repeats 30 2> /dev/null)
echo "$t2m"
echo "== ours (1 thread): name, ms per iteration, ms per item =="
m2t=$(ours "$BUILD/bench/bench_m2t" 'DecodeTm2tSize|Describe/1$')
vq=$(ours "$BUILD/bench/bench_vqvae" 'VqEncode(Paper)?/1$')
printf '%s\n%s\n' "$m2t" "$vq"

$PY - "$tm2t" "$t2m" "$m2t" "$vq" << 'PYEOF'
import json, sys
tm2t, t2m = json.loads(sys.argv[1]), json.loads(sys.argv[2])
rows = {}
for line in (sys.argv[3] + "\n" + sys.argv[4]).splitlines():
    parts = line.split()
    if len(parts) >= 2:
        rows[parts[0]] = float(parts[2]) if len(parts) > 2 and parts[2] else float(parts[1])
def row(what, ours, ref, ref_name):
    print(f"| {what} | {ours:.2f} | {ref:.1f} ({ref_name}) | {ref / ours:.1f}× |")
print()
print("| ours | ms | reference ms | reference / ours |")
print("|---|---|---|---|")
ref = tm2t["ms_per_sentence"]
row("16 words, TM2T's size, cached decoder (BM_DecodeTm2tSize/1)", rows["BM_DecodeTm2tSize/1"], ref, "TM2T sample()")
row("16 words, TM2T's size, prefix re-run (BM_DecodeTm2tSize/0)", rows["BM_DecodeTm2tSize/0"], ref, "TM2T sample()")
row("one window described, shipped models (BM_Describe/1, per window)", rows["BM_Describe/1"], ref, "TM2T sample()")
ref = t2m["ms_per_clip"]
row("200 frames tokenized, T2M-GPT's size (BM_VqEncodePaper/1)", rows["BM_VqEncodePaper/1"], ref, "T2M-GPT encode")
row("200 frames tokenized, shipped size (BM_VqEncode/1)", rows["BM_VqEncode/1"], ref, "T2M-GPT encode")
PYEOF
