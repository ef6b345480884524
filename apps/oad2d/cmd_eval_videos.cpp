// oad2d eval-videos --manifest M.tsv --out DIR [--clips DIR] [--jobs N] [--split S,...]
//                   [--reports] [--rescore] [--clip-timeout S] [-- analyze options ...]
//
// The real-video benchmark (src/eval/video_benchmark.hpp, docs/benchmark.md): `oad2d analyze`
// on every clip of a manifest, side by side in `--jobs` child processes, resumable; per-clip
// rows and the table per split and tag value in DIR/results.json and DIR/results.md, the
// table also on stdout. Everything after `--` goes to analyze unchanged, e.g.
// `-- --backend visual --model lite`.
// Exit codes: 0 ok (bad rows and failed clips are reported in the results, not fatal),
// 2 bad flags (also an analyze option analyze rejects), 3 unreadable manifest, 1 I/O failure.
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "oad2d/core/logging.hpp"
#include "oad2d/detect/classes.hpp"
#include "oad2d/eval/video_benchmark.hpp"
#include "oad2d/nn/distributed.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/train/store_clip_queue.hpp"

namespace {

struct EvalVideosArgs {
  oad2d::eval::VideoBenchmarkOptions options;
  int threads_per_job = 0;
  std::vector<std::string> analyze_args;
  std::string splits;
};

void run(EvalVideosArgs& a) {
  auto& o = a.options;
  o.analyze_args = a.analyze_args;
  std::stringstream ss(a.splits);
  for (std::string s; std::getline(ss, s, ',');)
    if (!s.empty()) o.only_splits.push_back(s);
  // The cores are shared among the clips that run side by side.
  o.threads_per_job = a.threads_per_job > 0 ? a.threads_per_job : std::max(1, oad2d::nn::policy_threads() / std::max(1, o.jobs));
  o.progress = oad2d::progress_enabled();
  o.mc_half = oad2d::detect::mc_half_names();
  // Under torchrun's environment (scripts/launch.sh) the ranks share the clips; rank 0 writes
  // the table (docs/distributed.md).
  std::unique_ptr<oad2d::train::StoreClipQueue> queue;
  if (oad2d::nn::dist_env_from().distributed()) {
    const nlohmann::json key = {{"manifest", oad2d::eval::sha256_file(o.manifest)}, {"clips", o.clips_dir},
                                {"analyze", o.analyze_args}, {"splits", o.only_splits}, {"rescore", o.rescore},
                                {"reports", o.reports}};
    queue = std::make_unique<oad2d::train::StoreClipQueue>(oad2d::nn::join_run("eval-videos", key));
    o.queue = queue.get();
  }
  const auto r = oad2d::eval::run_video_benchmark(o);
  if (queue && queue->rank() != 0) {
    std::cout << "rank " << queue->rank() << ": " << r.outcomes.size() << " clips (" << r.analysed << " analysed, "
              << r.resumed << " resumed); rank 0 writes the table\n";
    return;
  }
  std::cout << oad2d::eval::benchmark_markdown(r.groups, {}, {}, "eval-videos: " + o.manifest)
            << oad2d::eval::paper_tables_markdown(r.json["paper_tables"]);
  std::cout << "\n" << r.outcomes.size() << " clips (" << r.analysed << " analysed, " << r.resumed << " resumed), "
            << r.manifest.problems.size() << " manifest rows left out → " << o.out_dir << "/"
            << oad2d::eval::results_stem(o) << ".{json,md}\n";
}

void add(CLI::App& app) {
  auto a = std::make_shared<EvalVideosArgs>();
  auto& o = a->options;
  auto* cmd = app.add_subcommand("eval-videos",
                                 "Real-video benchmark: analyze every clip of a manifest, table per split and tag");
  cmd->add_option("--manifest", o.manifest, "TSV manifest (path, label, event_start_s, event_end_s, tags...)")->required();
  cmd->add_option("--out", o.out_dir, "Output folder (clips/<id>/result.json, results.json, results.md)")->required();
  cmd->add_option("--clips", o.clips_dir, "Folder the manifest's paths are relative to (default: the manifest's)");
  cmd->add_option("--jobs", o.jobs, "Clips analysed side by side")->capture_default_str();
  cmd->add_option("--threads-per-clip", a->threads_per_job, "--threads of each analyze (default: the threads / jobs)");
  cmd->add_option("--split", a->splits, "Only the clips of these splits, comma-separated (default every clip)");
  cmd->add_flag("--reports", o.reports, "Keep each clip's report.html");
  cmd->add_flag("--rescore", o.rescore, "Analyse nothing: score the results already in --out again");
  cmd->add_option("--clip-timeout", o.clip_timeout_s, "Seconds after which one clip's analyze is stopped (0: none)")
      ->capture_default_str();
  cmd->add_option("analyze-options", a->analyze_args, "After --: options for every analyze, e.g. -- --backend visual");
  cmd->callback([a] { run(*a); });
}

}  // namespace

OAD2D_REGISTER_COMMAND(eval_videos, add)
