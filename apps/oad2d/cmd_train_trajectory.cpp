// oad2d train-trajectory --data DIR --out MODEL_DIR [--epochs N] [--batch B] [--window W]
//                        [--lr LR] [--kl-weight K] [--seed S] [--max-clips N]
//                        [--resume] [--keep-checkpoint] [--checkpoint-seconds S]
//
// Trains the GLAMR-style trajectory CVAE (src/trajectory/trajectory.hpp) on a HumanML3D-layout
// folder (new_joints/*.npy + train/val/test.txt: `oad2d synth-motion` or real HumanML3D) and
// writes MODEL_DIR/{model.pt, meta.json, train_log.json}; meta.json carries the held-out metrics
// with and without simulated image cues. Checkpoints go to MODEL_DIR/checkpoint.pt (atomic);
// the same command with --resume continues after an interruption.
// Output (stdout): JSON {out, resumed, already_done, parameters, metrics, seconds}.
// Exit codes: 0 ok, 2 bad flags / config mismatch on --resume, 3 bad data or corrupt
// checkpoint, 1 I/O failure.
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/train/trajectory_train.hpp"
#include "oad2d/trajectory/trajectory.hpp"

namespace {

namespace tr = oad2d::trajectory;

struct Opts {
  tr::TrajectoryTrainOptions run;
};

void add_train_trajectory(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand("train-trajectory", "Train the global trajectory CVAE (resumable)");
  auto& r = o->run;
  cmd->add_option("--data", r.data_dir, "HumanML3D-layout folder (new_joints/ + split files)")->required();
  cmd->add_option("--out", r.out_dir, "Model folder to write (model.pt, meta.json, train_log.json)")->required();
  cmd->add_option("--epochs", r.epochs, "Epochs")->capture_default_str();
  cmd->add_option("--batch", r.batch, "Windows per batch")->capture_default_str();
  cmd->add_option("--window", r.window, "Training window in frames")->capture_default_str();
  cmd->add_option("--lr", r.lr, "Adam learning rate (x0.3 after 70% of the steps)")->capture_default_str();
  cmd->add_option("--kl-weight", r.kl_weight, "KL weight")->capture_default_str();
  cmd->add_option("--w-translation", r.w_translation, "Weight of the step (dx, dz) loss")->capture_default_str();
  cmd->add_option("--w-height", r.w_height, "Weight of the root height loss")->capture_default_str();
  cmd->add_option("--w-orientation", r.w_orientation, "Weight of the 6D orientation loss")->capture_default_str();
  cmd->add_option("--w-heading", r.w_heading, "Weight of the delta-heading loss")->capture_default_str();
  cmd->add_option("--w-global", r.w_global, "Weight of the integrated-position loss (m)")->capture_default_str();
  cmd->add_option("--pose-noise", r.pose_noise_m, "Input joint noise sigma in metres")->capture_default_str();
  cmd->add_option("--seed", r.seed, "Seed (weights, data order, noise)")->capture_default_str();
  cmd->add_option("--max-clips", r.max_clips, "Use only the first N training clips (0 = all)")->capture_default_str();
  cmd->add_option("--hidden", r.model.context_hidden, "Context BiGRU hidden size per direction")->capture_default_str();
  cmd->add_option("--latent", r.model.latent, "Latent size")->capture_default_str();
  cmd->add_flag("--resume", r.resume, "Continue from MODEL_DIR/checkpoint.pt when present (same config)");
  cmd->add_flag("--keep-checkpoint", r.keep_checkpoint, "Keep checkpoint.pt after the last epoch");
  cmd->add_option("--checkpoint-seconds", r.checkpoint_every_seconds, "Checkpoint at least this often (0 = epoch ends)")
      ->capture_default_str();
  cmd->callback([o] {
    o->run.command_line = oad2d::cli::typed_command_line();
    const tr::TrajectoryTrainResult res = tr::train_trajectory(o->run);
    const nlohmann::json out = {{"out", o->run.out_dir},
                                {"resumed", res.resumed},
                                {"already_done", res.already_done},
                                {"parameters", res.meta.value("parameters", 0)},
                                {"metrics", res.meta.value("metrics", nlohmann::json::object())},
                                {"seconds", res.seconds}};
    std::cout << out.dump(2) << std::endl;
  });
}

}  // namespace

OAD2D_REGISTER_COMMAND(train_trajectory, add_train_trajectory)
