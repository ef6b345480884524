#pragma once
// Internal to src/tokens, its trainer (src/train/vqvae_*.cpp) and its tests: the VQ-VAE as
// LibTorch modules. Includes torch — never include it from a public header (*_torch.hpp
// headers are not installed). Architecture and hyper-parameters: vqvae_config.hpp.
//
// Tensor layouts: motion (B, T, D) normalised features; the convolutions run on (B, C, T);
// codes (B, L) int64 with L = T / frames_per_token.
#include <torch/torch.h>

#include <functional>
#include <optional>
#include <utility>

#include "oad2d/tokens/vqvae_config.hpp"

namespace oad2d::tokens::detail {

// ---- quantiser maths as free functions (unit-tested on hand cases) ---------------------------

// Index of the nearest codebook row (squared L2) for each row of x: x (N,d), codebook (K,d)
// → (N,) int64. Ties go to the lowest index.
torch::Tensor nearest_code(const torch::Tensor& x, const torch::Tensor& codebook);

// exp(entropy) of the code histogram `counts` (K,), 0 when empty.
double perplexity_of_counts(const torch::Tensor& counts);

// One EMA step with dead-code reset (T2M-GPT's QuantizeEMAReset), in place:
//   code_sum   ← decay·code_sum   + (1−decay)·Σ_{i: idx_i = k} x_i
//   code_count ← decay·code_count + (1−decay)·|{i: idx_i = k}|
//   codebook_k ← code_sum_k / code_count_k        if code_count_k ≥ threshold (or !reset)
//              ← random_rows_k                    otherwise (dead code)
// x (N,d), idx (N,), random_rows (K,d). Returns the batch's code histogram (K,).
torch::Tensor ema_update(torch::Tensor& codebook, torch::Tensor& code_sum, torch::Tensor& code_count,
                         const torch::Tensor& x, const torch::Tensor& idx, double decay, bool reset,
                         double threshold, const torch::Tensor& random_rows);
// The two halves of ema_update: the batch's per-code sums Σ x_i (K,d) and counts (K,) ...
std::pair<torch::Tensor, torch::Tensor> code_statistics(const torch::Tensor& x, const torch::Tensor& idx, std::int64_t k);
// ... and the update from them (what data-parallel ranks do after summing the statistics).
void ema_apply(torch::Tensor& codebook, torch::Tensor& code_sum, torch::Tensor& code_count,
               const torch::Tensor& batch_sum, const torch::Tensor& batch_count, double decay, bool reset,
               double threshold, const torch::Tensor& random_rows);

// K rows drawn from x (N,d) for initialisation / reset: x repeated up to ≥ K rows with
// N(0, (0.01/√d)²) noise when N < K (T2M-GPT's _tile), then a random permutation's first K.
// Uses the torch default generator.
torch::Tensor random_rows(const torch::Tensor& x, std::int64_t k);

// Data-parallel training (nn/data_parallel_torch.hpp): this rank holds rows
// [first_row, first_row + N) of a global batch of global_rows rows; `sum` adds a tensor over
// the ranks in place. With it the quantiser's own updates (initialisation, resets, EMA) see the
// whole batch on every rank, as one process would, and the codebooks stay identical.
struct QuantizerRanks {
  std::function<void(torch::Tensor&)> sum;
  std::int64_t first_row = 0, global_rows = 0;
};

// random_rows() of the global batch, drawn identically on every rank from the same generator:
// each rank contributes the chosen rows it holds (zeros elsewhere), then `ranks.sum`. The
// same rows and noise as random_rows(whole batch, k) in one process. `extra` (K, m) is summed
// in the same collective (the EMA statistics), so one step costs one exchange.
// `generator`: torch's default one unless given (tests give each rank its own).
torch::Tensor random_rows_of_ranks(const torch::Tensor& x, std::int64_t k, const QuantizerRanks& ranks,
                                   torch::Tensor* extra = nullptr, c10::optional<at::Generator> generator = c10::nullopt);

// ---- modules ------------------------------------------------------------------------------------

struct ResBlockImpl : torch::nn::Module {
  ResBlockImpl(int channels, int dilation);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv1d conv1{nullptr}, conv2{nullptr};
};
TORCH_MODULE(ResBlock);

struct EncoderImpl : torch::nn::Module {
  explicit EncoderImpl(const VqVaeConfig& c);
  torch::Tensor forward(const torch::Tensor& x);  // (B, D, T) → (B, code_dim, T / f)
  torch::nn::Sequential net{nullptr};
};
TORCH_MODULE(Encoder);

struct DecoderImpl : torch::nn::Module {
  explicit DecoderImpl(const VqVaeConfig& c);
  torch::Tensor forward(const torch::Tensor& z);  // (B, code_dim, L) → (B, D, L·f)
  torch::nn::Sequential net{nullptr};
};
TORCH_MODULE(Decoder);

struct QuantizerOutput {
  torch::Tensor quantized;      // (B, d, L) straight-through: forward = codes, grad → encoder
  torch::Tensor indices;        // (B, L) int64
  torch::Tensor commit_loss;    // mean ‖z − sg[e]‖²
  torch::Tensor codebook_loss;  // mean ‖sg[z] − e‖² ("plain"; 0 for "ema")
  double perplexity = 0;        // of this batch's codes
};

struct QuantizerImpl : torch::nn::Module {
  explicit QuantizerImpl(const VqVaeConfig& c);
  // z (B, d, L). In training mode: initialises the codebook from the first batch, updates it
  // (EMA) or resets dead codes ("plain"). In eval mode it only looks codes up.
  QuantizerOutput forward(const torch::Tensor& z);
  torch::Tensor lookup(const torch::Tensor& indices);  // (B, L) → (B, d, L)

  VqVaeConfig cfg;
  torch::Tensor codebook;     // (K, d): buffer ("ema") or parameter ("plain")
  torch::Tensor code_sum;     // (K, d) EMA of assigned sums ("ema")
  torch::Tensor code_count;   // (K,) EMA of assignment counts (both; dead-code detection)
  torch::Tensor initialized;  // () uint8
  std::optional<QuantizerRanks> ranks;  // set, per step, by a data-parallel trainer
};
TORCH_MODULE(Quantizer);

struct VqVaeOutput {
  torch::Tensor recon;  // (B, T, D) normalised
  QuantizerOutput q;
};

struct VqVaeNetImpl : torch::nn::Module {
  explicit VqVaeNetImpl(const VqVaeConfig& c);
  // x (B, T, D) normalised with T a multiple of frames_per_token.
  VqVaeOutput forward(const torch::Tensor& x);
  // (B, T, D) normalised, any T ≥ 1: the last frame is repeated up to a multiple of
  // frames_per_token; → (B, ceil(T / f)) codes. Uses eval-mode quantisation.
  torch::Tensor encode(const torch::Tensor& x);
  torch::Tensor decode(const torch::Tensor& indices);  // (B, L) → (B, L·f, D) normalised

  VqVaeConfig cfg;
  Encoder encoder{nullptr};
  Quantizer quantizer{nullptr};
  Decoder decoder{nullptr};
  torch::Tensor norm_mean, norm_std;  // (D,) buffers "mean", "std": the dataset normalisation the model was trained with
};
TORCH_MODULE(VqVaeNet);

// Small patch discriminator on (B, D, T) windows → (B, 1, T/4) logits.
struct DiscriminatorImpl : torch::nn::Module {
  DiscriminatorImpl(int input_dim, int width);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Sequential net{nullptr};
};
TORCH_MODULE(Discriminator);

// Repeats the last frame of x (B, T, D) up to a multiple of `multiple` frames.
torch::Tensor pad_to_multiple(const torch::Tensor& x, std::int64_t multiple);

// ---- losses and schedule (train/vqvae_losses.cpp; training only) ------------------------------

// Mean absolute error ("l1", paper Eq. 7) or smooth-L1 with β = 1 ("smooth_l1", T2M-GPT).
torch::Tensor recon_loss(const std::string& kind, const torch::Tensor& pred, const torch::Tensor& target);
// The ric_data columns [4, 67) of (B, T, D) features: joint positions relative to the root.
torch::Tensor ric_part(const torch::Tensor& x);
// The root columns [0, 4): rotation velocity, xz velocity, height — integrated into the root
// trajectory by recover_from_ric, so their errors accumulate as drift.
torch::Tensor root_part(const torch::Tensor& x);
// Generator side: hinge −mean(D(fake)); lsgan mean((D(fake) − 1)²).
torch::Tensor generator_adv_loss(const std::string& kind, const torch::Tensor& d_fake);
// Discriminator: hinge mean(relu(1 − D(real))) + mean(relu(1 + D(fake)));
// lsgan mean((D(real) − 1)²) + mean(D(fake)²).
torch::Tensor discriminator_loss(const std::string& kind, const torch::Tensor& d_real, const torch::Tensor& d_fake);
// lr at optimizer step `step` (0-based) of epoch `epoch` (0-based): linear warm-up
// lr·(step+1)/(warmup+1) for step < warmup, times lr_gamma for every decay point
// floor(f·epochs) ≤ epoch.
double scheduled_lr(const VqTrainConfig& t, std::int64_t step, std::int64_t epoch);

// ---- model folder I/O (layout: vqvae.hpp) ---------------------------------------------------------

// Writes DIR/model.pt then DIR/meta.json (meta plus "model_file" {bytes, crc32}); returns the
// meta written.
nlohmann::json save_model_dir(const std::string& dir, VqVaeNet& net, nlohmann::json meta);
// Builds the network from DIR/meta.json's "model" config and loads DIR/model.pt into it
// (checked against the recorded size/CRC); the net is in eval mode.
VqVaeNet load_model_dir(const std::string& dir, nlohmann::json& meta);

// (frames × D) floats → (1, frames, D) tensor (copied).
torch::Tensor clip_tensor(const std::vector<float>& data, std::int64_t frames, std::int64_t dim);

}  // namespace oad2d::tokens::detail
