#pragma once
// The abnormal-behaviour detector: in-memory motion → windows → (tokens → descriptions) →
// a verdict per window and per clip. This is the torch-free API the `analyze` pipeline and
// `oad2d detect` call; the networks (VQ-VAE, M2T, visual classifier) stay in .cpp files.
//
// Input: HumanML3D 263-d features at 20 fps (T rows), or HumanML3D-22 joint positions at
// 20 fps (T frames → T−1 feature rows through motion::compute_features).
//
// Windows (seconds = feature rows / 20): starts 0, stride, 2·stride, … each `window` long
// (the last one clipped to the end, a tail shorter than `min_window` merged into the window
// before it); a clip shorter than `window` but at least `min_window` long is one window.
// A clip shorter than `min_window` → InputError (the describer and the classifiers need at
// least that much motion to say anything).
//
// Backends (DetectorOptions::backend):
//   "text"   each window is described by the M2T model (VQ-VAE tokens → sentence) and the
//            sentence is classified by the embedded text classifier (TF-IDF + multinomial
//            logistic regression, text_classifier.hpp) — the default, no network.
//   "visual" each window's normalised features are classified by the embedded temporal CNN
//            (visual_classifier.hpp), the paper's "purely visual" baseline; the window is
//            still described (when an M2T model is available) so the explanation has words.
//   "llm"    each window's description is judged by an OpenAI-compatible chat model
//            (prompt.hpp, llm_client.hpp). When it fails (connection refused, HTTP error,
//            timeout, an answer that does not parse) the clip is reported as not judged
//            (ClipVerdict::error) — never silently as normal — unless `fallback` names an
//            embedded backend, which then answers that window and ClipVerdict::backend and
//            WindowVerdict::backend record who did.
//
// Per window: probabilities over the detector classes (classes.hpp: 28 corpus classes + stand) for the
// embedded backends, weighed by the motion's kinematic evidence of each condition
// (evidence.hpp; DetectorOptions::kinematic_check) → p_abnormal = Σ P(condition classes),
// condition = the most probable condition. The LLM's condition is checked the same way: one
// whose signature is absent is overruled (label normal, overruled_condition says which). A
// window whose motion shows a fall by itself (MotionEvidence::seen_fall) is falling_down
// whatever the words (raised_by_motion; probability EvidenceParams::seen_fall_probability for
// the embedded backends). Label
// abnormal when p_abnormal ≥ threshold (from the model's meta.json, tuned
// on its validation split; DetectorOptions::threshold overrides it). The clip is abnormal when
// any window is; its label, condition and numbers are those of the most abnormal window (the
// highest p_abnormal; when the motion alone raised it, a window of the same condition whose
// words name it is cited in the explanation); abnormal_spans are the merged time spans of the
// abnormal windows — verdict.hpp's functions, the same a tracked person's verdict is built with.
// The LLM backend gives no probabilities: confidence is NaN (JSON null) there.
//
//   oad2d::detect::DetectorOptions o;          // defaults: models/detector-text, models/m2t, ...
//   auto det = oad2d::detect::Detector::load(o);
//   oad2d::detect::ClipVerdict v = det.judge(features);   // motion::Features (T,263), 20 fps
//   if (v.verdict.label == "abnormal") std::cout << v.verdict.explanation << "\n";
//   std::cout << oad2d::detect::verdict_json(v).dump(2);   // verdict_json.hpp
//
// Errors: missing / corrupt model folders → InputError naming the file; features of the wrong
// width, non-finite values, a clip shorter than min_window → InputError; bad options →
// UsageError. An LLM failure without fallback is not thrown: it is reported in the verdict.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/core/motion.hpp"
#include "oad2d/detect/llm_client.hpp"
#include "oad2d/motion/humanml3d_features.hpp"

namespace oad2d::detect {

struct DetectorOptions {
  std::string backend = "text";   // "text" | "visual" | "llm"
  std::string fallback;           // "" = none, else "text" | "visual" (used when the LLM fails)
  // Model folders; "" = model_dir(name) (core/model_dir.hpp): $OAD2D_MODEL_DIR/<name> or models/<name>.
  std::string text_model_dir;     // "detector-text"
  std::string visual_model_dir;   // "detector-visual"
  std::string m2t_dir;            // "m2t"
  std::string vqvae_dir;          // "vqvae"
  double window_s = 4.0;
  double stride_s = 2.0;
  double min_window_s = 1.0;
  double threshold = -1;          // < 0: the model's tuned threshold (0.5 for the LLM)
  LlmOptions llm;                 // backend / fallback "llm" only
  int few_shot = 8;               // LLM prompt examples (from the text model's training set)
  std::uint64_t few_shot_seed = 1;
  // Load the describer (VQ-VAE + M2T). "visual": words for the explanation (skipped when the
  // M2T model is absent); "text"/"llm": false means judge_descriptions() only.
  bool describe = true;
  // Weigh each window's conditions by the kinematic evidence of the motion (evidence.hpp): a
  // condition whose physical signature is absent loses its probability, and a fall the motion
  // shows by itself is raised whatever the words. Needs the motion (judge(features / joints),
  // or judge_descriptions with features).
  bool kinematic_check = true;
};

struct Verdict {
  std::string label;        // "normal" | "abnormal"; "" when not judged (error)
  std::string condition;    // one of the 12 condition classes; "" when normal
  std::string activity;     // most probable class (embedded backends; "" for the LLM)
  double p_abnormal = 0;    // NaN for the LLM
  double confidence = 0;    // probability of `label` (p_abnormal or 1 − p_abnormal); NaN for the LLM
  std::string explanation;  // plain words, citing descriptions and time spans
  // Embedded backends: the probabilities behind the verdict, parallel to class_names()
  // (classes.hpp); for a clip, those of its most abnormal window. Empty for the LLM.
  std::vector<double> probabilities;
  // Kinematic evidence (DetectorOptions::kinematic_check): for an abnormal verdict, what the
  // motion shows of its condition; for a normal one whose words alone said a condition, why
  // the motion contradicts it. "" when not checked.
  std::string evidence;
  std::string overruled_condition;  // the condition the words said and the motion contradicted
  // The condition (falling_down) comes from the motion's own evidence, a fall seen
  // (MotionEvidence::seen_fall), not from the words.
  bool raised_by_motion = false;
};

struct WindowVerdict {
  double start_s = 0, end_s = 0;
  std::string description;   // M2T sentence ("" when no describer was available)
  std::vector<int> tokens;   // VQ-VAE codes of the window (empty when not tokenised)
  // Words the describer kept out because the body only goes down in the window (its direction
  // guard, language/describer.hpp); empty when none were.
  std::vector<std::string> excluded_words;
  Verdict verdict;
  std::string backend;       // who answered this window
  std::string error;         // why the requested backend did not answer ("" = it did)
};

// A merged run of abnormal windows of one condition (verdict.hpp, merge_abnormal_spans).
struct AbnormalSpan {
  double start_s = 0, end_s = 0;
  std::string condition;
  std::size_t cited = 0;     // index of the window whose words the explanation cites
};

struct ClipVerdict {
  Verdict verdict;           // the most abnormal window's (verdict.hpp), with the clip's explanation
  std::vector<WindowVerdict> windows;
  std::vector<AbnormalSpan> abnormal_spans;
  double duration_s = 0;
  std::int64_t rows = 0;            // feature rows judged
  std::string backend_requested;
  std::string backend;              // who answered (the fallback's name if every window fell back,
                                    // "mixed" if some did)
  std::string error;                // non-empty: the clip could not be judged (label "")
  bool kinematic_check = false;     // the windows were weighed by kinematic evidence
  nlohmann::ordered_json models;    // name → {"dir", "version"/"crc32", ...}
};

class Detector {
 public:
  static Detector load(const DetectorOptions& options);
  Detector(Detector&&) noexcept;
  Detector& operator=(Detector&&) noexcept;
  ~Detector();

  const DetectorOptions& options() const;
  // The models loaded: name → {"dir", "file", "bytes", "crc32", ...} (also in every ClipVerdict).
  const nlohmann::ordered_json& models() const;

  // Features (T,263) at 20 fps.
  ClipVerdict judge(const motion::Features& features) const;
  // HumanML3D-22 joints at 20 fps (≥ 2 frames); features are computed first (and handed to
  // `features_out` when given, so that a caller who also stores them does not compute them a
  // second time). The kinematic check reads these joints, and their per-joint confidence when
  // present (a gait is not judged from feet that were out of view).
  ClipVerdict judge(const Motion& joints, motion::Features* features_out = nullptr) const;
  // Several motions at once: judge(joints, features_out) for each, with the windows of all of
  // them described in shared batches (the M2T decodes several people's windows together).
  // Outcome k equals judge(*requests[k].joints, ...) to float round-off. A motion that judge()
  // would refuse with an InputError gets the message in `input_error`; the others are judged.
  struct JudgeRequest {
    const Motion* joints = nullptr;
    motion::Features* features_out = nullptr;
  };
  struct JudgeOutcome {
    ClipVerdict verdict;
    std::string input_error;  // non-empty: not judged (judge() would have thrown this)
  };
  std::vector<JudgeOutcome> judge_many(const std::vector<JudgeRequest>& requests) const;
  // Descriptions already made (text / llm backends only; UsageError for "visual"): one
  // window per entry, times as given.
  struct TimedText {
    double start_s = 0, end_s = 0;
    std::string text;
  };
  // `features` (optional, the motion the descriptions were made from, 20 fps rows on the
  // descriptions' clock) lets the kinematic check run.
  ClipVerdict judge_descriptions(const std::vector<TimedText>& descriptions,
                                 const motion::Features* features = nullptr) const;

 private:
  struct Impl;
  explicit Detector(std::unique_ptr<Impl> impl);
  ClipVerdict judge_features(const motion::Features& features, const Motion* joints) const;
  std::vector<std::pair<std::int64_t, std::int64_t>> checked_plan(const motion::Features& features) const;
  std::unique_ptr<Impl> impl_;
};

// Window plan over `rows` feature rows (see above); InputError when rows < min_rows.
std::vector<std::pair<std::int64_t, std::int64_t>> plan_windows(std::int64_t rows, std::int64_t window_rows,
                                                                std::int64_t stride_rows, std::int64_t min_rows);


}  // namespace oad2d::detect
