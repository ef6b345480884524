#pragma once
// Training loop of the motion-to-text transformer on in-memory samples (torch-free header;
// LibTorch in m2t_train.cpp). The dataset side (VQ-VAE tokens, vocabulary, files) is in
// m2t_tasks.hpp; this file only knows (motion codes, word ids) pairs.
//
// Objective (TM2T Eq. 8): teacher-forced cross-entropy of every next word given the motion and
// the previous words, decoder input <sos> w1 … wn, target w1 … wn <eos>, <pad> positions
// ignored, with optional label smoothing ε (target distribution (1-ε)·onehot + ε/V).
// Augmentation (token dropping): each motion code is, with probability token_drop, either
// deleted or replaced by a random code (even odds); at least one code is kept.
// Optimiser: AdamW (β = 0.9, 0.98), linear warm-up over warmup_steps then cosine decay to
// lr·min_lr_ratio at the last step (lr_schedule = "cosine") or constant ("constant");
// gradients clipped to grad_clip (global L2 norm, 0 = off).
// Per epoch, in the JSON log: {"epoch", "step", "lr", "train_loss", "val_loss", "val_acc",
// "seconds"} (val_* = plain cross-entropy and next-word accuracy, teacher-forced, eval mode;
// absent without validation samples).
//
// Randomness: the data order (a shuffle per epoch) and the token dropping come from the
// checkpoint's std::mt19937_64 seeded with `seed`; dropout from the torch default generator
// (seeded with `seed` at the start). Checkpoints (nn/checkpoint.hpp) hold model, optimiser,
// both generators and the epoch's order; a resumed run ends bit-identical to an uninterrupted
// one with the same thread count.
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/language/m2t_model.hpp"

namespace oad2d::language {

struct M2TSample {
  std::vector<int> codes;  // motion tokens in [0, K)
  std::vector<int> words;  // word ids, without <sos>/<eos>
};

struct M2TTrainConfig {
  std::int64_t epochs = 100;
  std::int64_t batch = 64;
  double lr = 1e-4;
  double min_lr_ratio = 0.1;
  std::string lr_schedule = "cosine";  // "cosine" | "constant"
  std::int64_t warmup_steps = 0;
  double weight_decay = 0.0;
  double label_smoothing = 0.1;
  double token_drop = 0.0;  // probability per motion code
  double grad_clip = 1.0;
  std::uint64_t seed = 1234;

  nlohmann::json to_json() const;
  static M2TTrainConfig from_json(const nlohmann::json& j, const std::string& name);
  void validate() const;  // UsageError naming the field
};

struct FitOptions {
  std::string checkpoint_path;              // "" = no checkpoints
  bool resume = false;                      // continue from checkpoint_path when it exists
  std::int64_t checkpoint_every_steps = 0;  // 0 = only at epoch ends (and by time)
  double checkpoint_every_seconds = 120;    // 0 = off
  bool progress = false;
  nlohmann::json resume_key;  // must equal the checkpoint's (config, data) to resume
  // Called after every epoch with the log so far (to write train_log.json).
  std::function<void(const nlohmann::json& log)> on_epoch;
  // Testing aid: raise SIGKILL right after this optimiser step (< 0 = never).
  std::int64_t kill_after_step = -1;
};

struct FitResult {
  nlohmann::json log = nlohmann::json::array();
  bool resumed = false;
  std::int64_t steps = 0;
  double seconds = 0;        // wall time of this call
  double total_seconds = 0;  // including the runs it resumed
  int rank = 0;              // under torchrun's environment: this process's rank (0 writes the files)
  nlohmann::json distributed;  // null for one process, else {"world_size", "rank_seeds"}
};

// Trains `model` in place. UsageError for a bad config, an empty training set or a resume
// whose key differs; InputError for a corrupt checkpoint.
FitResult fit_m2t(M2TModel& model, const std::vector<M2TSample>& train,
                  const std::vector<M2TSample>& val, const M2TTrainConfig& config,
                  const FitOptions& options = {});

// Teacher-forced mean cross-entropy (no smoothing) and next-word accuracy, eval mode.
struct EvalLoss {
  double loss = 0, accuracy = 0;
  std::int64_t tokens = 0;
};
EvalLoss evaluate_loss(const M2TModel& model, const std::vector<M2TSample>& samples,
                       std::int64_t batch = 64);

// The token-dropping augmentation (exposed for tests); `rng` is advanced.
std::vector<int> drop_tokens(const std::vector<int>& codes, double p, int codebook_size,
                             std::mt19937_64& rng);

}  // namespace oad2d::language
