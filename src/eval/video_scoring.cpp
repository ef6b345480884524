// Scoring real-video benchmark clips and groups (video_scoring.hpp).
#include "oad2d/eval/video_scoring.hpp"

#include "oad2d/eval/classification.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>

#include <fmt/format.h>

namespace oad2d::eval {
namespace {

using Json = nlohmann::json;

std::optional<double> number(const Json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? std::optional<double>(it->get<double>()) : std::nullopt;
}
double num(const Json& j, const char* key) { return number(j, key).value_or(0); }
std::string str(const Json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

struct Span {
  double start, end;
};

// Every abnormal window of every person, in start order.
std::vector<Span> abnormal_windows(const Json& result) {
  std::vector<Span> spans;
  for (const auto& person : result.value("people", Json::array()))
    for (const auto& w : person.value("windows", Json::array()))
      if (str(w, "label") == "abnormal") spans.push_back({num(w, "start_s"), num(w, "end_s")});
  std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) { return a.start < b.start; });
  return spans;
}

int merged_span_count(const std::vector<Span>& sorted) {
  int count = 0;
  double end = -1e300;
  for (const Span& s : sorted) {
    if (s.start > end) ++count;
    end = std::max(end, s.end);
  }
  return count;
}

// The verdict of the person the scene's verdict names: it holds the event span (e.g. the pelvis
// drop of a fall) that the scene's verdict leaves out. Falls back to the scene's verdict.
Json deciding_person_verdict(const Json& result, const Json& scene) {
  const auto id = scene.find("person_id");
  if (id != scene.end() && id->is_number_integer())
    for (const auto& person : result.value("people", Json::array()))
      if (person.value("id", -1) == id->get<int>() && person.contains("verdict")) return person["verdict"];
  return scene;
}

// What a flagged clip's verdict says happened when: the deciding person's event span, else the
// windows' span; nullopt for a verdict without times.
std::optional<Span> flagged_span(const Json& result) {
  const Json scene = result.value("verdict", Json::object());
  const Json verdict = deciding_person_verdict(result, scene);
  std::optional<double> start = number(verdict, "event_start_s"), end = number(verdict, "event_end_s");
  if (!start || !end) {  // no event span: the windows' span
    start = number(verdict, "start_s") ? number(verdict, "start_s") : number(scene, "start_s");
    end = number(verdict, "end_s") ? number(verdict, "end_s") : number(scene, "end_s");
  }
  if (!start || !end) return std::nullopt;
  return Span{*start, *end};
}

void score_event(const VideoClip& clip, const Json& result, const std::vector<Span>& windows, ClipOutcome& o) {
  const double ev_start = *clip.event_start_s, ev_end = *clip.event_end_s;
  for (const Span& w : windows)  // the earliest-ending window that saw some of the event
    if (w.end >= ev_start && w.start <= ev_end && (!o.latency_s || w.end - ev_start < *o.latency_s))
      o.latency_s = w.end - ev_start;
  if (!o.flagged) return;
  const auto span = flagged_span(result);
  if (!span) return;  // a verdict without times has no span to score
  o.flagged_start_s = span->start;
  o.flagged_end_s = span->end;
  o.span_offset_s = std::max(std::abs(span->start - ev_start), std::abs(span->end - ev_end));
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
double ratio(double a, double b) { return b > 0 ? a / b : 0; }

std::string tag_value(const VideoClip& c, const std::string& tag) {
  for (const auto& [k, v] : c.tags)
    if (k == tag) return v;
  return "";
}

}  // namespace

const char* clip_status_name(ClipStatus s) {
  switch (s) {
    case ClipStatus::Judged: return "judged";
    case ClipStatus::NotJudged: return "not_judged";
    case ClipStatus::Failed: return "failed";
  }
  return "failed";
}

ClipOutcome failed_clip(const VideoClip& clip, const std::string& reason) {
  ClipOutcome o;
  o.clip = clip;
  o.status = ClipStatus::Failed;
  o.reason = reason;
  o.verdict_label = "unknown";
  return o;
}

ClipOutcome score_clip(const VideoClip& clip, const Json& result) {
  ClipOutcome o;
  o.clip = clip;
  const Json verdict = result.value("verdict", Json::object());
  o.verdict_label = str(verdict, "label");
  if (o.verdict_label.empty()) o.verdict_label = "unknown";
  o.verdict_condition = str(verdict, "condition");
  o.duration_s = num(result.value("video", Json::object()), "duration_s");
  for (const auto& p : result.value("people", Json::array())) {
    ++o.people;
    if (str(p, "status") == "judged") ++o.people_judged;
  }
  o.status = o.people_judged > 0 ? ClipStatus::Judged : ClipStatus::NotJudged;
  o.reason = o.status == ClipStatus::Judged ? str(verdict, "explanation") : str(result, "message");
  o.flagged = o.verdict_label == "abnormal";
  o.as_fall = o.flagged && o.verdict_condition == "falling_down";
  const std::vector<Span> windows = abnormal_windows(result);
  if (clip.ordinary()) o.false_alarms = merged_span_count(windows);
  if (clip.positive() && clip.has_event()) score_event(clip, result, windows, o);
  if (!clip.labelled() && o.flagged)
    if (const auto span = flagged_span(result)) o.flagged_start_s = span->start, o.flagged_end_s = span->end;
  return o;
}

GroupScores score_group(const std::string& group, const std::vector<const ClipOutcome*>& clips) {
  GroupScores g;
  g.group = group;
  std::vector<double> latencies, spans;
  for (const ClipOutcome* o : clips) {
    ++g.clips;
    if (o->status == ClipStatus::NotJudged) ++g.not_judged;
    if (o->status == ClipStatus::Failed) ++g.failed;
    if (!o->clip.labelled()) {
      ++g.unlabelled;
    } else if (o->clip.positive()) {
      ++g.positives;
      if (o->flagged) ++g.found;
      if (o->as_fall) ++g.found_as_fall;
      if (o->latency_s && o->flagged) latencies.push_back(*o->latency_s);
      if (o->span_offset_s) {
        spans.push_back(*o->span_offset_s);
        if (*o->span_offset_s <= kSpanToleranceS) ++g.span_within;
      }
    } else {
      ++g.ordinary;
      if (o->correct()) ++g.ordinary_normal;
      if (o->flagged) ++g.false_positive_clips;
      g.false_alarms += o->false_alarms;
      g.ordinary_hours += o->duration_s / 3600.0;
    }
  }
  g.sensitivity = ratio(g.found, g.positives);
  g.specificity = ratio(g.ordinary_normal, g.ordinary);
  g.precision = ratio(g.found, g.found + g.false_positive_clips);
  g.f1 = ratio(2 * g.precision * g.sensitivity, g.precision + g.sensitivity);
  g.latency_n = static_cast<int>(latencies.size());
  g.latency_median_s = median(latencies);
  g.latency_max_s = latencies.empty() ? 0 : *std::max_element(latencies.begin(), latencies.end());
  g.span_n = static_cast<int>(spans.size());
  g.span_median_s = median(spans);
  g.span_max_s = spans.empty() ? 0 : *std::max_element(spans.begin(), spans.end());
  g.false_alarms_per_hour = ratio(g.false_alarms, g.ordinary_hours);
  return g;
}

std::vector<GroupScores> score_table(const std::vector<ClipOutcome>& outcomes, const std::vector<std::string>& tag_columns) {
  std::vector<const ClipOutcome*> all;
  for (const auto& o : outcomes) all.push_back(&o);
  std::vector<GroupScores> table{score_group("all", all)};
  std::map<std::string, std::vector<const ClipOutcome*>> by_split;
  for (const ClipOutcome* o : all) by_split[o->clip.split].push_back(o);
  for (const auto& [split, members] : by_split) {
    const std::string prefix = split.empty() ? std::string() : "split=" + split;
    if (!split.empty()) table.push_back(score_group(prefix, members));
    for (const std::string& tag : tag_columns) {
      if (tag == "split") continue;
      std::map<std::string, std::vector<const ClipOutcome*>> by_value;
      for (const ClipOutcome* o : members) by_value[tag_value(o->clip, tag)].push_back(o);
      if (by_value.size() < 2 && by_value.count("")) continue;
      for (const auto& [value, clips] : by_value)
        table.push_back(score_group((prefix.empty() ? "" : prefix + " ") + tag + "=" + value, clips));
    }
  }
  return table;
}

namespace {

std::string true_class(const ClipOutcome& o) { return o.clip.label == "fall" ? "falling_down" : o.clip.label; }
std::string predicted_class(const ClipOutcome& o) {
  return o.flagged && !o.verdict_condition.empty() ? o.verdict_condition : "normal";
}

nlohmann::ordered_json recognition(const std::vector<const ClipOutcome*>& clips) {
  std::vector<std::string> y_true, y_pred;
  for (const ClipOutcome* o : clips) y_true.push_back(true_class(*o)), y_pred.push_back(predicted_class(*o));
  const auto r = classification_report(y_true, y_pred);
  // Macro F1 over the set's true classes (a "normal" prediction is a miss, not a class of the set).
  double f1 = 0;
  int n = 0;
  for (std::size_t k = 0; k < r.labels.size(); ++k)
    if (std::find(y_true.begin(), y_true.end(), r.labels[k]) != y_true.end()) f1 += r.per_class[k].f1, ++n;
  return {{"clips", clips.size()}, {"classes", n}, {"accuracy", r.accuracy}, {"macro_f1", n ? f1 / n : 0.0}};
}

}  // namespace

nlohmann::ordered_json paper_tables(const std::vector<ClipOutcome>& outcomes, const std::vector<std::string>& mc_half) {
  std::vector<const ClipOutcome*> mc, half, binary;
  int failed = 0;
  for (const auto& o : outcomes) {
    if (o.status == ClipStatus::Failed) {  // no verdict at all: not a prediction of either kind
      ++failed;
      continue;
    }
    if (!o.clip.labelled()) continue;  // nothing to compare its verdict with
    const bool in_half = std::find(mc_half.begin(), mc_half.end(), true_class(o)) != mc_half.end();
    if (o.clip.positive()) mc.push_back(&o);
    if (o.clip.positive() && in_half) half.push_back(&o);
    if (!o.clip.positive() || in_half) binary.push_back(&o);
  }
  nlohmann::ordered_json t = nlohmann::ordered_json::object();
  if (mc.empty()) return t;
  t["failed_clips_left_out"] = failed;
  t["table2"] = {{"ntu_mc", recognition(mc)}};
  if (!half.empty()) t["table2"]["mc_half"] = recognition(half);
  std::vector<std::string> y_true, y_pred;
  for (const ClipOutcome* o : binary) {
    y_true.push_back(o->clip.positive() ? "abnormal" : "normal");
    y_pred.push_back(o->flagged ? "abnormal" : "normal");
  }
  if (!binary.empty()) t["table4"] = report_json(classification_report(y_true, y_pred));
  return t;
}

std::string paper_tables_markdown(const nlohmann::ordered_json& t) {
  if (!t.contains("table2")) return "";
  std::ostringstream md;
  md << "\n## Table 2 on video — condition recognition (a clip judged normal is predicted normal)\n\n"
        "| set | classes | clips | accuracy | macro F1 |\n|---|---|---|---|---|\n";
  for (const char* set : {"ntu_mc", "mc_half"}) {
    if (!t["table2"].contains(set)) continue;
    const auto& r = t["table2"][set];
    md << fmt::format("| {} | {} | {} | {:.3f} | {:.3f} |\n", std::string(set) == "ntu_mc" ? "NTU-MC" : "MC-Half",
                      r["classes"].get<int>(), r["clips"].get<int>(), r["accuracy"].get<double>(),
                      r["macro_f1"].get<double>());
  }
  if (t.contains("table4")) {
    md << "\n## Table 4 on video — normal + MC-Half (a clip not judged is predicted normal)\n\n"
          "| | precision | recall | F1 | support |\n|---|---|---|---|---|\n";
    for (auto it = t["table4"].begin(); it != t["table4"].end(); ++it) {
      if (it.key() == "accuracy") {
        md << fmt::format("| accuracy | | | {:.3f} | |\n", it.value().get<double>());
        continue;
      }
      const auto& c = it.value();
      md << fmt::format("| {} | {:.3f} | {:.3f} | {:.3f} | {} |\n", it.key(), c["precision"].get<double>(),
                        c["recall"].get<double>(), c["f1-score"].get<double>(), c["support"].get<std::int64_t>());
    }
  }
  return md.str();
}

nlohmann::ordered_json outcome_json(const ClipOutcome& o) {
  nlohmann::ordered_json j;
  j["id"] = o.clip.id;
  j["line"] = o.clip.line;
  j["path"] = o.clip.manifest_path;
  j["label"] = o.clip.labelled() ? nlohmann::ordered_json(o.clip.label) : nlohmann::ordered_json(nullptr);
  j["tags"] = nlohmann::ordered_json::object();
  for (const auto& [k, v] : o.clip.tags) j["tags"][k] = v;
  if (o.clip.has_event()) j["event"] = {*o.clip.event_start_s, *o.clip.event_end_s};
  j["status"] = clip_status_name(o.status);
  j["verdict"] = o.verdict_label;
  j["condition"] = o.verdict_condition.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.verdict_condition);
  j["correct"] = o.clip.labelled() ? nlohmann::ordered_json(o.correct()) : nlohmann::ordered_json(nullptr);
  j["people"] = o.people;
  j["people_judged"] = o.people_judged;
  j["duration_s"] = o.duration_s;
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr); };
  j["flagged_span"] = o.flagged_start_s ? nlohmann::ordered_json{*o.flagged_start_s, *o.flagged_end_s} : nlohmann::ordered_json(nullptr);
  j["latency_s"] = opt(o.latency_s);
  j["span_offset_s"] = opt(o.span_offset_s);
  j["false_alarms"] = o.false_alarms;
  j["seconds"] = o.seconds;
  j["resumed"] = o.resumed;
  j["reason"] = o.reason;
  return j;
}

nlohmann::ordered_json group_json(const GroupScores& g) {
  // A rate whose denominator is 0 is undefined: null, not 0.
  auto rate = [](double value, int den) { return den ? nlohmann::ordered_json(value) : nlohmann::ordered_json(nullptr); };
  const int flagged = g.flagged();
  return {{"group", g.group},
          {"clips", g.clips},
          {"positives", g.positives},
          {"ordinary", g.ordinary},
          {"found", g.found},
          {"found_as_fall", g.found_as_fall},
          {"false_positive_clips", g.false_positive_clips},
          {"ordinary_normal", g.ordinary_normal},
          {"sensitivity", rate(g.sensitivity, g.positives)},
          {"specificity", rate(g.specificity, g.ordinary)},
          {"precision", rate(g.precision, flagged)},
          {"f1", rate(g.f1, g.positives > 0 && flagged > 0 ? 1 : 0)},
          {"latency_n", g.latency_n},
          {"latency_median_s", g.latency_median_s},
          {"latency_max_s", g.latency_max_s},
          {"span_n", g.span_n},
          {"span_within_tolerance", g.span_within},
          {"span_tolerance_s", kSpanToleranceS},
          {"span_median_s", g.span_median_s},
          {"span_max_s", g.span_max_s},
          {"ordinary_hours", g.ordinary_hours},
          {"false_alarms", g.false_alarms},
          {"false_alarms_per_hour", rate(g.false_alarms_per_hour, g.ordinary)},
          {"not_judged", g.not_judged},
          {"failed", g.failed},
          {"unlabelled", g.unlabelled}};
}

namespace {

// Text fit for one Markdown table cell.
std::string cell(std::string s) {
  std::replace(s.begin(), s.end(), '|', '/');
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// A group's row; a rate or statistic with nothing to count is "—".
std::string group_row(const GroupScores& g) {
  auto rate = [](int num, int den, double value) {
    return den ? fmt::format("{}/{} ({:.2f})", num, den, value) : std::string("—");
  };
  const bool flagged = g.flagged() > 0;
  return fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", g.group, g.clips,
                     rate(g.found, g.positives, g.sensitivity), g.positives ? std::to_string(g.found_as_fall) : "—",
                     rate(g.ordinary_normal, g.ordinary, g.specificity),
                     flagged ? fmt::format("{:.2f}", g.precision) : "—",
                     g.positives && flagged ? fmt::format("{:.2f}", g.f1) : "—",
                     g.latency_n ? fmt::format("{:.2f} / {:.2f}", g.latency_median_s, g.latency_max_s) : "—",
                     g.span_n ? fmt::format("{}/{}", g.span_within, g.span_n) : "—",
                     g.span_n ? fmt::format("{:.2f} / {:.2f}", g.span_median_s, g.span_max_s) : "—",
                     g.ordinary ? fmt::format("{:.2f} ({:.3f})", g.false_alarms_per_hour, g.ordinary_hours) : "—",
                     g.not_judged, g.failed);
}

}  // namespace

std::string benchmark_markdown(const std::vector<GroupScores>& groups, const std::vector<ClipOutcome>& outcomes,
                               const std::vector<ManifestProblem>& problems, const std::string& title) {
  std::ostringstream md;
  md << "# " << title << "\n\n";
  md << "| group | clips | falls found | as falling down | ordinary normal | precision | F1 | latency median / max (s) "
        "| span within 1.5 s | span median / max (s) | false alarms / h (ordinary h) | not judged | failed |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& g : groups) md << group_row(g);
  if (!outcomes.empty())
    md << "\n## Clips judged wrong, not judged or failed\n\n| clip | label | status | verdict | why |\n|---|---|---|---|---|\n";
  for (const auto& o : outcomes) {
    if (!o.clip.labelled() || (o.correct() && o.status == ClipStatus::Judged)) continue;
    const std::string why = cell(o.reason.substr(0, 240));
    md << "| " << o.clip.id << " | " << o.clip.label << " | " << clip_status_name(o.status) << " | " << o.verdict_label
       << (o.verdict_condition.empty() ? "" : " (" + o.verdict_condition + ")") << " | " << why << " |\n";
  }
  bool unlabelled_header = false;
  for (const auto& o : outcomes) {
    if (o.clip.labelled()) continue;
    if (!unlabelled_header)
      md << "\n## Unlabelled clips\n\n| clip | status | verdict | flagged span (s) | why |\n|---|---|---|---|---|\n";
    unlabelled_header = true;
    const std::string span =
        o.flagged_start_s ? fmt::format("{:.1f}–{:.1f}", *o.flagged_start_s, *o.flagged_end_s) : std::string("—");
    md << "| " << o.clip.id << " | " << clip_status_name(o.status) << " | " << o.verdict_label
       << (o.verdict_condition.empty() ? "" : " (" + o.verdict_condition + ")") << " | " << span << " | "
       << cell(o.reason.substr(0, 240)) << " |\n";
  }
  if (!problems.empty()) {
    md << "\n## Manifest rows left out\n\n| line | clip | problem |\n|---|---|---|\n";
    for (const auto& p : problems) md << "| " << p.line << " | " << cell(p.id) << " | " << cell(p.message) << " |\n";
  }
  return md.str();
}

}  // namespace oad2d::eval
