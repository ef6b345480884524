// oad2d train-m2t --data DIR --vqvae MODEL_DIR --out MODEL_DIR [--preset paper|cpu]
//                 [--epochs N] [--batch B] [--lr LR] [--seed S] [--layers ...] [--resume]
//                 [--word-vectors GLOVE.txt [--freeze-word-vectors]] [... see --help]
//
// Trains the motion-to-text transformer on a HumanML3D-layout folder (real HumanML3D or
// `oad2d synth-motion`): the captions' motion spans are tokenised with the VQ-VAE in --vqvae
// (cached in MODEL_DIR/motion_tokens.json), the vocabulary is built from the training captions'
// lemmatised tokens, and MODEL_DIR gets model.pt, meta.json (with BLEU/ROUGE-L/CIDEr on the
// val and test splits), vocab.json and train_log.json (layout: src/train/m2t_tasks.hpp).
// The preset gives every default ("paper": TM2T, 4+4 layers, d_model 512; "cpu": the shipped
// small model); explicit flags override it. Checkpoints go to MODEL_DIR/checkpoint.pt
// (atomic); after a kill, the same command with --resume continues from the last one and ends
// with the same weights as an uninterrupted run (same thread count).
// Output (stdout): JSON {out, resumed, already_done, parameters, metrics, seconds}; --resume on
// a finished folder with the same request does nothing (already_done).
// Exit codes: 0 ok, 2 bad flags / config mismatch on --resume, 3 bad data, word vectors or
// corrupt checkpoint, 1 I/O failure.
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "oad2d/train/m2t_tasks.hpp"
#include "oad2d/nn/runtime.hpp"

namespace {

namespace lang = oad2d::language;
using Apply = std::function<void(lang::M2TConfig&, lang::M2TTrainConfig&)>;

struct TrainM2TOptions {
  lang::M2TTrainTask task;
  std::string preset = "paper";
  std::vector<Apply> overrides;  // one per flag given, applied over the preset
};

template <class T>
void add_override(CLI::App* cmd, TrainM2TOptions& o, const std::string& name, const std::string& help,
                  std::function<void(lang::M2TConfig&, lang::M2TTrainConfig&, const T&)> set) {
  auto value = std::make_shared<T>();
  CLI::Option* opt = cmd->add_option(name, *value, help);
  o.overrides.push_back([opt, value, set](lang::M2TConfig& m, lang::M2TTrainConfig& t) {
    if (opt->count() > 0) set(m, t, *value);
  });
}

#define OAD2D_MODEL_FLAG(T, flag, field, help) \
  add_override<T>(cmd, *o, flag, help, [](lang::M2TConfig& m, lang::M2TTrainConfig&, const T& v) { m.field = v; })
#define OAD2D_TRAIN_FLAG(T, flag, field, help) \
  add_override<T>(cmd, *o, flag, help, [](lang::M2TConfig&, lang::M2TTrainConfig& t, const T& v) { t.field = v; })

void run_train_m2t(TrainM2TOptions& o) {
  lang::apply_m2t_preset(o.preset, o.task.model, o.task.train);
  for (const auto& apply : o.overrides) apply(o.task.model, o.task.train);
  o.task.command_line = oad2d::cli::typed_command_line();
  const auto r = lang::train_m2t(o.task);
  const nlohmann::json out = {{"out", o.task.out_dir},
                              {"resumed", r.resumed},
                              {"already_done", r.already_done},
                              {"parameters", r.meta.value("parameters", 0)},
                              {"metrics", r.meta.value("metrics", nlohmann::json::object())},
                              {"seconds", r.seconds}};
  std::cout << out.dump(2) << std::endl;
}

void add_train_m2t(CLI::App& app) {
  auto o = std::make_shared<TrainM2TOptions>();
  auto& t = o->task;
  auto* cmd = app.add_subcommand("train-m2t", "Train the motion-to-text transformer on VQ-VAE tokens (resumable)");
  cmd->add_option("--data", t.data_dir, "HumanML3D-layout folder (real or synth-motion)")->required();
  cmd->add_option("--vqvae", t.vqvae_dir, "VQ-VAE model folder (oad2d train-vqvae)")->required();
  cmd->add_option("--out", t.out_dir, "Model folder to write (model.pt, meta.json, vocab.json, train_log.json)")
      ->required();
  cmd->add_option("--preset", o->preset, "Defaults: 'paper' (TM2T: 4+4 layers, d_model 512) or 'cpu'")
      ->capture_default_str();
  cmd->add_flag("--resume", t.resume, "Continue from MODEL_DIR/checkpoint.pt when present (same config)");
  cmd->add_flag("--keep-checkpoint", t.keep_checkpoint, "Keep checkpoint.pt after the last epoch");
  cmd->add_option("--checkpoint-steps", t.checkpoint_every_steps, "Also checkpoint every N steps (0 = off)")
      ->capture_default_str();
  cmd->add_option("--checkpoint-seconds", t.checkpoint_every_seconds,
                  "Also checkpoint when this many seconds passed since the last one (0 = off)")
      ->capture_default_str();
  cmd->add_option("--train-split", t.train_split, "Split to train on")->capture_default_str();
  cmd->add_option("--val-split", t.val_split, "Validation split (skipped when its file is absent)")
      ->capture_default_str();
  cmd->add_option("--test-split", t.test_split, "Split scored into meta.json (skipped when absent)")
      ->capture_default_str();
  cmd->add_option("--min-frames", t.min_frames, "Drop caption spans shorter than this many frames")
      ->capture_default_str();
  cmd->add_option("--min-freq", t.vocab.min_freq, "Words seen fewer times in training captions become <unk>")
      ->capture_default_str();
  cmd->add_option("--max-vocab", t.vocab.max_size, "At most this many vocabulary entries (0 = no limit)")
      ->capture_default_str();
  cmd->add_option("--token-cache", t.token_cache, "Token cache file (default MODEL_DIR/motion_tokens.json)");
  cmd->add_option("--word-vectors", t.word_vectors, "GloVe-format text file to initialise the word embedding");
  cmd->add_flag("--freeze-word-vectors", t.freeze_word_vectors, "Keep the pretrained word embedding fixed");
  cmd->add_option("--eval-beam", t.eval.beam, "Beam width for the val/test metrics")->capture_default_str();
  cmd->add_option("--eval-length-penalty", t.eval.length_penalty, "GNMT length penalty alpha for the metrics")
      ->capture_default_str();
  cmd->add_option("--debug-kill-after-step", t.kill_after_step, "Testing: SIGKILL itself after this step")
      ->group("");  // hidden
  // Training (defaults from the preset).
  OAD2D_TRAIN_FLAG(std::int64_t, "--epochs", epochs, "Epochs");
  OAD2D_TRAIN_FLAG(std::int64_t, "--batch", batch, "Captions per batch");
  OAD2D_TRAIN_FLAG(double, "--lr", lr, "Peak learning rate (AdamW)");
  OAD2D_TRAIN_FLAG(std::string, "--lr-schedule", lr_schedule, "cosine | constant (after warm-up)");
  OAD2D_TRAIN_FLAG(double, "--min-lr-ratio", min_lr_ratio, "Final lr of the cosine schedule, as a fraction of --lr");
  OAD2D_TRAIN_FLAG(std::int64_t, "--warmup", warmup_steps, "Linear LR warm-up steps");
  OAD2D_TRAIN_FLAG(double, "--weight-decay", weight_decay, "AdamW weight decay");
  OAD2D_TRAIN_FLAG(double, "--label-smoothing", label_smoothing, "Label smoothing epsilon (0 = plain Eq. 8)");
  OAD2D_TRAIN_FLAG(double, "--token-drop", token_drop, "Probability to drop/replace each motion token");
  OAD2D_TRAIN_FLAG(double, "--grad-clip", grad_clip, "Max gradient L2 norm (0 = off)");
  OAD2D_TRAIN_FLAG(std::uint64_t, "--seed", seed, "Seed (weights, data order, dropout, token dropping)");
  // Model.
  OAD2D_MODEL_FLAG(int, "--d-model", d_model, "Transformer width");
  OAD2D_MODEL_FLAG(int, "--heads", heads, "Attention heads");
  OAD2D_MODEL_FLAG(int, "--encoder-layers", encoder_layers, "Encoder layers");
  OAD2D_MODEL_FLAG(int, "--decoder-layers", decoder_layers, "Decoder layers");
  OAD2D_MODEL_FLAG(int, "--ffn", ffn, "Feed-forward width");
  OAD2D_MODEL_FLAG(double, "--dropout", dropout, "Dropout");
  OAD2D_MODEL_FLAG(int, "--max-motion-len", max_motion_len, "Encoder positions (motion tokens + 2)");
  OAD2D_MODEL_FLAG(int, "--max-text-len", max_text_len, "Decoder positions (words + 1)");
  OAD2D_MODEL_FLAG(int, "--word-dim", word_dim, "Word embedding width (0 = d_model; set by --word-vectors)");
  OAD2D_MODEL_FLAG(bool, "--norm-first", norm_first, "Pre-LN (true) or post-LN (false) blocks");
  cmd->callback([o] { run_train_m2t(*o); });
}

#undef OAD2D_MODEL_FLAG
#undef OAD2D_TRAIN_FLAG

}  // namespace

OAD2D_REGISTER_COMMAND(train_m2t, add_train_m2t)
