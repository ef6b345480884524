#pragma once
// How one clip of a real-video benchmark is scored from its `analyze` result.json, and how the
// clips add up to a table (docs/benchmark.md). Torch-free, no video: the inputs are JSON.
//
// Per clip:
//   flagged        the scene's verdict is abnormal (a fall clip counts as found whatever the
//                  condition; `as_fall` says whether the condition was falling_down)
//   judged         somebody was judged (a clip where nobody was is "not judged": it counts
//                  as a miss for a positive and as not-normal for an ordinary clip, because a
//                  deployed camera that says nothing has not said "normal")
//   latency_s      for a positive with event times: the end of the first abnormal window (of
//                  any person) that overlaps the event, minus the event's start — the earliest
//                  a window that saw the event could have raised it
//   span_offset_s  for a found positive with event times: max(|start − event start|,
//                  |end − event end|) of the flagged span, where the flagged span is the
//                  event span (e.g. the pelvis drop of a fall) of the person the scene's
//                  verdict names, when it has one, and the verdict's windows' span otherwise
//   false_alarms   for an ordinary clip: the abnormal windows of all people merged into
//                  disjoint spans (overlapping or touching windows are one alarm)
// Per group (every clip, each split, each tag value within each split): sensitivity = found /
// positives, specificity = judged normal / ordinary, precision, F1, latency and span offsets
// (median, max, fraction within 1.5 s), false alarms per hour of ordinary footage, clips not
// judged and clips that failed. A rate whose denominator is 0 is null in JSON, "—" in Markdown.
// A failed clip counts as a miss for a positive and as not normal for an ordinary clip.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/eval/video_manifest.hpp"

namespace oad2d::eval {

enum class ClipStatus { Judged, NotJudged, Failed };
const char* clip_status_name(ClipStatus s);

struct ClipOutcome {
  VideoClip clip;
  ClipStatus status = ClipStatus::Failed;
  std::string reason;              // why not judged / why it failed; the verdict's message otherwise
  std::string verdict_label;       // "normal", "abnormal", "unknown"
  std::string verdict_condition;   // "" when none
  bool flagged = false, as_fall = false;
  std::optional<double> latency_s, span_offset_s;
  std::optional<double> flagged_start_s, flagged_end_s;
  int false_alarms = 0;
  double duration_s = 0;           // video seconds analysed
  int people = 0, people_judged = 0;
  double seconds = 0;              // wall time of the analysis (0 when resumed)
  bool resumed = false;

  // Unlabelled clips are neither right nor wrong; correct() is false for them.
  bool correct() const {
    return clip.positive() ? flagged : clip.ordinary() && status == ClipStatus::Judged && !flagged;
  }
};

// Scores a clip from result.json (pipeline/result_json.hpp's format).
ClipOutcome score_clip(const VideoClip& clip, const nlohmann::json& result);
// A clip whose analysis failed (reason: the error it gave).
ClipOutcome failed_clip(const VideoClip& clip, const std::string& reason);

struct GroupScores {
  std::string group;            // "all", "split=test", "split=test camera=2", ...
  int clips = 0, positives = 0, ordinary = 0;
  int found = 0, found_as_fall = 0, ordinary_normal = 0, false_positive_clips = 0;
  int not_judged = 0, failed = 0;
  double sensitivity = 0, specificity = 0, precision = 0, f1 = 0;
  int latency_n = 0, span_n = 0, span_within = 0;
  double latency_median_s = 0, latency_max_s = 0, span_median_s = 0, span_max_s = 0;
  double ordinary_hours = 0, false_alarms_per_hour = 0;
  int false_alarms = 0;
  int unlabelled = 0;           // clips analysed and listed, left out of every score

  int flagged() const { return found + false_positive_clips; }  // clips judged abnormal
};

inline constexpr double kSpanToleranceS = 1.5;   // issue #14's target for a flagged span

GroupScores score_group(const std::string& group, const std::vector<const ClipOutcome*>& clips);
// "all", then each split, then each (split, tag = value) for the manifest's other tags.
std::vector<GroupScores> score_table(const std::vector<ClipOutcome>& outcomes,
                                     const std::vector<std::string>& tag_columns);

// The paper's tables on video (issue #20), as eval-detect gives them on skeletons:
//   Table 2  condition recognition over the positive clips (NTU-MC: every condition; MC-Half:
//            the `mc_half` conditions): accuracy and macro F1 of the scene verdict's condition,
//            a fall clip being falling_down. Unlike eval-detect's forced choice among the
//            conditions, a clip judged normal (or not judged) is predicted "normal": a camera
//            that raised nothing named nothing.
//   Table 4  normal vs abnormal over the ordinary and MC-Half clips: per-class precision,
//            recall, F1, support (eval/classification.hpp, sklearn's definitions); a clip not
//            judged is predicted normal (no alarm).
// Failed clips (no verdict) are left out of both, and counted. Empty ("{}") when the clips
// have no positive.
nlohmann::ordered_json paper_tables(const std::vector<ClipOutcome>& outcomes, const std::vector<std::string>& mc_half);
std::string paper_tables_markdown(const nlohmann::ordered_json& tables);

nlohmann::ordered_json outcome_json(const ClipOutcome& o);
nlohmann::ordered_json group_json(const GroupScores& g);
// The table in Markdown: one line per group, then the clips that were wrong, not judged or
// failed, then the manifest's problems.
std::string benchmark_markdown(const std::vector<GroupScores>& groups, const std::vector<ClipOutcome>& outcomes,
                               const std::vector<ManifestProblem>& problems, const std::string& title);

}  // namespace oad2d::eval
