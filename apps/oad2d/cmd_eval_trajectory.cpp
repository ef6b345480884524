// oad2d eval-trajectory --data DIR [--model MODEL_DIR] [--split test] [--max-clips N] [--seed S]
//                       [--bbox-noise PX] [--bbox-scale-noise F] [--pose-noise M] [--out FILE]
//                       [--cue-smoothing S] [--cue-weight-lateral|-depth|-height W]
//
// Held-out trajectory error of a trajectory model (default models/trajectory) on a
// HumanML3D-layout folder, without and with image cues simulated by a virtual camera
// (trajectory.hpp evaluate_trajectory). JSON on stdout (and atomically to --out); with
// --update-meta KEY also stored as metrics.KEY in the model's meta.json.
// Exit codes: 0 ok, 2 bad flags, 3 missing/corrupt model or data.
#include <fstream>
#include <iostream>
#include <sstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "oad2d/core/atomic_file.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/train/trajectory_train.hpp"
#include "oad2d/trajectory/trajectory.hpp"

namespace {

namespace tr = oad2d::trajectory;

struct Opts {
  std::string data, model = "models/trajectory", out, update_meta;
  tr::TrajectoryEvalOptions eval;
};

void add_eval_trajectory(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand("eval-trajectory", "Trajectory error of the CVAE with / without image cues");
  cmd->add_option("--data", o->data, "HumanML3D-layout folder (new_joints/ + split files)")->required();
  cmd->add_option("--model", o->model, "Trajectory model folder")->capture_default_str();
  cmd->add_option("--split", o->eval.split, "Split file to evaluate")->capture_default_str();
  cmd->add_option("--max-clips", o->eval.max_clips, "At most N clips (0 = all)")->capture_default_str();
  cmd->add_option("--seed", o->eval.seed, "Seed of the virtual cameras and noise")->capture_default_str();
  cmd->add_option("--bbox-noise", o->eval.bbox_noise_px, "Box centre noise sigma, px")->capture_default_str();
  cmd->add_option("--bbox-scale-noise", o->eval.bbox_scale_noise, "Relative box height noise sigma")->capture_default_str();
  cmd->add_option("--pose-noise", o->eval.pose_noise_m, "Input joint noise sigma, m")->capture_default_str();
  cmd->add_option("--cue-smoothing", o->eval.predict.cue_smoothing_s, "Fusion: residual smoothing sigma, s")
      ->capture_default_str();
  cmd->add_option("--cue-weight-lateral", o->eval.predict.cue_weight_lateral, "Fusion: lateral weight")->capture_default_str();
  cmd->add_option("--cue-weight-depth", o->eval.predict.cue_weight_depth, "Fusion: depth weight")->capture_default_str();
  cmd->add_option("--cue-weight-height", o->eval.predict.cue_weight_height, "Fusion: vertical weight")->capture_default_str();
  cmd->add_option("--out", o->out, "Also write the JSON here");
  cmd->add_option("--update-meta", o->update_meta,
                  "Store the result as metrics.KEY in MODEL_DIR/meta.json (weights untouched)");
  cmd->callback([o] {
    const tr::TrajectoryModel model = tr::TrajectoryModel::load(o->model);
    nlohmann::json j = tr::evaluate_trajectory(model, o->data, o->eval);
    j["model"] = o->model;
    const std::string text = j.dump(2);
    if (!o->out.empty()) oad2d::write_file_atomic(o->out, text + "\n");
    if (!o->update_meta.empty()) {
      nlohmann::json meta = model.meta();
      j.erase("model");
      j["command_line"] = oad2d::cli::typed_command_line();
      meta["metrics"][o->update_meta] = j;
      oad2d::write_file_atomic(o->model + "/meta.json", meta.dump(2) + "\n");
    }
    std::cout << text << std::endl;
  });
}

}  // namespace

OAD2D_REGISTER_COMMAND(eval_trajectory, add_eval_trajectory)
