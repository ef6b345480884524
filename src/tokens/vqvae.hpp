#pragma once
// The VQ-VAE motion tokenizer: a trained model folder → motion tokens and back. Torch-free
// header; the network lives in vqvae_net.cpp (architecture: vqvae_config.hpp).
//
// Model folder (written by train_vqvae / `oad2d train-vqvae`):
//   MODEL_DIR/model.pt        LibTorch archive (nn/checkpoint.hpp "model file"): the network's
//                             parameters and buffers, including "mean"/"std" (the dataset's
//                             normalisation) and the quantiser's codebook; reloads bit-for-bit
//   MODEL_DIR/meta.json       {"format": "oad2d-vqvae", "version": 1, "model": VqVaeConfig,
//                              "train": VqTrainConfig, "seed", "data": {...}, "metrics":
//                              {"val": {...}, "test": {...}}, "training": {...},
//                              "model_file": {"bytes", "crc32"}, "command_line", "parameters"}
//   MODEL_DIR/train_log.json  per-epoch metrics (JSON array)
//   MODEL_DIR/checkpoint.pt   only while training / after an interrupted run
//
// Length policy: a clip of T feature rows is padded by repeating its last row up to a multiple
// of f = frames_per_token() (4 by default) and gives ceil(T / f) tokens; token i covers rows
// [i·f, (i+1)·f). decode(tokens, T) crops the L·f decoded rows back to T.
//
//   auto vq = oad2d::tokens::VqVaeModel::load("models/vqvae");
//   std::vector<std::int32_t> tok = vq.encode(features);        // raw (T,263) features
//   oad2d::motion::Features back = vq.decode(tok, features.frames);
//
// Errors: a missing folder / meta.json / model.pt, a corrupt or mismatching model file →
// InputError naming the file; features with a wrong width or no rows → InputError; tokens
// outside [0, K) → InputError.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/tokens/vqvae_config.hpp"

namespace oad2d::tokens {

class VqVaeModel {
 public:
  static VqVaeModel load(const std::string& model_dir);
  VqVaeModel(VqVaeModel&&) noexcept;
  VqVaeModel& operator=(VqVaeModel&&) noexcept;
  ~VqVaeModel();

  const VqVaeConfig& config() const;
  const nlohmann::json& meta() const;
  int frames_per_token() const { return config().frames_per_token(); }
  int codebook_size() const { return config().codebook_size; }
  std::int64_t parameter_count() const;

  // Raw (un-normalised) 263-d features → ceil(T / f) tokens.
  std::vector<std::int32_t> encode(const motion::Features& features) const;
  // Several clips; clips of equal length run as one batch (the result equals encode() per clip).
  std::vector<std::vector<std::int32_t>> encode_batch(const std::vector<motion::Features>& clips) const;
  // Tokens → raw features; frames < 0 keeps all L·f rows, else crops to `frames` (≤ L·f).
  motion::Features decode(const std::vector<std::int32_t>& tokens, std::int64_t frames = -1) const;
  std::vector<motion::Features> decode_batch(const std::vector<std::vector<std::int32_t>>& tokens) const;

 private:
  struct Impl;
  explicit VqVaeModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// ---- training (`oad2d train-vqvae`) --------------------------------------------------------------

struct VqTrainOptions {
  std::string data_dir;  // HumanML3D layout (real or `oad2d synth-motion`)
  std::string out_dir;   // the model folder (created)
  VqVaeConfig model;
  VqTrainConfig train;
  bool resume = false;   // continue from out_dir/checkpoint.pt when present (same config)
  bool keep_checkpoint = false;  // keep checkpoint.pt after the last epoch
  std::int64_t checkpoint_every_steps = 0;  // 0: epoch ends (+ time) only
  double checkpoint_every_seconds = 120;    // 0: off
  bool progress = true;
  std::string command_line;  // recorded in meta.json
};

struct VqTrainResult {
  nlohmann::json meta;     // what meta.json holds
  bool resumed = false;    // continued from a checkpoint
  bool already_done = false;  // --resume on a finished folder with the same config: nothing ran
  double seconds = 0;      // wall time of this invocation
};

// Trains (or resumes) and writes the model folder. Resuming needs the same config and data
// (clip count and frames) as the checkpoint (UsageError otherwise) and gives results
// bit-identical to an uninterrupted run with the same thread count.
// Errors: bad config → UsageError; bad data → InputError; I/O → Error.
VqTrainResult train_vqvae(const VqTrainOptions& options);

// ---- tokenizing (`oad2d tokenize`) -----------------------------------------------------------

struct ClipTokens {
  std::string id;            // clip id, or the motion file name
  std::int64_t frames = 0;   // feature rows encoded
  std::vector<std::int32_t> tokens;
};

// One motion file (datasets/load_motion.hpp kinds): (T,263) features are used as they are,
// joints go through motion::compute_features first.
ClipTokens tokenize_motion_file(const VqVaeModel& model, const std::string& path);
// Every clip of `split` of a HumanML3D-layout folder (features from new_joint_vecs, or
// computed from new_joints), in split-file order.
std::vector<ClipTokens> tokenize_dataset(const VqVaeModel& model, const std::string& dir,
                                         const std::string& split = "all", bool progress = false);

// Writes tokens atomically. OUT.json: {"model": MODEL_DIR, "codebook_size", "frames_per_token",
// "clips": [{"id", "frames", "tokens": [...]}, ...]} (for a single motion file also
// "frames"/"tokens" at the top level). OUT.npy: int32 — a single motion (L,); several clips
// (N, Lmax) padded with -1, rows in `clips` order. Other extensions → UsageError.
void write_tokens(const std::string& out_path, const std::vector<ClipTokens>& clips, bool single,
                  const nlohmann::json& model_info);

}  // namespace oad2d::tokens
