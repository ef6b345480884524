// The JSON of verdicts (verdict_json.hpp).
#include "oad2d/detect/verdict_json.hpp"

#include <cmath>

#include "oad2d/motion/humanml3d_features.hpp"

namespace oad2d::detect {
namespace {

nlohmann::ordered_json str_or_null(const std::string& s) {
  return s.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s);
}

}  // namespace

double round_time(double v) { return std::isfinite(v) ? std::round(v * 1000.0) / 1000.0 : v; }

double round_probability(double p) { return std::isfinite(p) ? std::round(p * 10000.0) / 10000.0 : p; }

nlohmann::ordered_json probability_json(double p) {
  return std::isfinite(p) ? nlohmann::ordered_json(round_probability(p)) : nlohmann::ordered_json(nullptr);
}

std::string label_or_unknown(const std::string& label) { return label.empty() ? "unknown" : label; }

void put_verdict_fields(nlohmann::ordered_json& j, const Verdict& v) {
  j["label"] = label_or_unknown(v.label);
  j["condition"] = str_or_null(v.condition);
  j["confidence"] = probability_json(v.confidence);
  j["p_abnormal"] = probability_json(v.p_abnormal);
  j["activity"] = str_or_null(v.activity);
}

nlohmann::ordered_json window_json(const WindowVerdict& w) {
  nlohmann::ordered_json j;
  j["start_s"] = round_time(w.start_s);
  j["end_s"] = round_time(w.end_s);
  j["description"] = w.description;
  if (!w.excluded_words.empty()) j["excluded_words"] = w.excluded_words;
  put_verdict_fields(j, w.verdict);
  j["explanation"] = w.verdict.explanation;
  if (!w.verdict.evidence.empty()) j["evidence"] = w.verdict.evidence;
  if (!w.verdict.overruled_condition.empty()) j["overruled_condition"] = w.verdict.overruled_condition;
  if (w.verdict.raised_by_motion) j["raised_by_motion"] = true;
  j["backend"] = str_or_null(w.backend);
  if (!w.error.empty()) j["error"] = w.error;
  j["tokens"] = w.tokens;
  return j;
}

nlohmann::ordered_json windows_json(const std::vector<WindowVerdict>& windows) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& w : windows) a.push_back(window_json(w));
  return a;
}

nlohmann::ordered_json verdict_json(const ClipVerdict& v) {
  nlohmann::ordered_json j;
  put_verdict_fields(j, v.verdict);
  j["explanation"] = v.verdict.explanation;
  j["backend"] = str_or_null(v.backend);
  j["backend_requested"] = v.backend_requested;
  j["error"] = str_or_null(v.error);
  j["duration_s"] = round_time(v.duration_s);
  j["rows"] = v.rows;
  j["fps"] = motion::kMotionFps;
  j["abnormal_spans"] = nlohmann::ordered_json::array();
  for (const auto& s : v.abnormal_spans)
    j["abnormal_spans"].push_back({{"start_s", round_time(s.start_s)}, {"end_s", round_time(s.end_s)}, {"condition", s.condition}});
  j["windows"] = windows_json(v.windows);
  j["kinematic_check"] = v.kinematic_check;
  j["models"] = v.models;
  return j;
}

nlohmann::ordered_json person_verdict_json(const PersonVerdict& p) {
  nlohmann::ordered_json j;
  put_verdict_fields(j, p.verdict);
  if (p.judged && p.verdict.label == "abnormal") {
    j["start_s"] = round_time(p.start_s);
    j["end_s"] = round_time(p.end_s);
  }
  if (p.event) {
    j["event_start_s"] = round_time(p.event->start_s);
    j["event_end_s"] = round_time(p.event->end_s);
  }
  j["explanation"] = p.verdict.explanation;
  if (p.judged) j["backend"] = p.backend;
  return j;
}

}  // namespace oad2d::detect
