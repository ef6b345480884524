#pragma once
// Kinematic evidence: what the body must do for a condition to be believed.
//
// The describer and the classifiers read motion as words; on real video, where lifted
// landmarks are noisier than any training motion, they put the words of a gesture ("yawns",
// "holds the lower back") on walking, standing or picking something up. Each of the 12
// conditions has a physical signature that a 3-D skeleton shows directly — a hand held at the
// head for a cough, behind the lower back for back pain; a fall is an upright body that ends
// low within seconds — so a condition whose signature is absent from a window is very
// unlikely whatever the words say. The detector multiplies such a condition's probability by
// EvidenceParams::missing_evidence_likelihood (0: the naive-Bayes update with
// P(no signature | condition) = 0) and renormalises — no condition is reported without its
// signature, whichever backend judged.
//
// Each condition's signature, in words, and every threshold it uses (with its unit and where
// its default came from) are tables in evidence.cpp: MotionEvidence::signatures() and
// evidence_param_table(). `oad2d evidence-params` prints both, and docs/detection.md
// ("Kinematic evidence") holds that output, checked by a test, so no number is retyped here.
// A model folder's meta.json may override thresholds under "evidence" (Detector::load).
//
// Heights are taken from the pelvis to the feet, so they do not depend on the trajectory
// model's estimate of the floor. When the motion carries per-joint confidences (analyze's
// lifted landmarks do), only what was seen counts: a wrist below `seen_confidence` (hidden
// behind the body, guessed by the tracker) is near nothing, and a fall's upright and down
// frames need the trunk seen.
//
//   oad2d::detect::MotionEvidence ev(joints);            // HumanML3D-22, 20 fps
//   auto c = ev.check("back_pain", 40, 120);             // rows [40, 120)
//   if (!c.supported) std::cout << c.finding << "\n";   // "no hand is held behind the lower back"
//
//   oad2d::detect::EvidenceParams p;                      // the defaults
//   p = oad2d::detect::evidence_params_from_json({{"head_reach_m", 0.3}}, p);
//   oad2d::detect::MotionEvidence strict(joints, p);
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "oad2d/core/motion.hpp"
#include "oad2d/motion/humanml3d_features.hpp"

namespace oad2d::detect {

// Every threshold of the kinematic checks. The defaults are the measured ones; their meaning
// and where each came from: evidence_param_table(). All fields are doubles (the table and the
// JSON override rely on it). "Seen" below: lifted confidence ≥ seen_confidence.
struct EvidenceParams {
  // A wrist held near a body part (distance from the nearer seen wrist).
  double head_reach_m = 0.35;   // metres from the head joint (face gestures, headache)
  double neck_reach_m = 0.25;   // metres from the neck or head joint (neck pain)
  double chest_reach_m = 0.30;  // metres from spine3 (chest pain)
  double back_reach_m = 0.30;   // metres from spine1 (back pain)
  double behind_m = 0.05;       // metres behind spine1, along the body's facing (back pain)
  double arms_out_m = 0.55;     // metres out to the side of spine3, both wrists (stretch)
  double brief_hold_s = 0.5;    // seconds a face gesture must last
  double held_hold_s = 1.5;     // seconds a held pose must last (headache, neck/chest/back pain, stretch, bend)
  double bend_deg = 25;         // degrees the trunk leans forward (nausea/vomiting)
  // The falling_down postures (pelvis heights above the lowest foot joint).
  double down_pelvis_m = 0.35;              // metres: below it the body is down
  double down_tilt_deg = 55;                // degrees from vertical: a tilted trunk ...
  double down_tilt_pelvis_m = 0.55;         // metres: ... is down with the pelvis below this
  double down_tilt_standing_fraction = 0.6; // × the person's standing pelvis height, where that is higher
  double standing_min_s = 0.5;              // seconds of upright frames needed to measure that height
  double down_knee_fraction = 0.5;          // × the standing knee height: both knees below it, trunk tilted, is down
  double standing_knee_m = 0.42;            // metres: the standing knee height when too little standing is seen
  double upright_pelvis_m = 0.65;           // metres: an upright frame has the pelvis above it ...
  double upright_tilt_deg = 35;             // degrees: ... and the trunk nearer vertical than this
  double fall_lookback_s = 3.0;             // seconds from an upright frame to a down one (falling_down)
  // A fall seen in the motion by itself (seen_fall).
  double seen_fall_descent_s = 0.5;  // seconds at most from the last upright frame to the first down one
  double low_pelvis_m = 0.5;         // metres: the pelvis stays below this ...
  double seen_fall_low_s = 1.0;      // seconds: ... for at least this long,
  double seen_fall_low_at_end_s = 0.3;  // seconds: ... or this long when the low stretch runs to the track's end
  // Staggering.
  double moving_speed_m_per_s = 0.15;  // metres per second, median smoothed pelvis speed
  double sway_deg = 3.75;              // degrees, robust spread of the detrended sideways lean
  double trend_s = 1.0;                // seconds, Gaussian sigma of the speed smoothing and the lean's trend
  // What counts as seen, when the motion has confidences.
  double seen_confidence = 0.5;    // lifted confidence (0–1) of a wrist, or mean of the trunk's / feet's joints
  double seen_fraction_min = 0.5;  // fraction (0–1) of the frames whose trunk / feet must be seen
  // A person's own resting posture: over a track this long, the posture of the median frame.
  double baseline_min_s = 20;      // seconds of track before a person has a baseline posture
  // Weighing: the likelihood of a condition's motion lacking its signature, relative to having it.
  double missing_evidence_likelihood = 0.0;  // ratio (0–1)
  // Raising: the falling_down probability the embedded backends give a window whose motion
  // shows a fall by itself (MotionEvidence::seen_fall; the detector's raise).
  double seen_fall_probability = 0.95;       // probability (0–1)

  bool operator==(const EvidenceParams& o) const;
  bool operator!=(const EvidenceParams& o) const { return !(*this == o); }
};

// One row per EvidenceParams field, in field order.
struct EvidenceParamInfo {
  const char* name;                // the field's name, also its JSON key
  double EvidenceParams::*field;
  const char* unit;                // "m", "s", "°", "m/s", "fraction", "ratio", "confidence"
  const char* meaning;             // what it limits, in words
  const char* source;              // where the default came from (measurement, commit)
};
const std::vector<EvidenceParamInfo>& evidence_param_table();

// Overrides from a JSON object {"name": number, ...} on top of `base`. InputError naming the
// key for an unknown name or a value that is not a number; InputError when j is no object.
EvidenceParams evidence_params_from_json(const nlohmann::json& j, EvidenceParams base = {});
// {"name": value, ...} of every field, in table order (evidence_params_from_json reads it back).
nlohmann::ordered_json evidence_params_json(const EvidenceParams& p);

// A signature description with each "{name}" replaced by the value of `p`'s field and its
// unit, followed by the name: "within {head_reach_m}" → "within 0.35 m (`head_reach_m`)".
// Error for an unknown name.
std::string render_evidence_text(const std::string& text, const EvidenceParams& p = {});
// What `oad2d evidence-params` prints: the signature table and the parameter table, as the
// Markdown docs/detection.md holds between its evidence-params markers, or as JSON
// {"signatures": [{"conditions", "signature"}], "params": [{"name", "default", "unit",
// "meaning", "source"}]}.
std::string evidence_params_markdown(const EvidenceParams& p = {});
nlohmann::ordered_json evidence_params_table_json(const EvidenceParams& p = {});

struct EvidenceCheck {
  bool checked = false;    // the condition has a signature (false: "supported" says nothing)
  bool supported = true;   // the signature is present in the rows asked about
  std::string finding;     // what the motion shows, in words, either way
};

class MotionEvidence {
 public:
  // HumanML3D-22 joint positions (Y up, metres); rows are frames at joints.fps (20 for the
  // detector, parallel to its feature rows). InputError for another skeleton.
  explicit MotionEvidence(const Motion& joints, const EvidenceParams& params = {});

  // The signature of `condition` (a class name of classes.hpp) over rows [begin, end), clipped
  // to the motion. Normal classes and unknown names: checked = false, supported = true.
  EvidenceCheck check(const std::string& condition, std::int64_t begin, std::int64_t end) const;

  // A fall the motion shows by itself, whatever the words: an upright frame, at most
  // seen_fall_descent_s later a down frame inside rows [begin, end) (the falling_down
  // signature's postures, trunk seen), then the pelvis below low_pelvis_m above the lowest foot
  // for ≥ seen_fall_low_s from there (rows past `end` count), the trunk seen in at least
  // seen_fraction_min of those frames. Synthetic pick-ups and tie-shoes reach "down" as fast,
  // but never stay low; a track that slid off its person is low unseen.
  struct SeenFall {
    bool found = false;
    std::int64_t down_row = -1;   // the first down frame
    double descent_s = 0;         // from the last upright frame to it
    double low_s = 0;             // how long the pelvis stays low from it
    std::string finding;          // in words, when found
  };
  SeenFall seen_fall(std::int64_t begin, std::int64_t end) const;

  std::int64_t frames() const { return static_cast<std::int64_t>(pelvis_height_.size()); }
  const EvidenceParams& params() const { return p_; }

  // The condition → signature table (evidence.cpp, beside classes.cpp's class list): check()
  // looks the condition up here. Several conditions may share a signature.
  struct Signature {
    const char* condition;  // a condition of classes.hpp
    // Rows already clipped to the motion; returns checked = true.
    EvidenceCheck (MotionEvidence::*check)(std::int64_t begin, std::int64_t end) const;
    const char* description;  // in words, "{name}" for each EvidenceParams field it uses
  };
  static const std::vector<Signature>& signatures();
  // The seen_fall rule in the same words.
  static const char* seen_fall_description();

 private:
  std::int64_t hold_frames(double seconds) const;  // frames in `seconds`, rounded up
  // The signatures (rows clipped).
  EvidenceCheck hand_to_face(std::int64_t begin, std::int64_t end) const;
  EvidenceCheck hand_to_head(std::int64_t begin, std::int64_t end) const;
  EvidenceCheck hand_to_neck(std::int64_t begin, std::int64_t end) const;
  EvidenceCheck hand_to_chest(std::int64_t begin, std::int64_t end) const;
  EvidenceCheck hand_to_back(std::int64_t begin, std::int64_t end) const;
  EvidenceCheck arms_raised(std::int64_t begin, std::int64_t end) const;
  EvidenceCheck trunk_bent(std::int64_t begin, std::int64_t end) const;
  EvidenceCheck fall(std::int64_t begin, std::int64_t end) const;
  EvidenceCheck swaying_gait(std::int64_t begin, std::int64_t end) const;
  // A wrist held within `radius` of a body part (`dist` per frame) for `hold_s`.
  EvidenceCheck reach(std::int64_t begin, std::int64_t end, const std::vector<double>& dist,
                      const std::vector<int>& side, double radius, double hold_s, const char* where) const;
  // The falling_down signature's postures (the trunk seen).
  // Down at frame t: lying, or (with `kneeling`) on the knees and hands. A fall seen by itself
  // must end lying (its low stretch is measured on the pelvis), so it asks without kneeling.
  bool down(std::int64_t t, bool kneeling) const;
  bool upright(std::int64_t t) const;
  // Robust spread (degrees) of the trunk's sideways lean over the seen frames of [begin, end),
  // its 1 s trend removed; nullopt when the trunk is seen in less than half of them.
  std::optional<double> trunk_sway_deg(std::int64_t begin, std::int64_t end) const;
  // A tilted trunk's "down" pelvis height for this person (EvidenceParams::down_tilt_*).
  double tilted_down_pelvis() const;
  // Median of `per_frame` over the upright() frames; `fallback` with under standing_min_s of them.
  double standing_median(const std::vector<double>& per_frame, double fallback) const;
  // True when the track is long enough to have a baseline and dist < radius in at least half
  // of its frames: then that hand pose is the person's rest, not a sign.
  bool resting_pose(const std::vector<double>& dist, double radius) const;

  EvidenceParams p_;
  double fps_ = motion::kMotionFps;
  // Per frame.
  std::vector<double> hand_head_, hand_neck_, hand_chest_, hand_back_;  // metres (the nearer wrist)
  std::vector<int> hand_head_side_, hand_neck_side_, hand_chest_side_, hand_back_side_;  // 0 left, 1 right
  std::vector<char> arms_up_;
  std::vector<double> trunk_forward_deg_, trunk_tilt_deg_, trunk_roll_deg_;
  std::vector<double> pelvis_height_;  // above the lowest foot joint, metres
  // A tilted trunk is down below this pelvis height: down_tilt_pelvis_m, or
  // down_tilt_standing_fraction × the person's standing pelvis height when the motion shows
  // ≥ standing_min_s of it and that is higher.
  double tilted_down_pelvis_ = 0;
  // A tilted trunk is also down on its knees (hands and knees, the way NTU RGB+D's performers
  // fall): the higher knee below down_knee_fraction × the person's standing knee height (the
  // median over the upright frames, or standing_knee_m).
  std::vector<double> knee_height_;  // the higher knee above the lowest foot joint, metres
  double kneeling_knee_ = 0;
  std::vector<double> pelvis_x_, pelvis_z_;
  std::vector<char> feet_seen_, trunk_seen_;  // all 1 when the motion has no confidences
};

// Re-weights class probabilities (parallel to class_names()) by the evidence of each
// condition over rows [begin, end): a condition without its signature is multiplied by
// evidence.params().missing_evidence_likelihood, then all are renormalised. When nothing is left (all the mass was
// on unsupported conditions), the normal classes share it equally: normal by elimination.
std::vector<double> weigh_by_evidence(const std::vector<double>& probabilities, const MotionEvidence& evidence,
                                      std::int64_t begin, std::int64_t end);

}  // namespace oad2d::detect
