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
#include "oad2d/core/model_dir.hpp"
#include "oad2d/detect/classes.hpp"
#include "oad2d/detect/evidence.hpp"
#include "oad2d/detect/explain.hpp"
#include "oad2d/detect/prompt.hpp"
#include "oad2d/detect/text_classifier.hpp"
#include "oad2d/detect/visual_classifier.hpp"
#include "oad2d/detect/verdict.hpp"
#include "oad2d/detect/verdict_json.hpp"
#include "oad2d/detect/window_describer.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/motion/humanml3d_io.hpp"
#include "oad2d/motion/windows.hpp"
#include "oad2d/nn/checkpoint.hpp"

namespace fs = std::filesystem;

namespace oad2d::detect {

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::int64_t rows_of(double s) { return static_cast<std::int64_t>(std::llround(s * motion::kMotionFps)); }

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
    throw InputError("the motion has " + std::to_string(rows) + " feature rows (" + format_seconds(rows / motion::kMotionFps) +
                     " s); the detector needs at least " + std::to_string(min_rows) + " (" + format_seconds(min_rows / motion::kMotionFps) + " s)");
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
  // The kinematic checks' thresholds: the defaults, overridden by the model folders' meta.json
  // "evidence" objects (Detector::load).
  EvidenceParams evidence_params;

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
      for (const auto& [b, e] : plan) w.push_back(motion::slice_frames(*f, {b, e}));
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
  // falling_down probability is lifted to EvidenceParams::seen_fall_probability (the others
  // scaled to the rest); `threshold` NaN: an LLM verdict, without probabilities.
  static void raise_seen_fall(Verdict& v, const MotionEvidence& ev, std::int64_t b, std::int64_t e, double threshold) {
    if (v.condition == "falling_down") return;
    const auto fall = ev.seen_fall(b, e);
    if (!fall.found) return;
    const std::string said = v.label == "abnormal" ? v.condition : v.overruled_condition;
    if (!std::isnan(threshold) && !v.probabilities.empty()) {
      const double raised_probability = ev.params().seen_fall_probability;
      const auto& cls = all_classes();
      std::vector<double> p = v.probabilities;
      double rest = 0;
      for (std::size_t i = 0; i < p.size() && i < cls.size(); ++i)
        if (cls[i].name != std::string("falling_down")) rest += p[i];
      for (std::size_t i = 0; i < p.size() && i < cls.size(); ++i)
        p[i] = cls[i].name == std::string("falling_down") ? std::max(p[i], raised_probability)
                                                          : (rest > 0 ? p[i] / rest * (1 - raised_probability) : 0.0);
      Verdict raised = verdict_from_probs(p, std::min(threshold, raised_probability));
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

  // The LLM's verdict of each window; a window it failed on is answered by the fallback when
  // there is one (`who` names it), else left unanswered (`who` "", `errs` says why).
  std::vector<Verdict> llm_verdicts(const std::vector<WindowVerdict>& windows, const motion::Features* f,
                                    const std::vector<std::pair<std::int64_t, std::int64_t>>& plan,
                                    const std::vector<std::string>& texts, const MotionEvidence* ev,
                                    std::vector<std::string>& who, std::vector<std::string>& errs) const {
    const std::size_t n = plan.size();
    std::vector<Verdict> vs(n);
    std::vector<std::vector<ChatMessage>> reqs;
    for (std::size_t i = 0; i < n; ++i) reqs.push_back(build_prompt(shots, {{windows[i].start_s, windows[i].end_s, texts[i]}}));
    const auto res = llm->chat_batch(reqs);
    std::vector<std::size_t> failed;
    for (std::size_t i = 0; i < n; ++i) {
      const auto a = res[i].error.empty() ? parse_answer(res[i].reply.content) : ParsedAnswer{};
      if (!res[i].error.empty()) errs[i] = res[i].error;
      else if (!a.ok) errs[i] = "unusable LLM answer (" + a.error + "): " + res[i].reply.content.substr(0, 200);
      if (!errs[i].empty()) {
        failed.push_back(i);
        continue;
      }
      vs[i].label = a.label;
      vs[i].condition = a.condition;
      vs[i].explanation = a.explanation;
      vs[i].p_abnormal = kNaN;
      vs[i].confidence = kNaN;
      if (ev) check_llm_verdict(vs[i], *ev, plan[i].first, plan[i].second);
    }
    if (failed.empty()) return vs;
    const auto fb = o.fallback.empty() ? std::vector<Verdict>{} : embedded(o.fallback, f, plan, texts, ev);
    for (auto i : failed) {
      if (!fb.empty()) vs[i] = fb[i];
      who[i] = o.fallback;
    }
    return vs;
  }

  ClipVerdict run(const motion::Features* f, std::vector<std::pair<std::int64_t, std::int64_t>> plan,
                  std::vector<std::string> texts, std::vector<std::vector<int>> toks, std::int64_t rows,
                  const Motion* joints = nullptr) const {
    // The evidence is read off the joints when given (frame t ↔ feature row t), else off the
    // joints the features encode (recover_from_ric keeps every body-relative position, and the
    // heights and speeds the checks use).
    std::optional<MotionEvidence> evidence;
    if (o.kinematic_check && joints) evidence.emplace(*joints, evidence_params);
    else if (o.kinematic_check && f) evidence.emplace(motion::recover_from_ric(*f), evidence_params);
    const MotionEvidence* ev = evidence ? &*evidence : nullptr;
    ClipVerdict cv;
    cv.backend_requested = o.backend;
    cv.rows = rows;
    cv.duration_s = rows / motion::kMotionFps;
    cv.models = models;
    const std::size_t n = plan.size();
    cv.windows.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      auto& w = cv.windows[i];
      w.start_s = plan[i].first / motion::kMotionFps;
      w.end_s = plan[i].second / motion::kMotionFps;
      if (i < texts.size()) w.description = texts[i];
      if (i < toks.size()) w.tokens = toks[i];
    }
    std::vector<Verdict> vs(n);
    std::vector<std::string> who(n, o.backend), errs(n);
    if (o.backend == "llm") vs = llm_verdicts(cv.windows, f, plan, texts, ev, who, errs);
    else vs = embedded(o.backend, f, plan, texts, ev);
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

  // The clip's verdict: that of its most abnormal window, its spans and its words (verdict.hpp,
  // explain.hpp — the same functions a tracked person's verdict is built with).
  static void aggregate(ClipVerdict& cv) {
    const std::size_t top = most_abnormal_window(cv.windows).value_or(0);
    cv.verdict = standing_verdict(cv.windows[top]);
    cv.abnormal_spans = merge_abnormal_spans(cv.windows);
    cv.verdict.explanation = explain_clip(cv, cited_window(cv.windows, top));
    for (auto& w : cv.windows) w.verdict.explanation = explain_window(w);
  }
};

Detector::Detector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;
Detector::~Detector() = default;

const DetectorOptions& Detector::options() const { return impl_->o; }
const nlohmann::ordered_json& Detector::models() const { return impl_->models; }

namespace {

// The options checked, with every model folder resolved (core/model_dir.hpp).
DetectorOptions resolved_options(DetectorOptions o) {
  if (o.backend != "text" && o.backend != "visual" && o.backend != "llm")
    throw UsageError("detect: --backend must be text, visual or llm, got '" + o.backend + "'");
  if (!o.fallback.empty() && o.fallback != "text" && o.fallback != "visual")
    throw UsageError("detect: --fallback must be text or visual, got '" + o.fallback + "'");
  if (!o.fallback.empty() && o.backend != "llm") o.fallback.clear();  // only the LLM can fail over
  if (!(o.window_s > 0) || !(o.stride_s > 0) || !(o.min_window_s > 0) || o.min_window_s > o.window_s)
    throw UsageError("detect: need 0 < --min-window <= --window and --stride > 0");
  if (o.threshold > 1) throw UsageError("detect: --threshold must be in [0, 1] (or negative for the model's)");
  auto dir = [](const std::string& d, const char* name) { return d.empty() ? model_dir(name) : d; };
  o.text_model_dir = dir(o.text_model_dir, "detector-text");
  o.visual_model_dir = dir(o.visual_model_dir, "detector-visual");
  o.m2t_dir = dir(o.m2t_dir, "m2t");
  o.vqvae_dir = dir(o.vqvae_dir, "vqvae");
  return o;
}

// The LLM's few-shot pool: the text model's examples.json (InputError naming it when malformed).
std::vector<FewShotExample> read_few_shot_pool(const std::string& path) {
  try {
    std::vector<FewShotExample> pool;
    for (const auto& e : nlohmann::json::parse(read_file(path))) {
      FewShotExample f;
      f.label = e.at("label");
      f.condition = e.value("condition", "");
      for (const auto& d : e.at("descriptions")) f.descriptions.push_back({d.at("start_s"), d.at("end_s"), d.at("text")});
      pool.push_back(f);
    }
    return pool;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("malformed few-shot examples: ") + e.what());
  }
}

}  // namespace

Detector Detector::load(const DetectorOptions& options) {
  auto impl = std::make_unique<Impl>();
  auto& o = impl->o;
  o = resolved_options(options);
  // A model folder's meta.json may hold "evidence": {"head_reach_m": 0.3, ...} (evidence.hpp's
  // EvidenceParams names): thresholds the kinematic checks use with that model instead of the
  // defaults. The text model's folder is read first, then the visual one's (each only when its
  // backend is in use); a key in the later one wins.
  bool evidence_overridden = false;
  auto read_evidence = [&](const nlohmann::json& meta, const std::string& model_dir) {
    if (!meta.contains("evidence")) return;
    try {
      impl->evidence_params = evidence_params_from_json(meta.at("evidence"), impl->evidence_params);
    } catch (const InputError& e) {
      throw InputError((fs::path(model_dir) / "meta.json").string(), std::string("\"evidence\": ") + e.what());
    }
    evidence_overridden = true;
  };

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
      read_evidence(meta, o.text_model_dir);
      const std::string ex = (fs::path(o.text_model_dir) / "examples.json").string();
      if (o.backend == "llm" && fs::exists(ex)) impl->shots = select_examples(read_few_shot_pool(ex), {o.few_shot, o.few_shot_seed});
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
    read_evidence(meta, o.visual_model_dir);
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
  if (evidence_overridden) impl->models["evidence_params"] = evidence_params_json(impl->evidence_params);
  return Detector(std::move(impl));
}

ClipVerdict Detector::judge(const motion::Features& f) const { return judge_features(f, nullptr); }

std::vector<std::pair<std::int64_t, std::int64_t>> Detector::checked_plan(const motion::Features& f) const {
  if (f.frames < 1 || f.data.size() != static_cast<std::size_t>(f.frames) * motion::kFeatureDim)
    throw InputError("detect: features must be (T, 263), got " + std::to_string(f.data.size()) + " values for " +
                     std::to_string(f.frames) + " rows");
  for (std::size_t i = 0; i < f.data.size(); ++i)
    if (!std::isfinite(f.data[i]))
      throw InputError("detect: feature row " + std::to_string(i / motion::kFeatureDim) + " column " +
                       std::to_string(i % motion::kFeatureDim) + " is not finite");
  const auto& o = impl_->o;
  auto plan = plan_windows(f.frames, rows_of(o.window_s), rows_of(o.stride_s), rows_of(o.min_window_s));
  if (!impl_->describer && o.backend != "visual")
    throw UsageError("detect: this detector was loaded without a describer (describe = false); use judge_descriptions");
  return plan;
}

namespace {

// The describer's direction-guard exclusions, window by window, into the verdict.
void put_excluded_words(ClipVerdict& v, std::vector<std::vector<std::string>>& excluded) {
  for (std::size_t i = 0; i < v.windows.size() && i < excluded.size(); ++i)
    v.windows[i].excluded_words = std::move(excluded[i]);
}

}  // namespace

ClipVerdict Detector::judge_features(const motion::Features& f, const Motion* joints) const {
  const auto plan = checked_plan(f);
  std::vector<std::string> texts;
  std::vector<std::vector<int>> toks;
  std::vector<std::vector<std::string>> excluded;
  if (impl_->describer) {
    for (auto& w : impl_->describer->describe(f, plan)) {
      texts.push_back(std::move(w.text));
      toks.push_back(std::move(w.tokens));
      excluded.push_back(std::move(w.excluded_words));
    }
  }
  ClipVerdict v = impl_->run(&f, plan, texts, toks, f.frames, joints);
  put_excluded_words(v, excluded);
  return v;
}

namespace {

void require_finite_joints(const Motion& joints) {
  for (std::size_t i = 0; i < joints.positions.size(); ++i)
    if (!std::isfinite(joints.positions[i]))
      throw InputError("detect: joint " + std::to_string((i / 3) % std::max(1, joints.num_joints)) + " of frame " +
                       std::to_string(i / 3 / std::max(1, joints.num_joints)) + " is not finite (NaN joints: fill or drop occluded frames first)");
}

}  // namespace

ClipVerdict Detector::judge(const Motion& joints, motion::Features* features_out) const {
  require_finite_joints(joints);
  motion::Features features = motion::compute_features(joints);
  ClipVerdict v = judge_features(features, &joints);
  if (features_out) *features_out = std::move(features);
  return v;
}

std::vector<Detector::JudgeOutcome> Detector::judge_many(const std::vector<JudgeRequest>& requests) const {
  const std::size_t n = requests.size();
  std::vector<JudgeOutcome> out(n);
  std::vector<motion::Features> features(n);
  std::vector<std::vector<std::pair<std::int64_t, std::int64_t>>> plans(n);
  std::vector<bool> ok(n, false);
  std::vector<WindowDescriber::Request> windows;
  for (std::size_t k = 0; k < n; ++k) {
    if (!requests[k].joints) throw UsageError("detect: judge_many request without joints");
    try {
      require_finite_joints(*requests[k].joints);
      features[k] = motion::compute_features(*requests[k].joints);
      plans[k] = checked_plan(features[k]);
      ok[k] = true;
    } catch (const InputError& e) {
      out[k].input_error = e.what();
      continue;
    }
    if (impl_->describer)
      for (const auto& [b, e] : plans[k]) windows.push_back({&features[k], b, e});
  }
  std::vector<WindowText> described;
  if (impl_->describer && !windows.empty()) {
    try {
      described = impl_->describer->describe_together(windows);
    } catch (const InputError&) {
      // Find the motion at fault: describe each alone, so that only it is not judged.
      described.clear();
      std::size_t w = 0;
      for (std::size_t k = 0; k < n; ++k) {
        if (!ok[k]) continue;
        const std::vector<WindowDescriber::Request> mine(windows.begin() + std::ptrdiff_t(w),
                                                         windows.begin() + std::ptrdiff_t(w + plans[k].size()));
        w += plans[k].size();
        try {
          for (auto& t : impl_->describer->describe_together(mine)) described.push_back(std::move(t));
        } catch (const InputError& e) {
          out[k].input_error = e.what();
          ok[k] = false;
        }
      }
    }
  }
  std::size_t next = 0;  // the first window of request k in `described`
  for (std::size_t k = 0; k < n; ++k) {
    if (!ok[k]) continue;
    std::vector<std::string> texts;
    std::vector<std::vector<int>> toks;
    std::vector<std::vector<std::string>> excluded;
    if (impl_->describer)
      for (std::size_t w = 0; w < plans[k].size(); ++w, ++next) {
        texts.push_back(std::move(described[next].text));
        toks.push_back(std::move(described[next].tokens));
        excluded.push_back(std::move(described[next].excluded_words));
      }
    try {
      out[k].verdict = impl_->run(&features[k], plans[k], texts, toks, features[k].frames, requests[k].joints);
      put_excluded_words(out[k].verdict, excluded);
    } catch (const InputError& e) {
      out[k].input_error = e.what();
      continue;
    }
    if (requests[k].features_out) *requests[k].features_out = std::move(features[k]);
  }
  return out;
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

}  // namespace oad2d::detect
