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
// kMissingEvidenceLikelihood (0: the naive-Bayes update with P(no signature | condition) = 0)
// and renormalises — no condition is reported without its signature, whichever backend judged.
//
// Signatures and thresholds (measured on the synthetic corpus's true-class clips and on real
// video in docs/detection.md, "Kinematic evidence"):
//   sneeze_cough, yawn, blow_nose, fan_self
//                     a wrist within 0.35 m of the head joint for ≥ 0.5 s
//   headache          the same for ≥ 1.5 s (the hand is held, not brushed past)
//   neck_pain         a wrist within 0.25 m of the neck (or head) joint for ≥ 1.5 s
//   chest_pain        a wrist within 0.30 m of spine3 for ≥ 1.5 s
//   back_pain         a wrist within 0.30 m of spine1 and ≥ 5 cm behind it for ≥ 1.5 s
//   stretch_oneself   both wrists above the head, or both ≥ 0.55 m out to the side of spine3,
//                     for ≥ 1.5 s (a held pose: sitting down or reaching up passes through it)
//   nausea_vomiting   the trunk bent ≥ 25° forward for ≥ 1.5 s, the trunk seen (sitting down and
//                     standing up lean as far, for 0.75–1.4 s)
//   falling_down      a frame of the window where the body is down (pelvis < 0.35 m above the
//                     lowest foot joint, or trunk tilted > 55° with the pelvis < 0.55 m up, or
//                     below 0.6 × the person's standing pelvis height where that is higher)
//                     with an upright frame (pelvis > 0.65 m up, trunk < 35° from vertical)
//                     at most 3 s before it — a person found lying is not a fall seen
//   staggering        moving (median pelvis speed ≥ 0.15 m/s) with a swaying trunk: the robust
//                     spread (1.4826 × median absolute deviation) of its sideways lean, 1 s
//                     trend removed, ≥ 3.75°, over the frames where the trunk was seen (at
//                     least half the window); the feet seen (mean ankle/foot confidence ≥ 0.5,
//                     when the motion has confidences) in at least half the window: legs
//                     guessed below the frame's edge are no gait
// Heights are taken from the pelvis to the feet, so they do not depend on the trajectory
// model's estimate of the floor. When the motion carries per-joint confidences (analyze's
// lifted landmarks do), only what was seen counts: a wrist below confidence 0.5 (hidden behind
// the body, guessed by the tracker) is near nothing, and a fall's upright and down frames need
// the trunk seen.
//
//   oad2d::detect::MotionEvidence ev(joints);            // HumanML3D-22, 20 fps
//   auto c = ev.check("back_pain", 40, 120);             // rows [40, 120)
//   if (!c.supported) std::cout << c.finding << "\n";   // "no hand is held behind the lower back"
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "oad2d/core/motion.hpp"

namespace oad2d::detect {

// Likelihood of a condition's motion lacking its signature, relative to having it. On the
// synthetic corpus every signature is present in ≥ 99 % of its condition's clips whose generator
// always draws it (docs/detection.md). A soft ratio (0.02, then 0.005) was tried first: the
// calibrated text classifier's wrong conditions on real video (p 0.98–0.99) needed 0.005, and
// the visual baseline's (p ≥ 0.9999, uncalibrated) outweighed any ratio — so none.
constexpr double kMissingEvidenceLikelihood = 0.0;

struct EvidenceCheck {
  bool checked = false;    // the condition has a signature (false: "supported" says nothing)
  bool supported = true;   // the signature is present in the rows asked about
  std::string finding;     // what the motion shows, in words, either way
};

class MotionEvidence {
 public:
  // HumanML3D-22 joint positions (Y up, metres); rows are frames at joints.fps (20 for the
  // detector, parallel to its feature rows). InputError for another skeleton.
  explicit MotionEvidence(const Motion& joints);

  // The signature of `condition` (a class name of classes.hpp) over rows [begin, end), clipped
  // to the motion. Normal classes and unknown names: checked = false, supported = true.
  EvidenceCheck check(const std::string& condition, std::int64_t begin, std::int64_t end) const;

  // A fall the motion shows by itself, whatever the words: an upright frame, at most 0.5 s
  // later a down frame inside rows [begin, end) (the falling_down signature's postures, trunk
  // seen), then the pelvis below 0.5 m above the lowest foot for ≥ 1 s from there (rows past
  // `end` count), the trunk seen in at least half of those frames. Synthetic pick-ups and
  // tie-shoes reach "down" as fast, but never stay low; a track that slid off its person is
  // low unseen.
  struct SeenFall {
    bool found = false;
    std::int64_t down_row = -1;   // the first down frame
    double descent_s = 0;         // from the last upright frame to it
    double low_s = 0;             // how long the pelvis stays low from it
    std::string finding;          // in words, when found
  };
  SeenFall seen_fall(std::int64_t begin, std::int64_t end) const;

  std::int64_t frames() const { return static_cast<std::int64_t>(pelvis_height_.size()); }

 private:
  std::int64_t hold_frames(double seconds) const;  // frames in `seconds`, rounded up
  // The falling_down signature's postures (the trunk seen).
  bool down(std::int64_t t) const;
  bool upright(std::int64_t t) const;
  // Robust spread (degrees) of the trunk's sideways lean over the seen frames of [begin, end),
  // its 1 s trend removed; nullopt when the trunk is seen in less than half of them.
  std::optional<double> trunk_sway_deg(std::int64_t begin, std::int64_t end) const;

  double fps_ = 20;
  // Per frame.
  std::vector<double> hand_head_, hand_neck_, hand_chest_, hand_back_;  // metres (the nearer wrist)
  std::vector<int> hand_head_side_, hand_neck_side_, hand_chest_side_, hand_back_side_;  // 0 left, 1 right
  std::vector<char> arms_up_;
  std::vector<double> trunk_forward_deg_, trunk_tilt_deg_, trunk_roll_deg_;
  std::vector<double> pelvis_height_;  // above the lowest foot joint, metres
  // A tilted trunk is down below this pelvis height: 0.55 m, or 0.6 × the person's standing
  // pelvis height when the motion shows ≥ 0.5 s of it and that is higher.
  double tilted_down_pelvis_ = 0.55;
  std::vector<double> pelvis_x_, pelvis_z_;
  std::vector<char> feet_seen_, trunk_seen_;  // all 1 when the motion has no confidences
};

// Re-weights class probabilities (parallel to class_names()) by the evidence of each
// condition over rows [begin, end): a condition without its signature is multiplied by
// kMissingEvidenceLikelihood, then all are renormalised. When nothing is left (all the mass was
// on unsupported conditions), the normal classes share it equally: normal by elimination.
std::vector<double> weigh_by_evidence(const std::vector<double>& probabilities, const MotionEvidence& evidence,
                                      std::int64_t begin, std::int64_t end);

}  // namespace oad2d::detect
