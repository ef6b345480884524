// oad2d analyze VIDEO --out DIR [--model lite|full|heavy] [--backend text|visual|llm] ...
//
// The main job: frames → flow → people + landmarks → motion → trajectory → descriptions →
// verdict per person, with DIR/result.json, DIR/motion_<id>.npz and DIR/report.html
// (src/pipeline/analyze.hpp, docs/analyze.md). A video with nobody in it is not an error: the
// result says so (exit 0). An unreadable input exits 3 naming it.
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

#include "analyze_flags.hpp"
#include "commands.hpp"
#include "oad2d/core/logging.hpp"
#include "oad2d/pipeline/analyze.hpp"

namespace {

struct AnalyzeCommandArgs {
  std::string input, out;
  long long max_frames = -1;
  bool no_report = false;
  oad2d::cli::AnalyzeArgs pipeline;
};

void run_analyze_command(const AnalyzeCommandArgs& a, const std::string& command_line) {
  oad2d::pipeline::AnalyzeOptions o = oad2d::cli::analyze_options(a.pipeline);
  o.pose.input = a.input;
  o.out_dir = a.out;
  o.pose.max_frames = a.max_frames;
  o.report = !a.no_report;
  o.pose.progress = oad2d::progress_enabled();
  o.command_line = command_line;
  const oad2d::pipeline::AnalyzeSummary s = oad2d::pipeline::run_analyze(o);
  const oad2d::pipeline::AnalyzeResult& r = s.result;
  spdlog::info("analyze: {} frames in {:.1f} s ({:.1f} frames/s), {} people, {} judged → {}/result.json",
               r.video.frames, r.timing.seconds, r.timing.fps, r.people.size(), r.judged(), a.out);
  // The verdict on stdout: what a user running this in a terminal wants to read.
  const oad2d::detect::Verdict& v = r.verdict.verdict;
  std::string headline = v.label.empty() ? "unknown" : v.label;
  if (!v.condition.empty()) headline += " (" + v.condition + ")";
  std::printf("%s: %s\n%s\n", a.input.c_str(), headline.c_str(), v.explanation.c_str());
  if (o.report) std::printf("report: %s/report.html\n", a.out.c_str());
}

void add_analyze(CLI::App& app) {
  auto a = std::make_shared<AnalyzeCommandArgs>();
  auto* cmd = app.add_subcommand("analyze",
                                 "The main job: video → people → 3-D motion → descriptions → verdict, with an HTML report");
  cmd->add_option("video", a->input, "Video file (mp4, avi, mkv, ...) or folder of images")->required();
  cmd->add_option("--out", a->out, "Output folder (result.json, motion_<id>.npz, report.html)")->required();
  oad2d::cli::add_analyze_flags(cmd, a->pipeline);
  cmd->add_option("--max-frames", a->max_frames, "Stop after N frames (-1: all)")->capture_default_str();
  cmd->add_flag("--no-report", a->no_report, "Do not write report.html");
  cmd->callback([a] { run_analyze_command(*a, oad2d::cli::typed_command_line()); });
}

}  // namespace

OAD2D_REGISTER_COMMAND(analyze, add_analyze)
