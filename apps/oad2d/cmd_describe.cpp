// oad2d describe --in MOTION --out D.json [--window SECONDS] [--stride SECONDS]
//                [--model M2T_DIR] [--vqvae VQVAE_DIR] [--beam K] [--length-penalty A] [--no-direction-guard]
//
// Motion → time-stamped descriptions (DESIGN.md §5). MOTION is any file
// datasets/load_motion.hpp reads (.npy joints (T,22,3) or features (T,263), NTU .skeleton,
// .bvh); it becomes HumanML3D features, is cut into windows of --window seconds every
// --stride seconds, each window is tokenised by the VQ-VAE and described by the M2T model.
// Output (D.json, atomic): {"input", "kind", "fps", "rows", "duration_s", "window_s",
// "stride_s", "windows": [{"start_s", "end_s", "text", "words", "tokens", "log_prob"}],
// "model": {...}, "seed"} (src/train/m2t_tasks.hpp). Default models: models/m2t and
// models/vqvae (or $OAD2D_MODEL_DIR/m2t, /vqvae).
// Exit codes: 2 bad flags, 3 unreadable motion or model files, 1 I/O failure.
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "oad2d/core/atomic_file.hpp"
#include "oad2d/train/m2t_tasks.hpp"

namespace {

struct DescribeOptions {
  oad2d::language::DescribeTask task;
  std::string out;
};

void run_describe(const DescribeOptions& o) {
  const auto j = oad2d::language::describe_motion(o.task);
  oad2d::write_file_atomic(o.out, j.dump(2) + "\n");
  spdlog::info("describe: {} windows → {}", j["windows"].size(), o.out);
}

void add_describe(CLI::App& app) {
  auto o = std::make_shared<DescribeOptions>();
  auto& t = o->task;
  auto* cmd = app.add_subcommand("describe", "Motion → time-stamped text descriptions (VQ-VAE + M2T)");
  cmd->add_option("--in", t.in, "Motion: .npy joints (T,22,3) or features (T,263), NTU .skeleton, .bvh")
      ->required();
  cmd->add_option("--out", o->out, "Output JSON")->required();
  cmd->add_option("--window", t.window, "Window length in seconds (<= 0: the whole motion)")->capture_default_str();
  cmd->add_option("--stride", t.stride, "Window step in seconds (<= 0: the window length)")->capture_default_str();
  cmd->add_option("--model", t.m2t_dir, "M2T model folder (default models/m2t)");
  cmd->add_option("--vqvae", t.vqvae_dir, "VQ-VAE model folder (default models/vqvae)");
  cmd->add_option("--beam", t.beam, "Beam width (1 = greedy)")->capture_default_str();
  cmd->add_option("--length-penalty", t.length_penalty, "GNMT length penalty alpha (0 = none)")
      ->capture_default_str();
  cmd->add_flag_callback("--no-direction-guard", [&t] { t.direction_guard = false; },
                         "Let a window whose body only goes down be described as rising (to measure the guard)");
  cmd->callback([o] { run_describe(*o); });
}

}  // namespace

OAD2D_REGISTER_COMMAND(describe, add_describe)
