#!/usr/bin/env bash
# Reproduces the default models in models/ with the project's own trainers, from data the
# project makes itself (the synthetic corpus). Deterministic: the corpus depends only on its
# seed; each trainer on its seed, its flags and the thread count (pinned below, since float
# reductions are split by thread).
#
#   scripts/train-defaults.sh [BUILD_DIR]          (default: build)
#   OAD2D=/path/to/oad2d scripts/train-defaults.sh  (use that binary)
#   OAD2D_TRAIN_WORK=DIR                            (where the corpus goes; default BUILD_DIR/train-defaults)
#
# Every step can be interrupted (Ctrl-C, kill -9) and rerun: the corpus is kept once complete,
# and the trainers run with --resume, continuing from their last checkpoint.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${1:-$ROOT/build}"
OAD2D="${OAD2D:-$BUILD/apps/oad2d/oad2d}"
WORK="${OAD2D_TRAIN_WORK:-$BUILD/train-defaults}"
THREADS=2
[ -x "$OAD2D" ] || { echo "train-defaults: no oad2d binary at $OAD2D (build first, or set OAD2D)" >&2; exit 1; }
mkdir -p "$WORK"

# ==== synthetic corpus (shared by all models) ===============================================
CORPUS="$WORK/synth-2000-s1"
if [ ! -f "$CORPUS/meta.json" ] || [ ! -f "$CORPUS/Std.npy" ]; then
  rm -rf "$CORPUS"
  "$OAD2D" synth-motion --out "$CORPUS" --clips 2000 --seed 1 --threads "$THREADS" > "$WORK/synth.json"
fi

# ==== VQ-VAE motion tokenizer → models/vqvae ================================================
# The "cpu" preset (width and code size 128, K = 512, 50 epochs of 32-frame windows, batch 64,
# no GAN); the paper configuration is --preset paper (K = 1024, width 512, 300 epochs, GAN from
# epoch 100).
# One torch thread: on the shared 2-core machine two OpenMP threads spun against the other jobs
# and ran several times slower than one (docs/models.md). The thread count is part of what
# makes the run reproducible bit for bit.
VQ_THREADS=1
"$OAD2D" train-vqvae --data "$CORPUS" --out "$ROOT/models/vqvae" --preset cpu --seed 1234 \
  --threads "$VQ_THREADS" --resume

# ==== motion-to-text transformer → models/m2t ===============================================
# ---- M2T section (language/ helper) --------------------------------------------------------
# The "cpu" preset: d_model 128, 4 heads, 2+2 layers, FFN 512, dropout 0.1, at most 62 motion
# tokens / 31 words; AdamW lr 1e-3 (β 0.9/0.98, weight decay 0.01), 200 warm-up steps then
# cosine decay to 5 %, label smoothing 0.1, token dropping 0.1, batch 64, 30 epochs; trained on
# the default VQ-VAE's tokens of the same corpus (cached outside models/). The paper's
# configuration is --preset paper (TM2T: 4+4 layers, d_model 512, 8 heads, FFN 2048).
# One torch thread, as for the VQ-VAE: measured on the loaded machine, an epoch took 41 s with
# one thread and over 60 s with two (docs/models.md); the count is part of the reproducibility.
M2T_EPOCHS="${M2T_EPOCHS:-30}"
M2T_THREADS=1
"$OAD2D" train-m2t --data "$CORPUS" --vqvae "$ROOT/models/vqvae" --out "$ROOT/models/m2t" \
  --preset cpu --epochs "$M2T_EPOCHS" --seed 1234 --threads "$M2T_THREADS" \
  --token-cache "$WORK/m2t-motion-tokens.json" --resume

# ==== global trajectory CVAE → models/trajectory ============================================
# ---- trajectory section (trajectory/ helper) -------------------------------------------------
# GLAMR-style CVAE (docs/trajectory.md): BiGRU context (96 per direction), latent 16, per-frame
# MLP decoder of the ego-centric trajectory; 20 epochs of 64-frame windows, batch 32, Adam 2e-3,
# KL weight 1e-3; one torch thread (as the VQ-VAE, for speed on the shared machine and
# reproducibility). meta.json gets the held-out metrics with and without simulated image cues.
"$OAD2D" train-trajectory --data "$CORPUS" --out "$ROOT/models/trajectory" --epochs 20 --seed 1234 \
  --threads 1 --resume

# ==== abnormal-behaviour detectors → models/detector-text, models/detector-visual ===========
# ---- detector section (detect/ helper) -------------------------------------------------------
# Both embedded classifiers of `oad2d detect` (docs/detection.md). Windows of 4 s every 2 s
# (the detector's own cut), labelled from the corpus segments. The text classifier (TF-IDF word
# 1–2-grams + multinomial logistic regression, temperature-calibrated on val) is trained on the
# descriptions that the default M2T model above GENERATES for the training windows, so that
# training and run time see the same describer, plus the corpus captions ("mixed": better on
# val than generated only). The visual baseline is a temporal CNN (width 96,
# 3 layers) over the window's features without the IK rotations, 40 epochs with speed, posture
# and noise augmentation. One torch thread, as above (reproducibility and speed on 2 cores).
DETECT_THREADS=1
"$OAD2D" train-detector --data "$CORPUS" --m2t "$ROOT/models/m2t" --vqvae "$ROOT/models/vqvae" \
  --text-out "$ROOT/models/detector-text" --visual-out "$ROOT/models/detector-visual" \
  --descriptions mixed --pose-jitter 0.5 --noise 0.15 --seed 1 --threads "$DETECT_THREADS" \
  > "$WORK/detector.json"
