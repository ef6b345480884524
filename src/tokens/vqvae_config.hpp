#pragma once
// Configuration of the VQ-VAE motion tokenizer (paper §"Interpretable Motion Expressor",
// Eq. 7; where the paper is silent we follow T2M-GPT's VQ-VAE — docs/models.md lists which
// choice came from where). Torch-free; JSON round-trips exactly (meta.json, checkpoints).
//
// Network (all 1-D over time, channels = feature dims):
//   encoder  Conv1d(input_dim→width, k3) ReLU
//            down_t × [Conv1d(width→width, k=2·stride, stride, pad=stride/2),
//                      depth residual blocks, dilations growth^(depth-1) … growth^0]
//            Conv1d(width→code_dim, k3)
//   residual x + Conv1d(k1)(ReLU(Conv1d(k3, dilation d)(ReLU(x))))
//   quantiser nearest of codebook_size codes (squared L2), straight-through gradient;
//            "ema": codebook = EMA of assigned encoder outputs (decay ema_decay), codes whose
//            EMA count < dead_code_threshold are reset to random encoder outputs of the batch;
//            "plain": codebook is a learned parameter with the ‖sg[z]−e‖² codebook loss
//            (dead-code reset optional there too)
//   decoder  Conv1d(code_dim→width, k3) ReLU
//            down_t × [depth residual blocks, nearest up-sampling ×stride, Conv1d(k3)]
//            Conv1d(width→width, k3) ReLU Conv1d(width→input_dim, k3)
// One token covers stride^down_t frames (4 by default).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace oad2d::tokens {

struct VqVaeConfig {
  int input_dim = 263;
  int width = 512;           // T2M-GPT
  int code_dim = 512;        // d, the code vector size (T2M-GPT)
  int codebook_size = 1024;  // K (paper)
  int down_t = 2;            // down-sampling blocks (T2M-GPT)
  int stride_t = 2;
  int depth = 3;             // residual blocks per stage (T2M-GPT)
  int dilation_growth = 3;   // (T2M-GPT)
  std::string quantizer = "ema";  // "ema" | "plain"
  double ema_decay = 0.99;        // (T2M-GPT)
  bool reset_dead_codes = true;
  double dead_code_threshold = 1.0;  // EMA usage count below which a code is dead (T2M-GPT)

  int frames_per_token() const;  // stride_t ^ down_t
  void validate() const;         // UsageError naming the bad field
};

struct VqTrainConfig {
  std::int64_t epochs = 300;     // paper
  std::int64_t batch = 256;      // T2M-GPT (the paper leaves it to memory)
  std::int64_t window = 32;      // paper: 32-frame windows
  double lr = 1e-3;              // paper
  std::string optimizer = "adamw";  // "adam" | "adamw" (T2M-GPT: AdamW, betas 0.9/0.99)
  double beta1 = 0.9, beta2 = 0.99;
  double weight_decay = 0.0;
  std::int64_t warmup_steps = 1000;  // linear warm-up (T2M-GPT)
  // lr ×= lr_gamma from each of these fractions of the epochs on (T2M-GPT: at 2/3, × 0.05)
  std::vector<double> lr_decay_at = {2.0 / 3.0};
  double lr_gamma = 0.05;
  double grad_clip = 1.0;        // max global L2 norm, 0 = off
  std::string recon_loss = "l1";  // "l1" (paper Eq. 7) | "smooth_l1" (T2M-GPT)
  double commitment_beta = 0.02;  // β (T2M-GPT's value; the paper gives none)
  double codebook_weight = 1.0;   // weight of ‖sg[z]−e‖² with the "plain" quantiser
  double ric_weight = 0.5;        // extra reconstruction term on ric_data (T2M-GPT's "vel" loss)
  double root_weight = 0.0;       // extra term on the root columns [0, 4) (ours: less drift)
  std::int64_t gan_start_epoch = 100;  // paper: GAN from epoch 100 of 300; < 0 = never
  double gan_weight = 0.1;
  std::string gan_loss = "hinge";  // "hinge" | "lsgan"
  int disc_width = 128;
  double disc_lr = 1e-4;
  std::uint64_t seed = 1234;
  std::string train_split = "train";
  std::string eval_split = "val";
  std::int64_t max_clips = 0;     // 0 = all clips of the split
  std::int64_t eval_clips = 0;    // 0 = all clips of the eval split each epoch

  void validate() const;  // UsageError naming the bad field
};

// Presets: "paper" (the values above: K = 1024, width 512, 300 epochs, GAN at 100) and "cpu"
// (the shipped default model, small enough for a 2-core CPU). UsageError for other names.
void apply_preset(const std::string& name, VqVaeConfig& model, VqTrainConfig& train);

nlohmann::json to_json(const VqVaeConfig& c);
nlohmann::json to_json(const VqTrainConfig& c);
// Missing keys keep their defaults; wrong types → InputError naming `where`.
VqVaeConfig vqvae_config_from_json(const nlohmann::json& j, const std::string& where);
VqTrainConfig vq_train_config_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace oad2d::tokens
