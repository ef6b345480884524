// result.json (result_json.hpp).
#include "oad2d/pipeline/result_json.hpp"

#include <cmath>
#include <set>

#include "oad2d/core/version.hpp"
#include "oad2d/detect/verdict_json.hpp"

namespace oad2d::pipeline {
namespace {

using detect::probability_json;
using detect::round_time;

// Rounded to 1/per_unit (100: hundredths), as a reader wants to see it.
double round_to(double v, double per_unit) { return std::round(v * per_unit) / per_unit; }

nlohmann::ordered_json segment_json(const SegmentResult& s) {
  nlohmann::ordered_json j;
  j["start_s"] = round_time(s.start_s);
  j["end_s"] = round_time(s.end_s);
  j["frames_20fps"] = s.frames;
  j["bridged_frames"] = s.bridged_frames;
  if (s.upside_down_frames > 0) j["upside_down_frames"] = s.upside_down_frames;
  if (!s.trajectory.empty()) j["trajectory"] = s.trajectory;
  j["status"] = s.status;
  if (s.detector_answered) {
    j["label"] = detect::label_or_unknown(s.label);
    j["backend"] = s.backend;
  }
  if (!s.error.empty()) j["error"] = s.error;
  return j;
}

nlohmann::ordered_json options_json(const AnalyzeOptions& o) {
  const auto& pose = o.pose;
  nlohmann::ordered_json j = {
      {"model", pose.model == vision::PoseModelComplexity::Lite   ? "lite"
                : pose.model == vision::PoseModelComplexity::Full ? "full"
                                                                   : "heavy"},
      {"flow", pose.flow_enabled},
      {"detector_backend", o.detector.backend},
      {"fallback", o.detector.fallback},
      {"window_s", o.detector.window_s},
      {"stride_s", o.detector.stride_s},
      {"kinematic_check", o.detector.kinematic_check},
      {"image_cues", o.back_end.placement.image_cues},
      {"close_after_s", o.close_after_s},
      {"max_frames", pose.max_frames}};
  if (!o.command_line.empty()) j["command_line"] = o.command_line;
  return j;
}

nlohmann::ordered_json models_json(const AnalyzeResult& r) {
  nlohmann::ordered_json models = nlohmann::ordered_json::object();
  for (const auto& [name, what] : r.models()) models[name] = what;
  return models;
}

nlohmann::ordered_json scene_verdict_json(const AnalyzeResult& r) {
  const detect::SceneVerdict& s = r.verdict;
  nlohmann::ordered_json v;
  v["label"] = detect::label_or_unknown(s.verdict.label);
  v["condition"] = s.verdict.condition.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s.verdict.condition);
  v["confidence"] = probability_json(s.verdict.confidence);
  v["person_id"] = s.person ? nlohmann::ordered_json(r.people[*s.person].id) : nlohmann::ordered_json(nullptr);
  if (s.person) {
    const detect::PersonVerdict& p = r.people[*s.person].verdict;
    if (p.verdict.label == "abnormal") {
      v["start_s"] = round_time(p.start_s);
      v["end_s"] = round_time(p.end_s);
    }
  }
  v["explanation"] = s.verdict.explanation;
  return v;
}

}  // namespace

nlohmann::ordered_json person_json(const PersonResult& p) {
  nlohmann::ordered_json j;
  j["id"] = p.id;
  j["first_s"] = round_time(p.first_s);
  j["last_s"] = round_time(p.last_s);
  j["frames_seen"] = p.frames_seen;
  j["observed_fraction"] = detect::round_probability(p.observed_fraction);
  j["inferred_joint_fraction"] = detect::round_probability(p.inferred_joint_fraction);
  if (p.quality)
    j["quality"] = {{"median_extent_px", round_time(p.quality->median_extent_px)},
                    {"major_joint_visibility", detect::round_probability(p.quality->visibility)},
                    {"pose_inconsistency", detect::round_probability(p.quality->pose_inconsistency)}};
  if (p.camera)
    j["camera"] = {{"pitch_deg", round_time(p.camera->pitch_deg)},
                   {"roll_deg", round_time(p.camera->roll_deg)},
                   {"up_method", p.camera->method}};
  j["segments"] = nlohmann::ordered_json::array();
  for (const auto& s : p.segments) j["segments"].push_back(segment_json(s));
  j["windows"] = detect::windows_json(p.verdict.windows);
  if (!p.dropped.empty()) {
    nlohmann::ordered_json d = nlohmann::ordered_json::array();
    for (const auto& [a, b] : p.dropped) d.push_back({round_time(a), round_time(b)});
    j["dropped_spans"] = d;
  }
  j["status"] = p.judged() ? "judged" : "not_judged";
  if (!p.message().empty()) j["message"] = p.message();
  j["verdict"] = detect::person_verdict_json(p.verdict);
  if (!p.motion_file.empty()) j["motion_file"] = p.motion_file;
  return j;
}

nlohmann::ordered_json result_json(const AnalyzeResult& r, const AnalyzeOptions& options) {
  nlohmann::ordered_json result;
  result["format"] = "oad2d-analyze";
  result["version"] = 1;
  result["oad2d_version"] = OAD2D_VERSION;
  result["video"] = {{"path", r.video.path},       {"width", r.video.width},
                     {"height", r.video.height},   {"fps", r.video.fps},
                     {"frames", r.video.frames},   {"duration_s", round_time(r.video.duration_s)},
                     {"truncated", r.video.truncated}};
  result["person_found"] = !r.people.empty();
  result["message"] = r.message;
  result["verdict"] = scene_verdict_json(r);
  result["people"] = nlohmann::ordered_json::array();
  for (const auto& p : r.people) result["people"].push_back(person_json(p));
  result["backends"] = {{"requested", options.detector.backend},
                        {"fallback", options.detector.fallback.empty() ? nlohmann::ordered_json(nullptr)
                                                                       : nlohmann::ordered_json(options.detector.fallback)},
                        {"answered", r.answered_backend()}};
  result["models"] = models_json(r);
  const AnalyzeTiming& t = r.timing;
  result["timing"] = {{"seconds", round_to(t.seconds, 100)},
                      {"fps", round_to(t.fps, 10)},
                      {"front_end_seconds", round_to(t.front_end_seconds, 100)},
                      {"model_seconds", round_to(t.model_seconds, 100)},
                      {"flow_seconds", round_to(t.flow_seconds, 100)},
                      {"threads", t.threads}};
  result["options"] = options_json(options);
  return result;
}

}  // namespace oad2d::pipeline
