// The detector: windows → descriptions → per-window verdicts → clip verdict (detector.hpp).
#include "oad2d/detect/detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/datasets/humanml3d_dataset.hpp"
#include "oad2d/datasets/load_motion.hpp"
#include "oad2d/detect/classes.hpp"
#include "oad2d/detect/evidence.hpp"
#include "oad2d/detect/prompt.hpp"
#include "oad2d/detect/text_classifier.hpp"
#include "oad2d/detect/visual_classifier.hpp"
#include "oad2d/detect/window_describer.hpp"
#include "oad2d/language/m2t_tasks.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/motion/humanml3d_io.hpp"
#include "oad2d/nn/checkpoint.hpp"

namespace fs = std::filesystem;

namespace oad2d::detect {

namespace {

constexpr double kFps = 20.0;
// The falling_down probability of a window whose motion shows a fall by itself. The rule
// fired on none of the 1 928 non-fall clips of the 2 000-clip synthetic corpus, nor on any
// person judged in the real ordinary clips and vtest.avi (docs/detection.md), and on 79 % of synthetic
// falls (the rest end before the body has been down 1 s).
constexpr double kSeenFallProbability = 0.95;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::int64_t rows_of(double s) { return static_cast<std::int64_t>(std::llround(s * kFps)); }

std::string fmt_s(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", s);
  return b;
}
std::string fmt_p(double p) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", p);
  return b;
}

nlohmann::json read_meta(const std::string& dir) {
  const std::string path = (fs::path(dir) / "meta.json").string();
  if (!fs::exists(path)) throw InputError(path, "no detector model here (train one with oad2d train-detector)");
  try {
    return nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("not JSON: ") + e.what());
  }
}

nlohmann::ordered_json model_entry(const std::string& dir, const std::string& file, const nlohmann::json& meta) {
  const auto fi = nn::file_info((fs::path(dir) / file).string());
  nlohmann::ordered_json j = {{"dir", dir}, {"file", file}, {"bytes", fi.bytes}, {"crc32", fi.crc32}};
  if (meta.contains("seed")) j["seed"] = meta["seed"];
  if (meta.contains("description_source")) j["description_source"] = meta["description_source"];
  return j;
}

// Verdict of one window from class probabilities.
Verdict verdict_from_probs(const std::vector<double>& p, double threshold) {
  const auto& cls = all_classes();
  Verdict v;
  v.probabilities = p;
  double pa = 0, best_cond = -1, best = -1;
  for (std::size_t i = 0; i < cls.size(); ++i) {
    if (cls[i].abnormal) {
      pa += p[i];
      if (p[i] > best_cond) {
        best_cond = p[i];
        v.condition = cls[i].name;
      }
    }
    if (p[i] > best) {
      best = p[i];
      v.activity = cls[i].name;
    }
  }
  v.p_abnormal = std::clamp(pa, 0.0, 1.0);
  v.label = v.p_abnormal >= threshold ? "abnormal" : "normal";
  if (v.label == "normal") v.condition.clear();
  v.confidence = v.label == "abnormal" ? v.p_abnormal : 1 - v.p_abnormal;
  return v;
}

// The ordinary activity a normal window most resembles (its argmax may be a condition whose
// probability the evidence lowered, yet not below every normal class).
std::string most_probable_normal(const std::vector<double>& p) {
  const auto& cls = all_classes();
  std::string best;
  double bp = -1;
  for (std::size_t i = 0; i < cls.size() && i < p.size(); ++i)
    if (!cls[i].abnormal && p[i] > bp) bp = p[i], best = cls[i].name;
  return best;
}

}  // namespace

std::vector<std::pair<std::int64_t, std::int64_t>> plan_windows(std::int64_t rows, std::int64_t window_rows,
                                                                std::int64_t stride_rows, std::int64_t min_rows) {
  if (window_rows < 1 || stride_rows < 1 || min_rows < 1) throw UsageError("detect: window, stride and minimum window must be >= 1 row");
  if (rows < min_rows)
    throw InputError("the motion has " + std::to_string(rows) + " feature rows (" + fmt_s(rows / kFps) +
                     " s); the detector needs at least " + std::to_string(min_rows) + " (" + fmt_s(min_rows / kFps) + " s)");
  std::vector<std::pair<std::int64_t, std::int64_t>> out;
  for (std::int64_t s = 0;; s += stride_rows) {
    const std::int64_t e = std::min(rows, s + window_rows);
    if (!out.empty() && e - s < min_rows) {
      out.back().second = rows;  // short tail: merged into the window before it
      break;
    }
    out.emplace_back(s, e);
    if (e >= rows) break;
  }
  return out;
}

struct Detector::Impl {
  DetectorOptions o;
  std::optional<TextClassifier> text;
  std::optional<VisualClassifier> visual;
  std::optional<WindowDescriber> describer;
  std::optional<LlmClient> llm;
  std::vector<FewShotExample> shots;
  double text_threshold = 0.5, visual_threshold = 0.5;
  nlohmann::ordered_json models = nlohmann::ordered_json::object();

  bool needs(const std::string& b) const { return o.backend == b || o.fallback == b; }

  // Window verdicts for the embedded backends.
  std::vector<Verdict> embedded(const std::string& backend, const motion::Features* f,
                                const std::vector<std::pair<std::int64_t, std::int64_t>>& plan,
                                const std::vector<std::string>& texts, const MotionEvidence* ev) const {
    std::vector<std::vector<double>> probs;
    double th = 0.5;
    if (backend == "text") {
      th = o.threshold >= 0 ? o.threshold : text_threshold;
      for (const auto& t : texts) probs.push_back(text->predict_proba(t));
    } else {
      if (!f) throw UsageError("detect: the visual backend needs motion features, not descriptions");
      th = o.threshold >= 0 ? o.threshold : visual_threshold;
      std::vector<motion::Features> w;
      for (const auto& [b, e] : plan) w.push_back(datasets::slice_frames(*f, {b, e}));
      probs = visual->predict_proba(w);
    }
    std::vector<Verdict> out;
    for (std::size_t i = 0; i < probs.size(); ++i) {
      if (!ev) {
        out.push_back(verdict_from_probs(probs[i], th));
        continue;
      }
      const Verdict words = verdict_from_probs(probs[i], th);
      Verdict v = verdict_from_probs(weigh_by_evidence(probs[i], *ev, plan[i].first, plan[i].second), th);
      if (v.label == "abnormal") {
        v.evidence = ev->check(v.condition, plan[i].first, plan[i].second).finding;
      } else if (words.label == "abnormal") {
        v.overruled_condition = words.condition;
        v.evidence = ev->check(words.condition, plan[i].first, plan[i].second).finding;
      }
      if (v.label == "normal") v.activity = most_probable_normal(v.probabilities);
      raise_seen_fall(v, *ev, plan[i].first, plan[i].second, th);
      out.push_back(std::move(v));
    }
    return out;
  }

  // The LLM gives a condition without probabilities: one the motion contradicts is overruled.
  void check_llm_verdict(Verdict& v, const MotionEvidence& ev, std::int64_t b, std::int64_t e) const {
    raise_seen_fall(v, ev, b, e, kNaN);
    if (v.raised_by_motion || v.label != "abnormal" || v.condition.empty()) return;
    const EvidenceCheck c = ev.check(v.condition, b, e);
    v.evidence = c.finding;
    if (!c.checked || c.supported) return;
    v.overruled_condition = v.condition;
    v.condition.clear();
    v.label = "normal";
  }

  // A fall the motion shows by itself (upright → floor in ≤ 0.5 s, then down ≥ 1 s, trunk
  // seen) is a fall whatever the words say: the describer names what it knows, and a
  // collapse it has not seen often comes out as a yawn or a wave. The embedded backends'
  // falling_down probability is lifted to kSeenFallProbability (the others scaled to the
  // rest); `threshold` NaN: an LLM verdict, without probabilities.
  static void raise_seen_fall(Verdict& v, const MotionEvidence& ev, std::int64_t b, std::int64_t e, double threshold) {
    if (v.condition == "falling_down") return;
    const auto fall = ev.seen_fall(b, e);
    if (!fall.found) return;
    const std::string said = v.label == "abnormal" ? v.condition : v.overruled_condition;
    if (!std::isnan(threshold) && !v.probabilities.empty()) {
      const auto& cls = all_classes();
      std::vector<double> p = v.probabilities;
      double rest = 0;
      for (std::size_t i = 0; i < p.size() && i < cls.size(); ++i)
        if (cls[i].name != std::string("falling_down")) rest += p[i];
      for (std::size_t i = 0; i < p.size() && i < cls.size(); ++i)
        p[i] = cls[i].name == std::string("falling_down") ? std::max(p[i], kSeenFallProbability)
                                                          : (rest > 0 ? p[i] / rest * (1 - kSeenFallProbability) : 0.0);
      Verdict raised = verdict_from_probs(p, std::min(threshold, kSeenFallProbability));
      raised.condition = "falling_down";
      raised.label = "abnormal";
      v = std::move(raised);
    } else {
      v.label = "abnormal";
      v.condition = "falling_down";
      v.explanation.clear();
    }
    v.overruled_condition = said == "falling_down" ? std::string() : said;
    v.evidence = fall.finding;
    v.raised_by_motion = true;
  }

  ClipVerdict run(const motion::Features* f, std::vector<std::pair<std::int64_t, std::int64_t>> plan,
                  std::vector<std::string> texts, std::vector<std::vector<int>> toks, std::int64_t rows,
                  const Motion* joints = nullptr) const {
    // The evidence is read off the joints when given (frame t ↔ feature row t), else off the
    // joints the features encode (recover_from_ric keeps every body-relative position, and the
    // heights and speeds the checks use).
    std::optional<MotionEvidence> evidence;
    if (o.kinematic_check && joints) evidence.emplace(*joints);
    else if (o.kinematic_check && f) evidence.emplace(motion::recover_from_ric(*f));
    const MotionEvidence* ev = evidence ? &*evidence : nullptr;
    ClipVerdict cv;
    cv.backend_requested = o.backend;
    cv.rows = rows;
    cv.duration_s = rows / kFps;
    cv.models = models;
    const std::size_t n = plan.size();
    cv.windows.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      auto& w = cv.windows[i];
      w.start_s = plan[i].first / kFps;
      w.end_s = plan[i].second / kFps;
      if (i < texts.size()) w.description = texts[i];
      if (i < toks.size()) w.tokens = toks[i];
    }
    std::vector<Verdict> vs(n);
    std::vector<std::string> who(n, o.backend), errs(n);
    if (o.backend == "llm") {
      std::vector<std::vector<ChatMessage>> reqs;
      for (std::size_t i = 0; i < n; ++i)
        reqs.push_back(build_prompt(shots, {{cv.windows[i].start_s, cv.windows[i].end_s, texts[i]}}));
      const auto res = llm->chat_batch(reqs);
      for (std::size_t i = 0; i < n; ++i) {
        if (!res[i].error.empty()) {
          errs[i] = res[i].error;
          continue;
        }
        const auto a = parse_answer(res[i].reply.content);
        if (!a.ok) {
          errs[i] = "unusable LLM answer (" + a.error + "): " + res[i].reply.content.substr(0, 200);
          continue;
        }
        vs[i].label = a.label;
        vs[i].condition = a.condition;
        vs[i].explanation = a.explanation;
        vs[i].p_abnormal = kNaN;
        vs[i].confidence = kNaN;
        if (ev) check_llm_verdict(vs[i], *ev, plan[i].first, plan[i].second);
      }
      std::vector<std::size_t> failed;
      for (std::size_t i = 0; i < n; ++i)
        if (!errs[i].empty()) failed.push_back(i);
      if (!failed.empty() && !o.fallback.empty()) {
        const auto fb = embedded(o.fallback, f, plan, texts, ev);
        for (auto i : failed) {
          vs[i] = fb[i];
          who[i] = o.fallback;
        }
      } else if (!failed.empty()) {
        for (auto i : failed) who[i] = "";
      }
    } else {
      vs = embedded(o.backend, f, plan, texts, ev);
    }
    for (std::size_t i = 0; i < n; ++i) {
      cv.windows[i].verdict = vs[i];
      cv.windows[i].backend = who[i];
      cv.windows[i].error = errs[i];
    }
    // Who answered the clip.
    std::size_t by_fallback = 0, unanswered = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (who[i].empty()) ++unanswered;
      else if (who[i] != o.backend) ++by_fallback;
    }
    if (unanswered > 0) {
      cv.backend = "";
      std::string first;
      for (const auto& e : errs)
        if (!e.empty()) {
          first = e;
          break;
        }
      cv.error = std::to_string(unanswered) + " of " + std::to_string(n) +
                 " window(s) could not be judged by the LLM and no --fallback was given: " + first;
      cv.verdict.label = "";
      cv.verdict.p_abnormal = kNaN;
      cv.verdict.confidence = kNaN;
      cv.verdict.explanation = "Not judged: the language model did not answer (" + first + ").";
      return cv;
    }
    cv.backend = by_fallback == 0 ? o.backend : (by_fallback == n ? o.fallback : "mixed");
    cv.kinematic_check = ev != nullptr;
    aggregate(cv);
    return cv;
  }

  void aggregate(ClipVerdict& cv) const {
    const auto& ws = cv.windows;
    // The most abnormal window: an abnormal one before a normal one, then the highest
    // p_abnormal (the LLM: the first). When the motion alone raised it, a window of the same
    // condition whose words name it is cited instead: a reader checks words against footage.
    auto rank = [](const Verdict& v) {
      const bool abn = v.label == "abnormal";
      const double p = std::isnan(v.p_abnormal) ? (abn ? 1.0 : 0.0) : v.p_abnormal;
      return std::make_pair(abn, p);
    };
    std::size_t top = 0;
    for (std::size_t i = 1; i < ws.size(); ++i)
      if (rank(ws[i].verdict) > rank(ws[top].verdict)) top = i;
    if (ws[top].verdict.raised_by_motion) {
      std::optional<std::size_t> worded;
      for (std::size_t i = 0; i < ws.size(); ++i) {
        const auto& v = ws[i].verdict;
        if (v.label != "abnormal" || v.raised_by_motion || v.condition != ws[top].verdict.condition) continue;
        if (!worded || rank(v) > rank(ws[*worded].verdict)) worded = i;
      }
      if (worded) top = *worded;
    }
    Verdict v = ws[top].verdict;
    v.explanation.clear();
    cv.verdict = v;
    for (std::size_t i = 0; i < ws.size(); ++i) {
      if (ws[i].verdict.label != "abnormal") continue;
      if (!cv.abnormal_spans.empty() && cv.abnormal_spans.back().end_s >= ws[i].start_s &&
          cv.abnormal_spans.back().condition == ws[i].verdict.condition)
        cv.abnormal_spans.back().end_s = std::max(cv.abnormal_spans.back().end_s, ws[i].end_s);
      else
        cv.abnormal_spans.push_back({ws[i].start_s, ws[i].end_s, ws[i].verdict.condition});
    }
    // Words for the explanation.
    auto cite = [&](const WindowVerdict& w) {
      std::string s = fmt_s(w.start_s) + "–" + fmt_s(w.end_s) + " s";
      if (!w.description.empty()) s += " (\"" + w.description + "\")";
      return s;
    };
    const bool probs = !std::isnan(v.p_abnormal);
    std::string e;
    if (v.label == "abnormal") {
      const auto* info = find_class(v.condition);
      e = "Possible " + readable_class(v.condition) + " at ";
      for (std::size_t k = 0; k < cv.abnormal_spans.size(); ++k) {
        const auto& sp = cv.abnormal_spans[k];
        if (k) e += ", ";
        e += fmt_s(sp.start_s) + "–" + fmt_s(sp.end_s) + " s";
        if (sp.condition != v.condition) e += " (" + readable_class(sp.condition) + ")";
      }
      e += ". ";
      const auto& w = ws[top];
      if (cv.backend == "llm" || (cv.backend == "mixed" && w.backend == "llm")) {
        e += "The language model judged " + cite(w) + ": " + w.verdict.explanation;
      } else if (w.verdict.raised_by_motion) {
        e += "The motion of " + fmt_s(w.start_s) + "–" + fmt_s(w.end_s) + " s shows a fall by itself: " + w.verdict.evidence +
             (w.description.empty() ? std::string(".") : ", although the words read \"" + w.description + "\".") +
             " Review the footage.";
      } else {
        e += (w.backend == "visual" ? "The movement pattern of " : "The description of ") + cite(w) +
             " matches " + (info ? std::string(info->definition) : readable_class(v.condition));
        if (probs) e += " (probability of an abnormal behaviour " + fmt_p(v.p_abnormal) + ")";
        e += ".";
        if (!w.verdict.evidence.empty()) e += " In the motion, " + w.verdict.evidence + ".";
        if (info && *info->lookalike)
          e += " It can be confused with the ordinary " + readable_class(info->lookalike) + "; review the footage.";
      }
    } else {
      e = "No sign of a medical condition: ";
      if (ws.size() == 1)
        e += "the motion ";
      else
        e += "all " + std::to_string(ws.size()) + " windows ";
      e += "look like ordinary activity";
      if (!v.activity.empty()) e += " (mostly " + readable_class(v.activity) + ")";
      if (probs) {
        double mx = 0;
        for (const auto& w : ws) mx = std::max(mx, w.verdict.p_abnormal);
        e += ", highest probability of an abnormal behaviour " + fmt_p(mx);
      }
      e += ".";
      // Words that said a condition the motion contradicts: say so, so a reader sees why.
      for (const auto& w : ws) {
        if (w.verdict.overruled_condition.empty()) continue;
        e += " " + fmt_s(w.start_s) + "–" + fmt_s(w.end_s) + " s read as " + readable_class(w.verdict.overruled_condition) +
             ", but " + w.verdict.evidence + ".";
        break;
      }
      bool any_text = false;
      for (const auto& w : ws) any_text = any_text || !w.description.empty();
      if (any_text) {
        e += " Described as:";
        for (std::size_t k = 0; k < ws.size() && k < 6; ++k) e += " " + cite(ws[k]) + (k + 1 < ws.size() ? ";" : ".");
        if (ws.size() > 6) e += " …";
      }
    }
    cv.verdict.explanation = e;
    // Window explanations, short.
    for (auto& w : cv.windows) {
      if (!w.verdict.explanation.empty()) continue;  // the LLM's own words
      if (w.verdict.raised_by_motion)
        w.verdict.explanation = "a fall seen in the motion: " + w.verdict.evidence +
                                (w.description.empty() ? std::string() : " (the words: \"" + w.description + "\")");
      else if (w.verdict.label == "abnormal")
        w.verdict.explanation = "looks like " + readable_class(w.verdict.condition) +
                                (probs ? " (p = " + fmt_p(w.verdict.p_abnormal) + ")" : "") +
                                (w.verdict.evidence.empty() ? "" : "; " + w.verdict.evidence);
      else if (!w.verdict.overruled_condition.empty())
        w.verdict.explanation = "reads as " + readable_class(w.verdict.overruled_condition) + ", but " + w.verdict.evidence;
      else
        w.verdict.explanation = "ordinary activity" +
                                (w.verdict.activity.empty() ? "" : " (" + readable_class(w.verdict.activity) + ")");
    }
  }
};

Detector::Detector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;
Detector::~Detector() = default;

const DetectorOptions& Detector::options() const { return impl_->o; }

Detector Detector::load(const DetectorOptions& options) {
  auto impl = std::make_unique<Impl>();
  auto& o = impl->o;
  o = options;
  for (const auto& b : {o.backend}) {
    if (b != "text" && b != "visual" && b != "llm") throw UsageError("detect: --backend must be text, visual or llm, got '" + b + "'");
  }
  if (!o.fallback.empty() && o.fallback != "text" && o.fallback != "visual")
    throw UsageError("detect: --fallback must be text or visual, got '" + o.fallback + "'");
  if (!o.fallback.empty() && o.backend != "llm") o.fallback.clear();  // only the LLM can fail over
  if (!(o.window_s > 0) || !(o.stride_s > 0) || !(o.min_window_s > 0) || o.min_window_s > o.window_s)
    throw UsageError("detect: need 0 < --min-window <= --window and --stride > 0");
  if (o.threshold > 1) throw UsageError("detect: --threshold must be in [0, 1] (or negative for the model's)");
  auto dir = [](const std::string& d, const char* name) { return d.empty() ? language::default_model_dir(name) : d; };
  o.text_model_dir = dir(o.text_model_dir, "detector-text");
  o.visual_model_dir = dir(o.visual_model_dir, "detector-visual");
  o.m2t_dir = dir(o.m2t_dir, "m2t");
  o.vqvae_dir = dir(o.vqvae_dir, "vqvae");

  const bool want_text_model = impl->needs("text") || o.backend == "llm";  // the LLM's few-shot pool
  if (want_text_model) {
    const std::string file = (fs::path(o.text_model_dir) / "text_model.json").string();
    const bool required = impl->needs("text");
    if (required && !fs::exists(file)) throw InputError(file, "no text classifier here (train one with oad2d train-detector)");
    if (required || fs::exists(file)) {
      const auto meta = read_meta(o.text_model_dir);
      impl->text = TextClassifier::load(file);
      if (impl->text->classes() != class_names())
        throw InputError(file, "the classifier's classes are not the detector's classes (classes.hpp)");
      impl->text_threshold = meta.value("threshold", 0.5);
      impl->models["detector-text"] = model_entry(o.text_model_dir, "text_model.json", meta);
      const std::string ex = (fs::path(o.text_model_dir) / "examples.json").string();
      if (o.backend == "llm" && fs::exists(ex)) {
        try {
          std::vector<FewShotExample> pool;
          for (const auto& e : nlohmann::json::parse(read_file(ex))) {
            FewShotExample f;
            f.label = e.at("label");
            f.condition = e.value("condition", "");
            for (const auto& d : e.at("descriptions")) f.descriptions.push_back({d.at("start_s"), d.at("end_s"), d.at("text")});
            pool.push_back(f);
          }
          impl->shots = select_examples(pool, {o.few_shot, o.few_shot_seed});
        } catch (const nlohmann::json::exception& e) {
          throw InputError(ex, std::string("malformed few-shot examples: ") + e.what());
        }
      }
    }
  }
  if (impl->needs("visual")) {
    const auto meta = read_meta(o.visual_model_dir);
    const std::string vfile = (fs::path(o.visual_model_dir) / "visual_model.pt").string();
    if (!fs::exists(vfile)) throw InputError(vfile, "no visual classifier here (train one with oad2d train-detector)");
    impl->visual = VisualClassifier::load(vfile);
    if (impl->visual->classes() != class_names())
      throw InputError(vfile, "the classifier's classes are not the detector's classes (classes.hpp)");
    impl->visual_threshold = meta.value("threshold", 0.5);
    impl->models["detector-visual"] = model_entry(o.visual_model_dir, "visual_model.pt", meta);
  }
  const bool m2t_present = fs::exists(fs::path(o.m2t_dir) / "model.pt");
  if (o.describe && (o.backend != "visual" || o.fallback == "text" || m2t_present)) {
    impl->describer = WindowDescriber::load(o.m2t_dir, o.vqvae_dir);
    const auto info = impl->describer->info();
    impl->models["m2t"] = info["m2t"];
    impl->models["vqvae"] = info["vqvae"];
  }
  if (o.backend == "llm") {
    apply_llm_environment(o.llm);
    impl->llm.emplace(o.llm);
    impl->models["llm"] = {{"url", o.llm.url}, {"model", o.llm.model}, {"few_shot", impl->shots.size()},
                           {"few_shot_seed", o.few_shot_seed}};
  }
  return Detector(std::move(impl));
}

ClipVerdict Detector::judge(const motion::Features& f) const { return judge_features(f, nullptr); }

ClipVerdict Detector::judge_features(const motion::Features& f, const Motion* joints) const {
  if (f.frames < 1 || f.data.size() != static_cast<std::size_t>(f.frames) * motion::kFeatureDim)
    throw InputError("detect: features must be (T, 263), got " + std::to_string(f.data.size()) + " values for " +
                     std::to_string(f.frames) + " rows");
  for (std::size_t i = 0; i < f.data.size(); ++i)
    if (!std::isfinite(f.data[i]))
      throw InputError("detect: feature row " + std::to_string(i / motion::kFeatureDim) + " column " +
                       std::to_string(i % motion::kFeatureDim) + " is not finite");
  const auto& o = impl_->o;
  const auto plan = plan_windows(f.frames, rows_of(o.window_s), rows_of(o.stride_s), rows_of(o.min_window_s));
  std::vector<std::string> texts;
  std::vector<std::vector<int>> toks;
  if (!impl_->describer && o.backend != "visual")
    throw UsageError("detect: this detector was loaded without a describer (describe = false); use judge_descriptions");
  if (impl_->describer) {
    for (auto& w : impl_->describer->describe(f, plan)) {
      texts.push_back(std::move(w.text));
      toks.push_back(std::move(w.tokens));
    }
  }
  return impl_->run(&f, plan, texts, toks, f.frames, joints);
}

ClipVerdict Detector::judge(const Motion& joints) const {
  for (std::size_t i = 0; i < joints.positions.size(); ++i)
    if (!std::isfinite(joints.positions[i]))
      throw InputError("detect: joint " + std::to_string((i / 3) % std::max(1, joints.num_joints)) + " of frame " +
                       std::to_string(i / 3 / std::max(1, joints.num_joints)) + " is not finite (NaN joints: fill or drop occluded frames first)");
  return judge_features(motion::compute_features(joints), &joints);
}

ClipVerdict Detector::judge_descriptions(const std::vector<TimedText>& d, const motion::Features* features) const {
  if (impl_->o.backend == "visual") throw UsageError("detect: the visual backend judges motion, not descriptions");
  if (d.empty()) throw InputError("detect: no descriptions to judge");
  std::vector<std::pair<std::int64_t, std::int64_t>> plan;
  std::vector<std::string> texts;
  for (const auto& t : d) {
    plan.emplace_back(rows_of(t.start_s), rows_of(t.end_s));
    texts.push_back(t.text);
  }
  auto fb = impl_->o.fallback;
  if (fb == "visual") throw UsageError("detect: a visual fallback needs motion, not descriptions");
  if (features) {
    if (features->frames < 1 || features->data.size() != static_cast<std::size_t>(features->frames) * motion::kFeatureDim)
      throw InputError("detect: features must be (T, 263)");
    for (auto& [b, e] : plan) {
      b = std::clamp<std::int64_t>(b, 0, features->frames);
      e = std::clamp<std::int64_t>(e, b, features->frames);
    }
  }
  return impl_->run(features, plan, texts, {}, features ? features->frames : plan.back().second);
}

namespace {

nlohmann::ordered_json str_or_null(const std::string& s) {
  return s.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s);
}
nlohmann::ordered_json num_or_null(double x) {
  return std::isnan(x) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(x);
}

// The fields a clip's and a window's verdict share, in the order both write them.
void put_verdict_fields(nlohmann::ordered_json& j, const Verdict& v) {
  j["label"] = str_or_null(v.label);
  j["condition"] = str_or_null(v.condition);
  j["confidence"] = num_or_null(v.confidence);
  j["p_abnormal"] = num_or_null(v.p_abnormal);
  j["activity"] = str_or_null(v.activity);
}

}  // namespace

nlohmann::ordered_json verdict_json(const ClipVerdict& v) {
  nlohmann::ordered_json j;
  put_verdict_fields(j, v.verdict);
  j["explanation"] = v.verdict.explanation;
  j["backend"] = str_or_null(v.backend);
  j["backend_requested"] = v.backend_requested;
  j["error"] = str_or_null(v.error);
  j["duration_s"] = v.duration_s;
  j["rows"] = v.rows;
  j["fps"] = kFps;
  j["abnormal_spans"] = nlohmann::ordered_json::array();
  for (const auto& s : v.abnormal_spans)
    j["abnormal_spans"].push_back({{"start_s", s.start_s}, {"end_s", s.end_s}, {"condition", s.condition}});
  j["windows"] = nlohmann::ordered_json::array();
  for (const auto& w : v.windows) {
    nlohmann::ordered_json x;
    x["start_s"] = w.start_s;
    x["end_s"] = w.end_s;
    x["description"] = w.description;
    put_verdict_fields(x, w.verdict);
    x["evidence"] = str_or_null(w.verdict.evidence);
    x["overruled_condition"] = str_or_null(w.verdict.overruled_condition);
    x["raised_by_motion"] = w.verdict.raised_by_motion;
    x["explanation"] = w.verdict.explanation;
    x["backend"] = str_or_null(w.backend);
    x["error"] = str_or_null(w.error);
    x["tokens"] = w.tokens;
    j["windows"].push_back(x);
  }
  j["kinematic_check"] = v.kinematic_check;
  j["models"] = v.models;
  return j;
}

motion::Features read_motion_for_detection(const std::string& path, double min_window_s, std::string* kind) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, "no such motion file");
  if (fs::is_regular_file(path, ec) && fs::file_size(path, ec) == 0) throw InputError(path, "empty file");
  const auto loaded = datasets::load_motion_as_humanml3d(path);
  if (kind) *kind = datasets::motion_file_kind_name(loaded.kind);
  motion::Features f;
  if (loaded.kind == datasets::MotionFileKind::Features) {
    f = motion::load_features_npy(path);
    for (std::size_t i = 0; i < f.data.size(); ++i)
      if (!std::isfinite(f.data[i]))
        throw InputError(path, "feature row " + std::to_string(i / motion::kFeatureDim) + " is not finite");
  } else {
    const auto& m = loaded.joints;
    const int J = std::max(1, m.num_joints);
    for (std::size_t i = 0; i < m.positions.size(); ++i)
      if (!std::isfinite(m.positions[i]))
        throw InputError(path, "frame " + std::to_string(i / 3 / J) + ", joint " + std::to_string((i / 3) % J) +
                                   ": position is not finite (NaN joints must be filled or the frames dropped first)");
    if (m.frames() < 2) throw InputError(path, "a motion needs at least 2 frames, this one has " + std::to_string(m.frames()));
    try {
      f = motion::compute_features(m);
    } catch (const InputError& e) {
      throw InputError(path, e.what());
    }
  }
  const std::int64_t need = rows_of(min_window_s);
  if (f.frames < need)
    throw InputError(path, "too short: " + std::to_string(f.frames) + " feature rows (" + fmt_s(f.frames / kFps) +
                               " s) — the detector needs at least " + fmt_s(min_window_s) + " s (--min-window)");
  return f;
}

nlohmann::ordered_json detect_file(const Detector& detector, const std::string& path) {
  std::string kind;
  const auto f = read_motion_for_detection(path, detector.options().min_window_s, &kind);
  ClipVerdict v;
  try {
    v = detector.judge(f);
  } catch (const InputError& e) {
    throw InputError(path, e.what());
  }
  nlohmann::ordered_json j;
  j["input"] = path;
  j["kind"] = kind;
  const auto vj = verdict_json(v);  // items() needs a live object
  for (auto& [k, val] : vj.items()) j[k] = val;
  return j;
}

}  // namespace oad2d::detect
