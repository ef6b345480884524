// oad2d synth-motion --out DIR [--clips N] [--seed S] [--classes a,b,...] (workers: the global --threads)
//                    [--max-frames F] [--chain-prob P] [--knee-falls S] [--ntu-export] [--raw-joints]
//                    [--occlusion] [--occlusion-rate R]
//
// Writes a procedural motion corpus in the HumanML3D layout (new_joints, new_joint_vecs,
// texts, train/val/test/all.txt, Mean.npy, Std.npy) plus labels.jsonl and meta.json, and
// optionally raw world joints, occlusion-augmented joints and NTU .skeleton files. Layout and
// determinism: src/synth/corpus.hpp; the motions and captions: docs/synthetic-corpus.md.
// Output (stdout): a JSON summary {clips, frames, abnormal, chained, per_class, splits,
// seconds}. Exit codes: 0 ok, 2 bad flags (unknown class, --clips < 1, ...), 1 I/O failure.
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/synth/corpus.hpp"

namespace {

struct SynthOptions {
  oad2d::synth::CorpusOptions corpus;
  std::string classes;
};

std::vector<oad2d::synth::ActionId> parse_classes(const std::string& list) {
  std::vector<oad2d::synth::ActionId> out;
  std::stringstream in(list);
  for (std::string name; std::getline(in, name, ',');) {
    if (name.empty()) continue;
    const auto a = oad2d::synth::find_action(name);
    if (!a) {
      std::string known;
      for (const auto& c : oad2d::synth::action_catalogue()) known += std::string(known.empty() ? "" : ", ") + c.name;
      throw oad2d::UsageError("synth-motion: unknown class '" + name + "' (known: " + known + ")");
    }
    out.push_back(*a);
  }
  return out;
}

void run_synth(SynthOptions o) {
  namespace sy = oad2d::synth;
  o.corpus.generator.classes = parse_classes(o.classes);
  o.corpus.progress = true;
  o.corpus.threads = oad2d::nn::policy_threads();  // the global --threads / OAD2D_THREADS / idle cores
  const sy::CorpusSummary s = sy::write_corpus(o.corpus);
  nlohmann::json per_class = nlohmann::json::object();
  for (const auto& a : sy::action_catalogue())
    if (s.per_class[static_cast<int>(a.id)] > 0) per_class[a.name] = s.per_class[static_cast<int>(a.id)];
  const nlohmann::json j = {{"out", o.corpus.out},     {"clips", s.clips},
                            {"frames", s.frames},      {"abnormal", s.abnormal},
                            {"chained", s.chained},    {"per_class", per_class},
                            {"splits", s.splits},      {"seconds", s.seconds}};
  std::cout << j.dump(2) << std::endl;
  spdlog::info("synth-motion: {} clips ({} frames) in {:.1f} s → {}", s.clips, s.frames, s.seconds,
               o.corpus.out);
}

void add_synth_motion(CLI::App& app) {
  auto opts = std::make_shared<SynthOptions>();
  auto& c = opts->corpus;
  auto* cmd = app.add_subcommand(
      "synth-motion", "Procedural motion corpus (daily actions + NTU medical conditions) in HumanML3D layout");
  cmd->add_option("--out", c.out, "Output folder")->required();
  cmd->add_option("--clips", c.clips, "Number of clips")->capture_default_str();
  cmd->add_option("--seed", c.seed, "Corpus seed (clip i depends only on seed and i)")->capture_default_str();
  cmd->add_option("--classes", opts->classes,
                  "Comma-separated classes to draw the clips' main actions from (default: all 28)");
  cmd->add_option("--max-frames", c.generator.max_frames, "Longest clip in frames at 20 fps")
      ->capture_default_str();
  cmd->add_option("--chain-prob", c.generator.chain_probability,
                  "Probability that a clip chains actions (walk → fall, sit → drink, ...)")
      ->capture_default_str();
  cmd->add_option("--knee-falls", c.generator.knee_fall_share,
                  "Share of falls that are onto the knees and hands (0 = the default models' corpus)")
      ->capture_default_str();
  cmd->add_flag("--ntu-export", c.ntu_export,
                "Also write NTU RGB+D .skeleton files (Kinect-25, camera space, 30 fps)");
  cmd->add_flag("--raw-joints", c.raw_joints,
                "Also write raw_joints/<id>.npy: world positions before the HumanML3D processing");
  cmd->add_flag("--occlusion", c.occlusion,
                "Also write occluded/<id>.npz (dropped / frozen / noisy joint spans) and occlude "
                "the NTU export");
  cmd->add_option("--occlusion-rate", c.occlusion_options.rate, "Occlusion spans per second")
      ->capture_default_str();
  cmd->callback([opts] { run_synth(*opts); });
}

}  // namespace

OAD2D_REGISTER_COMMAND(synth_motion, add_synth_motion)
