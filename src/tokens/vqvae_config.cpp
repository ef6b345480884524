// VQ-VAE configuration: validation, presets and JSON (contract: vqvae_config.hpp).
#include "oad2d/tokens/vqvae_config.hpp"

#include <cmath>

#include "oad2d/core/error.hpp"

namespace oad2d::tokens {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw UsageError("vqvae config: " + what);
}

// Reads j[key] into v when present; a wrong JSON type becomes an InputError.
template <class T> void get_opt(const nlohmann::json& j, const char* key, T& v, const std::string& where) {
  if (!j.contains(key)) return;
  try {
    v = j.at(key).get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where, std::string("config field '") + key + "': " + e.what());
  }
}

}  // namespace

int VqVaeConfig::frames_per_token() const {
  int f = 1;
  for (int i = 0; i < down_t; ++i) f *= stride_t;
  return f;
}

void VqVaeConfig::validate() const {
  require(input_dim > 0, "input_dim must be > 0");
  require(width > 0 && code_dim > 0, "width and code_dim must be > 0");
  require(codebook_size >= 2, "codebook_size must be >= 2");
  require(down_t >= 0 && down_t <= 6, "down_t must be in [0, 6]");
  require(stride_t >= 2 && stride_t % 2 == 0, "stride_t must be an even number >= 2");
  require(depth >= 1 && dilation_growth >= 1, "depth and dilation_growth must be >= 1");
  require(quantizer == "ema" || quantizer == "plain", "quantizer must be 'ema' or 'plain'");
  require(ema_decay > 0 && ema_decay < 1, "ema_decay must be in (0, 1)");
  require(dead_code_threshold >= 0, "dead_code_threshold must be >= 0");
}

void VqTrainConfig::validate() const {
  require(epochs >= 1, "epochs must be >= 1");
  require(batch >= 1, "batch must be >= 1");
  require(window >= 1, "window must be >= 1");
  require(lr > 0 && std::isfinite(lr), "lr must be > 0");
  require(optimizer == "adam" || optimizer == "adamw", "optimizer must be 'adam' or 'adamw'");
  require(beta1 >= 0 && beta1 < 1 && beta2 >= 0 && beta2 < 1, "beta1/beta2 must be in [0, 1)");
  require(weight_decay >= 0, "weight_decay must be >= 0");
  require(warmup_steps >= 0, "warmup_steps must be >= 0");
  for (double f : lr_decay_at) require(f > 0 && f < 1, "lr_decay_at entries must be in (0, 1)");
  require(lr_gamma > 0, "lr_gamma must be > 0");
  require(grad_clip >= 0, "grad_clip must be >= 0");
  require(recon_loss == "l1" || recon_loss == "smooth_l1", "recon_loss must be 'l1' or 'smooth_l1'");
  require(commitment_beta >= 0 && codebook_weight >= 0 && ric_weight >= 0 && root_weight >= 0 && gan_weight >= 0,
          "loss weights must be >= 0");
  require(gan_loss == "hinge" || gan_loss == "lsgan", "gan_loss must be 'hinge' or 'lsgan'");
  require(disc_width >= 1 && disc_lr > 0, "disc_width must be >= 1 and disc_lr > 0");
  require(max_clips >= 0 && eval_clips >= 0, "max_clips/eval_clips must be >= 0");
  require(!train_split.empty(), "train_split must not be empty");
}

void apply_preset(const std::string& name, VqVaeConfig& m, VqTrainConfig& t) {
  m = VqVaeConfig{};
  t = VqTrainConfig{};
  if (name == "paper") return;
  if (name == "cpu") {
    // The shipped default (docs/models.md): 1.37 M parameters (5.5 MB), K = 512, trained on
    // the 2000-clip synthetic corpus single-threaded in ~15 minutes on the shared 2-core CPU.
    // Batch 64 with a higher peak lr gives more steps per CPU-minute than T2M-GPT's 256.
    m.width = 128;
    m.code_dim = 128;
    m.codebook_size = 512;
    t.epochs = 50;
    t.batch = 64;
    t.lr = 2e-3;
    t.warmup_steps = 200;
    t.gan_start_epoch = -1;
    return;
  }
  throw UsageError("unknown preset '" + name + "' (known: paper, cpu)");
}

nlohmann::json to_json(const VqVaeConfig& c) {
  return {{"input_dim", c.input_dim},
          {"width", c.width},
          {"code_dim", c.code_dim},
          {"codebook_size", c.codebook_size},
          {"down_t", c.down_t},
          {"stride_t", c.stride_t},
          {"depth", c.depth},
          {"dilation_growth", c.dilation_growth},
          {"quantizer", c.quantizer},
          {"ema_decay", c.ema_decay},
          {"reset_dead_codes", c.reset_dead_codes},
          {"dead_code_threshold", c.dead_code_threshold}};
}

nlohmann::json to_json(const VqTrainConfig& c) {
  return {{"epochs", c.epochs},
          {"batch", c.batch},
          {"window", c.window},
          {"lr", c.lr},
          {"optimizer", c.optimizer},
          {"beta1", c.beta1},
          {"beta2", c.beta2},
          {"weight_decay", c.weight_decay},
          {"warmup_steps", c.warmup_steps},
          {"lr_decay_at", c.lr_decay_at},
          {"lr_gamma", c.lr_gamma},
          {"grad_clip", c.grad_clip},
          {"recon_loss", c.recon_loss},
          {"commitment_beta", c.commitment_beta},
          {"codebook_weight", c.codebook_weight},
          {"ric_weight", c.ric_weight},
          {"root_weight", c.root_weight},
          {"gan_start_epoch", c.gan_start_epoch},
          {"gan_weight", c.gan_weight},
          {"gan_loss", c.gan_loss},
          {"disc_width", c.disc_width},
          {"disc_lr", c.disc_lr},
          {"seed", c.seed},
          {"train_split", c.train_split},
          {"eval_split", c.eval_split},
          {"max_clips", c.max_clips},
          {"eval_clips", c.eval_clips}};
}

VqVaeConfig vqvae_config_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "model config is not a JSON object");
  VqVaeConfig c;
  get_opt(j, "input_dim", c.input_dim, where);
  get_opt(j, "width", c.width, where);
  get_opt(j, "code_dim", c.code_dim, where);
  get_opt(j, "codebook_size", c.codebook_size, where);
  get_opt(j, "down_t", c.down_t, where);
  get_opt(j, "stride_t", c.stride_t, where);
  get_opt(j, "depth", c.depth, where);
  get_opt(j, "dilation_growth", c.dilation_growth, where);
  get_opt(j, "quantizer", c.quantizer, where);
  get_opt(j, "ema_decay", c.ema_decay, where);
  get_opt(j, "reset_dead_codes", c.reset_dead_codes, where);
  get_opt(j, "dead_code_threshold", c.dead_code_threshold, where);
  try {
    c.validate();
  } catch (const UsageError& e) {
    throw InputError(where, e.what());
  }
  return c;
}

VqTrainConfig vq_train_config_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "training config is not a JSON object");
  VqTrainConfig c;
  get_opt(j, "epochs", c.epochs, where);
  get_opt(j, "batch", c.batch, where);
  get_opt(j, "window", c.window, where);
  get_opt(j, "lr", c.lr, where);
  get_opt(j, "optimizer", c.optimizer, where);
  get_opt(j, "beta1", c.beta1, where);
  get_opt(j, "beta2", c.beta2, where);
  get_opt(j, "weight_decay", c.weight_decay, where);
  get_opt(j, "warmup_steps", c.warmup_steps, where);
  get_opt(j, "lr_decay_at", c.lr_decay_at, where);
  get_opt(j, "lr_gamma", c.lr_gamma, where);
  get_opt(j, "grad_clip", c.grad_clip, where);
  get_opt(j, "recon_loss", c.recon_loss, where);
  get_opt(j, "commitment_beta", c.commitment_beta, where);
  get_opt(j, "codebook_weight", c.codebook_weight, where);
  get_opt(j, "ric_weight", c.ric_weight, where);
  get_opt(j, "root_weight", c.root_weight, where);
  get_opt(j, "gan_start_epoch", c.gan_start_epoch, where);
  get_opt(j, "gan_weight", c.gan_weight, where);
  get_opt(j, "gan_loss", c.gan_loss, where);
  get_opt(j, "disc_width", c.disc_width, where);
  get_opt(j, "disc_lr", c.disc_lr, where);
  get_opt(j, "seed", c.seed, where);
  get_opt(j, "train_split", c.train_split, where);
  get_opt(j, "eval_split", c.eval_split, where);
  get_opt(j, "max_clips", c.max_clips, where);
  get_opt(j, "eval_clips", c.eval_clips, where);
  try {
    c.validate();
  } catch (const UsageError& e) {
    throw InputError(where, e.what());
  }
  return c;
}

}  // namespace oad2d::tokens
