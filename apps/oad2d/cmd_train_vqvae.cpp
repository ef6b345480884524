// oad2d train-vqvae --data DIR --out MODEL_DIR [--preset paper|cpu] [--epochs N] [--batch B]
//                   [--codebook K] [--window W] [--lr LR] [--seed S] [--resume]
//                   [... model / loss / schedule flags, see --help]
//
// Trains the VQ-VAE motion tokenizer on a HumanML3D-layout folder (real HumanML3D or
// `oad2d synth-motion`) and writes MODEL_DIR/{model.pt, meta.json, train_log.json}
// (layout: src/tokens/vqvae.hpp). The preset gives every default ("paper": K = 1024, width 512,
// 300 epochs, GAN from epoch 100; "cpu": the shipped small model); explicit flags override it.
// Checkpoints go to MODEL_DIR/checkpoint.pt (atomic); after a kill, the same command with
// --resume continues from the last one and ends with the same weights as an uninterrupted run.
// Output (stdout): JSON {out, resumed, already_done, parameters, metrics, seconds}.
// Exit codes: 0 ok, 2 bad flags / config mismatch on --resume, 3 bad data or corrupt
// checkpoint, 1 I/O failure.
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/train/vqvae_train.hpp"

namespace {

namespace tk = oad2d::tokens;
using Apply = std::function<void(tk::VqVaeConfig&, tk::VqTrainConfig&)>;

struct TrainVqOptions {
  tk::VqTrainOptions run;
  std::string preset = "paper";
  std::vector<Apply> overrides;  // one per flag given, applied over the preset
};

// Adds `--name VALUE` whose value, when given, is written by `set` over the preset.
template <class T>
void add_override(CLI::App* cmd, TrainVqOptions& o, const std::string& name, const std::string& help,
                  std::function<void(tk::VqVaeConfig&, tk::VqTrainConfig&, const T&)> set) {
  auto value = std::make_shared<T>();
  CLI::Option* opt = cmd->add_option(name, *value, help);
  o.overrides.push_back([opt, value, set](tk::VqVaeConfig& m, tk::VqTrainConfig& t) {
    if (opt->count() > 0) set(m, t, *value);
  });
}

#define OAD2D_MODEL_FLAG(T, flag, field, help) \
  add_override<T>(cmd, *o, flag, help, [](tk::VqVaeConfig& m, tk::VqTrainConfig&, const T& v) { m.field = v; })
#define OAD2D_TRAIN_FLAG(T, flag, field, help) \
  add_override<T>(cmd, *o, flag, help, [](tk::VqVaeConfig&, tk::VqTrainConfig& t, const T& v) { t.field = v; })

void run_train_vqvae(TrainVqOptions& o) {
  tk::apply_preset(o.preset, o.run.model, o.run.train);
  for (const auto& apply : o.overrides) apply(o.run.model, o.run.train);
  o.run.command_line = oad2d::cli::typed_command_line();
  o.run.progress = true;
  const tk::VqTrainResult r = tk::train_vqvae(o.run);
  const nlohmann::json out = {{"out", o.run.out_dir},
                              {"resumed", r.resumed},
                              {"already_done", r.already_done},
                              {"parameters", r.meta.value("parameters", 0)},
                              {"metrics", r.meta.value("metrics", nlohmann::json::object())},
                              {"seconds", r.seconds}};
  std::cout << out.dump(2) << std::endl;
}

void add_train_vqvae(CLI::App& app) {
  auto o = std::make_shared<TrainVqOptions>();
  auto* cmd = app.add_subcommand("train-vqvae", "Train the VQ-VAE motion tokenizer (resumable)");
  cmd->add_option("--data", o->run.data_dir, "HumanML3D-layout folder (real or synth-motion)")->required();
  cmd->add_option("--out", o->run.out_dir, "Model folder to write (model.pt, meta.json, train_log.json)")->required();
  cmd->add_option("--preset", o->preset, "Defaults: 'paper' (K=1024, width 512, 300 epochs, GAN at 100) or 'cpu'")
      ->capture_default_str();
  cmd->add_flag("--resume", o->run.resume, "Continue from MODEL_DIR/checkpoint.pt when present (same config)");
  cmd->add_flag("--keep-checkpoint", o->run.keep_checkpoint, "Keep checkpoint.pt after the last epoch");
  cmd->add_option("--checkpoint-steps", o->run.checkpoint_every_steps, "Also checkpoint every N steps (0 = off)")
      ->capture_default_str();
  cmd->add_option("--checkpoint-seconds", o->run.checkpoint_every_seconds,
                  "Also checkpoint when this many seconds passed since the last one (0 = off)")
      ->capture_default_str();
  // Training (defaults from the preset).
  OAD2D_TRAIN_FLAG(std::int64_t, "--epochs", epochs, "Epochs");
  OAD2D_TRAIN_FLAG(std::int64_t, "--batch", batch, "Windows per batch");
  OAD2D_TRAIN_FLAG(std::int64_t, "--window", window, "Training window in frames (paper: 32)");
  OAD2D_TRAIN_FLAG(double, "--lr", lr, "Peak learning rate");
  OAD2D_TRAIN_FLAG(std::uint64_t, "--seed", seed, "Seed (weights, data order, codebook resets)");
  OAD2D_TRAIN_FLAG(std::string, "--optimizer", optimizer, "adam | adamw");
  OAD2D_TRAIN_FLAG(double, "--weight-decay", weight_decay, "Weight decay");
  OAD2D_TRAIN_FLAG(std::int64_t, "--warmup", warmup_steps, "Linear LR warm-up steps");
  OAD2D_TRAIN_FLAG(std::vector<double>, "--lr-decay-at", lr_decay_at, "Fractions of the epochs where lr *= gamma");
  OAD2D_TRAIN_FLAG(double, "--lr-gamma", lr_gamma, "LR decay factor");
  OAD2D_TRAIN_FLAG(double, "--grad-clip", grad_clip, "Max gradient L2 norm (0 = off)");
  OAD2D_TRAIN_FLAG(std::string, "--recon-loss", recon_loss, "l1 | smooth_l1");
  OAD2D_TRAIN_FLAG(double, "--beta", commitment_beta, "Commitment weight beta");
  OAD2D_TRAIN_FLAG(double, "--codebook-weight", codebook_weight, "Codebook-loss weight (plain quantiser)");
  OAD2D_TRAIN_FLAG(double, "--ric-weight", ric_weight, "Extra reconstruction weight on ric_data (joint positions)");
  OAD2D_TRAIN_FLAG(double, "--root-weight", root_weight, "Extra reconstruction weight on the root columns 0-3 (drift)");
  OAD2D_TRAIN_FLAG(std::int64_t, "--gan-start-epoch", gan_start_epoch, "Epoch where the adversarial loss starts (<0 = never)");
  OAD2D_TRAIN_FLAG(double, "--gan-weight", gan_weight, "Adversarial loss weight");
  OAD2D_TRAIN_FLAG(std::string, "--gan-loss", gan_loss, "hinge | lsgan");
  OAD2D_TRAIN_FLAG(int, "--disc-width", disc_width, "Discriminator channels");
  OAD2D_TRAIN_FLAG(double, "--disc-lr", disc_lr, "Discriminator learning rate");
  OAD2D_TRAIN_FLAG(std::string, "--train-split", train_split, "Split to train on");
  OAD2D_TRAIN_FLAG(std::string, "--eval-split", eval_split, "Split evaluated after every epoch");
  OAD2D_TRAIN_FLAG(std::int64_t, "--max-clips", max_clips, "Use only the first N training clips (0 = all)");
  OAD2D_TRAIN_FLAG(std::int64_t, "--eval-clips", eval_clips, "Evaluate at most N clips per epoch (0 = all)");
  // Model.
  OAD2D_MODEL_FLAG(int, "--codebook", codebook_size, "Codebook size K (paper: 1024)");
  OAD2D_MODEL_FLAG(int, "--width", width, "Channel width");
  OAD2D_MODEL_FLAG(int, "--code-dim", code_dim, "Code vector size d");
  OAD2D_MODEL_FLAG(int, "--down-t", down_t, "Down-sampling blocks (frames per token = 2^down_t)");
  OAD2D_MODEL_FLAG(int, "--depth", depth, "Residual blocks per stage");
  OAD2D_MODEL_FLAG(int, "--dilation-growth", dilation_growth, "Dilation growth rate");
  OAD2D_MODEL_FLAG(std::string, "--quantizer", quantizer, "ema | plain");
  OAD2D_MODEL_FLAG(double, "--ema-decay", ema_decay, "EMA decay of the codebook");
  OAD2D_MODEL_FLAG(bool, "--reset-dead-codes", reset_dead_codes, "Reset unused codes (true/false)");
  OAD2D_MODEL_FLAG(double, "--dead-code-threshold", dead_code_threshold, "EMA count below which a code is dead");
  cmd->callback([o] { run_train_vqvae(*o); });
}

#undef OAD2D_MODEL_FLAG
#undef OAD2D_TRAIN_FLAG

}  // namespace

OAD2D_REGISTER_COMMAND(train_vqvae, add_train_vqvae)
