// oad2d train-detector --data CORPUS [--text-out DIR] [--visual-out DIR]
//                      [--descriptions generated|reference|mixed] [--m2t DIR] [--vqvae DIR]
//                      [--window S] [--stride S] [--epochs N] [--seed S]
//
// Trains the embedded detectors on a synthetic corpus (`oad2d synth-motion`): the text
// classifier (TF-IDF + logistic regression over the M2T model's descriptions of each window)
// and the visual baseline (temporal CNN over the window's features). Layout of the model
// folders and of the training data: src/train/detector_train.hpp. Defaults: models/detector-text and
// models/detector-visual when neither --text-out nor --visual-out is given.
// Output (stdout): JSON {"text": {...val metrics...}, "visual": {...}}.
// Exit codes: 0 ok, 2 bad flags, 3 bad corpus or model files, 1 I/O failure.
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "oad2d/train/detector_train.hpp"
#include "oad2d/nn/runtime.hpp"

namespace {

struct TrainDetectorOptions {
  oad2d::detect::TrainDetectorTask task;
};

void run(TrainDetectorOptions& o) {
  auto& t = o.task;
  if (t.text_out.empty() && t.visual_out.empty()) {
    t.text_out = "models/detector-text";
    t.visual_out = "models/detector-visual";
  }
  t.command_line = oad2d::cli::typed_command_line();
  t.progress = true;  // drawn only on a TTY or with --progress
  const auto r = oad2d::detect::train_detector(t);
  nlohmann::json out = nlohmann::json::object();
  for (const char* k : {"text", "visual"})
    if (r.contains(k))
      out[k] = {{"threshold", r[k]["threshold"]}, {"metrics", r[k]["metrics"]}, {"seconds", r[k]["seconds"]}};
  std::cout << out.dump(2) << "\n";
}

void add(CLI::App& app) {
  auto o = std::make_shared<TrainDetectorOptions>();
  auto& t = o->task;
  auto* cmd = app.add_subcommand("train-detector", "Train the embedded abnormal-behaviour classifiers (text, visual)");
  cmd->add_option("--data", t.data_dir, "Synthetic corpus folder (oad2d synth-motion)")->required();
  cmd->add_option("--text-out", t.text_out, "Text classifier model folder");
  cmd->add_option("--visual-out", t.visual_out, "Visual classifier model folder");
  cmd->add_option("--descriptions", t.descriptions, "Text training data: generated | reference | mixed")
      ->capture_default_str();
  cmd->add_option("--m2t", t.m2t_dir, "M2T model folder (default models/m2t)");
  cmd->add_option("--vqvae", t.vqvae_dir, "VQ-VAE model folder (default models/vqvae)");
  cmd->add_option("--window", t.window_s, "Window length, seconds")->capture_default_str();
  cmd->add_option("--stride", t.stride_s, "Window step, seconds")->capture_default_str();
  cmd->add_option("--min-window", t.min_window_s, "Shortest window, seconds")->capture_default_str();
  cmd->add_option("--epochs", t.visual.epochs, "Visual classifier epochs")->capture_default_str();
  cmd->add_option("--width", t.visual.width, "Visual classifier channels")->capture_default_str();
  cmd->add_option("--pose-jitter", t.visual.pose_jitter, "Visual augmentation: posture offset (x std)")->capture_default_str();
  cmd->add_option("--noise", t.visual.noise, "Visual augmentation: noise (x std)")->capture_default_str();
  cmd->add_option("--visual-dropout", t.visual.dropout, "Visual classifier dropout")->capture_default_str();
  cmd->add_option("--text-epochs", t.text.epochs, "Text classifier gradient steps")->capture_default_str();
  cmd->add_option("--l2", t.text.l2, "Text classifier L2 penalty")->capture_default_str();
  cmd->add_option("--seed", t.seed, "Seed (few-shot pool; the visual classifier's seed too)")->capture_default_str();
  cmd->add_option("--idle-clips", t.idle_clips, "Synthesised 'stand' clips added to training (0 = none)")->capture_default_str();
  cmd->add_option("--max-clips", t.max_clips, "Use at most N clips per split (0 = all)")->capture_default_str();
  cmd->add_flag("--resume", t.resume, "Continue the visual classifier from VISUAL_OUT/checkpoint.pt (same flags)");
  cmd->add_flag("--keep-checkpoint", t.keep_checkpoint, "Keep VISUAL_OUT/checkpoint.pt after the last epoch");
  cmd->add_option("--debug-kill-after-step", t.kill_after_step, "Testing: SIGKILL itself after this visual step");
  cmd->callback([o] {
    o->task.visual.seed = o->task.seed;
    run(*o);
  });
}

}  // namespace

OAD2D_REGISTER_COMMAND(train_detector, add)
