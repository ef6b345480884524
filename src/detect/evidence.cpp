#include "oad2d/detect/evidence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "oad2d/core/error.hpp"
#include "oad2d/detect/classes.hpp"
#include "oad2d/detect/explain.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/motion/humanml3d_kinematics.hpp"
#include "oad2d/skeleton/joint_sets.hpp"

namespace oad2d::detect {
namespace {

constexpr int kJ = skeleton::kHumanML3DJoints;
// HumanML3D-22 joint indices (DESIGN.md joint order).
constexpr int kPelvis = 0, kLHip = 1, kRHip = 2, kSpine1 = 3, kLKnee = 4, kRKnee = 5, kLAnkle = 7, kRAnkle = 8, kSpine3 = 9, kLFoot = 10,
              kRFoot = 11, kNeck = 12, kHead = 15, kLShoulder = 16, kRShoulder = 17, kLWrist = 20, kRWrist = 21;
constexpr double kPi = 3.14159265358979323846;

// The thresholds are EvidenceParams fields (evidence_param_table, below, says where each
// default came from). The joints whose mean confidence says the trunk was seen:
constexpr int kTrunk[] = {kPelvis, kLHip, kRHip, kSpine1, kSpine3, kNeck, kLShoulder, kRShoulder};

using V3 = Eigen::Vector3d;

V3 at(const Motion& m, std::int64_t t, int j) {
  const float* p = m.joint(t, j);
  return V3(p[0], p[1], p[2]);
}

const char* side_word(int s) { return s == 0 ? "left" : "right"; }

std::string seconds(double s) { return format_seconds(s) + " s"; }

// A parameter's value as the tables print it: shortest form, "3" for 3.0.
std::string number(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

// Zero-phase Gaussian smoothing, renormalised at the ends.
std::vector<double> smooth(const std::vector<double>& x, double sigma) {
  return motion::hml3d::gaussian_filter1d_renormalized(x, static_cast<std::int64_t>(x.size()), 1, sigma);
}

// The element at size/2 of the sorted values (the upper median for an even count); v non-empty.
double upper_median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Longest run of frames in [a, b) where pred holds, and the frame it starts at.
template <class Pred>
std::pair<std::int64_t, std::int64_t> longest_run(std::int64_t a, std::int64_t b, Pred pred) {
  std::int64_t best = 0, best_start = a, cur = 0;
  for (std::int64_t t = a; t < b; ++t) {
    cur = pred(t) ? cur + 1 : 0;
    if (cur > best) best = cur, best_start = t - cur + 1;
  }
  return {best, best_start};
}

}  // namespace

MotionEvidence::MotionEvidence(const Motion& m, const EvidenceParams& params) : p_(params) {
  if (m.num_joints != kJ || (!m.joint_set.empty() && m.joint_set != "humanml3d22"))
    throw InputError("kinematic evidence needs HumanML3D-22 joints, got " + std::to_string(m.num_joints) + " joints (" +
                     (m.joint_set.empty() ? std::string("no joint set") : m.joint_set) + ")");
  fps_ = m.fps > 0 ? m.fps : motion::kMotionFps;
  const std::int64_t T = m.frames();
  for (auto* v : {&hand_head_, &hand_neck_, &hand_chest_, &hand_back_, &trunk_forward_deg_, &trunk_tilt_deg_,
                  &trunk_roll_deg_, &pelvis_height_, &knee_height_, &pelvis_x_, &pelvis_z_})
    v->resize(T);
  for (auto* v : {&hand_head_side_, &hand_neck_side_, &hand_chest_side_, &hand_back_side_}) v->resize(T);
  arms_up_.resize(T);
  feet_seen_.assign(T, 1);
  trunk_seen_.assign(T, 1);
  const bool has_confidence = static_cast<std::int64_t>(m.confidence.size()) == T * kJ;
  const V3 up(0, 1, 0);
  for (std::int64_t t = 0; t < T; ++t) {
    // The body's facing, as HumanML3D defines it: up × (right − left) of hips and shoulders.
    const V3 across = (at(m, t, kRHip) - at(m, t, kLHip)) + (at(m, t, kRShoulder) - at(m, t, kLShoulder));
    V3 fwd = up.cross(across);
    fwd.y() = 0;
    fwd = fwd.norm() > 1e-9 ? V3(fwd.normalized()) : V3(0, 0, 1);
    const V3 lateral = fwd.cross(up);
    const V3 wrist[2] = {at(m, t, kLWrist), at(m, t, kRWrist)};
    const V3 head = at(m, t, kHead), neck = at(m, t, kNeck), spine3 = at(m, t, kSpine3), spine1 = at(m, t, kSpine1);
    // A wrist the lifting only guessed (hidden behind the body, out of frame) is nowhere.
    const bool wrist_seen[2] = {!has_confidence || m.confidence[t * kJ + kLWrist] >= p_.seen_confidence,
                                !has_confidence || m.confidence[t * kJ + kRWrist] >= p_.seen_confidence};
    auto nearest = [&](auto dist, double& d, int& side) {
      d = std::numeric_limits<double>::infinity();
      side = 0;
      for (int s = 0; s < 2; ++s) {
        if (!wrist_seen[s]) continue;
        const double x = dist(wrist[s]);
        if (x < d) d = x, side = s;
      }
    };
    nearest([&](const V3& w) { return (w - head).norm(); }, hand_head_[t], hand_head_side_[t]);
    nearest([&](const V3& w) { return std::min((w - neck).norm(), (w - head).norm()); }, hand_neck_[t], hand_neck_side_[t]);
    nearest([&](const V3& w) { return (w - spine3).norm(); }, hand_chest_[t], hand_chest_side_[t]);
    nearest(
        [&](const V3& w) {
          const V3 rel = w - spine1;
          return rel.dot(fwd) < -p_.behind_m ? rel.norm() : std::numeric_limits<double>::infinity();
        },
        hand_back_[t], hand_back_side_[t]);
    const bool overhead = wrist_seen[0] && wrist_seen[1] && wrist[0].y() > head.y() && wrist[1].y() > head.y();
    const bool spread = wrist_seen[0] && wrist_seen[1] && std::abs((wrist[0] - spine3).dot(lateral)) >= p_.arms_out_m &&
                        std::abs((wrist[1] - spine3).dot(lateral)) >= p_.arms_out_m;
    arms_up_[t] = overhead || spread;
    const V3 pelvis = at(m, t, kPelvis);
    const V3 trunk = neck - pelvis;
    const double n = std::max(trunk.norm(), 1e-9);
    trunk_tilt_deg_[t] = std::acos(std::clamp(trunk.y() / n, -1.0, 1.0)) * 180 / kPi;
    trunk_forward_deg_[t] = std::asin(std::clamp(trunk.dot(fwd) / n, -1.0, 1.0)) * 180 / kPi;
    trunk_roll_deg_[t] = std::asin(std::clamp(trunk.dot(lateral) / n, -1.0, 1.0)) * 180 / kPi;
    double lowest_foot = std::numeric_limits<double>::infinity();
    for (int j : {kLAnkle, kRAnkle, kLFoot, kRFoot}) lowest_foot = std::min(lowest_foot, at(m, t, j).y());
    pelvis_height_[t] = pelvis.y() - lowest_foot;
    knee_height_[t] = std::max(at(m, t, kLKnee).y(), at(m, t, kRKnee).y()) - lowest_foot;
    if (has_confidence) {
      double c = 0;
      for (int j : {kLAnkle, kRAnkle, kLFoot, kRFoot}) c += m.confidence[t * kJ + j];
      feet_seen_[t] = c / 4 >= p_.seen_confidence;
      double k = 0;
      for (int j : kTrunk) k += m.confidence[t * kJ + j];
      trunk_seen_[t] = k / std::size(kTrunk) >= p_.seen_confidence;
    }
    pelvis_x_[t] = pelvis.x();
    pelvis_z_[t] = pelvis.z();
  }
  tilted_down_pelvis_ = tilted_down_pelvis();
  kneeling_knee_ = p_.down_knee_fraction * standing_median(knee_height_, p_.standing_knee_m);
}

bool MotionEvidence::resting_pose(const std::vector<double>& dist, double radius) const {
  const std::int64_t T = frames();
  if (T == 0 || static_cast<double>(T) < p_.baseline_min_s * fps_) return false;
  const auto near = std::count_if(dist.begin(), dist.end(), [&](double d) { return d < radius; });
  return 2 * near >= T;
}

double MotionEvidence::standing_median(const std::vector<double>& per_frame, double fallback) const {
  std::vector<double> standing;
  for (std::size_t t = 0; t < per_frame.size(); ++t)
    if (upright(static_cast<std::int64_t>(t))) standing.push_back(per_frame[t]);
  if (static_cast<double>(standing.size()) < p_.standing_min_s * fps_) return fallback;
  return upper_median(std::move(standing));
}

double MotionEvidence::tilted_down_pelvis() const {
  // The person's own standing pelvis height: the median over seen upright-trunk frames. Lifted
  // skeletons differ in scale and in how they fold the legs of a lying body (on UP-Fall's high
  // view the feet stay 0.75 m under a horizontal trunk, against 1.3 m standing).
  std::vector<double> standing;
  for (std::size_t t = 0; t < pelvis_height_.size(); ++t)
    if (trunk_seen_[t] && trunk_tilt_deg_[t] < p_.upright_tilt_deg) standing.push_back(pelvis_height_[t]);
  if (static_cast<double>(standing.size()) < p_.standing_min_s * fps_) return p_.down_tilt_pelvis_m;
  return std::max(p_.down_tilt_pelvis_m, p_.down_tilt_standing_fraction * upper_median(std::move(standing)));
}

std::optional<double> MotionEvidence::trunk_sway_deg(std::int64_t begin, std::int64_t end) const {
  // Only frames whose trunk was seen count: bridged or guessed frames are interpolations, and
  // the sway they show is the lifting's, not the person's.
  const auto n = static_cast<std::size_t>(end - begin);
  std::vector<double> seen(n), weighted(n);
  std::size_t seen_count = 0;
  for (std::size_t k = 0; k < n; ++k) {
    seen[k] = trunk_seen_[begin + k] ? 1.0 : 0.0;
    weighted[k] = seen[k] * trunk_roll_deg_[begin + k];
    seen_count += trunk_seen_[begin + k] ? 1 : 0;
  }
  if (static_cast<double>(seen_count) < p_.seen_fraction_min * static_cast<double>(n) || seen_count < 3)
    return std::nullopt;
  // The trend over seen frames only: the ratio of two renormalised Gaussians is the
  // seen-weighted Gaussian mean.
  const double sigma = p_.trend_s * fps_;
  const auto trend_num = smooth(weighted, sigma), trend_den = smooth(seen, sigma);
  std::vector<double> detrended;
  for (std::size_t k = 0; k < n; ++k)
    if (seen[k] > 0 && trend_den[k] > 1e-9) detrended.push_back(trunk_roll_deg_[begin + k] - trend_num[k] / trend_den[k]);
  if (detrended.size() < 3) return std::nullopt;
  // A robust spread (1.4826 × MAD, the standard deviation for Gaussian noise): a sustained
  // sway keeps it high (a sine of amplitude A gives 1.05 A, its standard deviation 0.71 A),
  // while a few glitch frames (a pose latching onto a passer-by) that would inflate a standard
  // deviation leave it alone.
  const double centre = upper_median(detrended);
  for (double& d : detrended) d = std::abs(d - centre);
  return 1.4826 * upper_median(std::move(detrended));
}

std::int64_t MotionEvidence::hold_frames(double s) const { return static_cast<std::int64_t>(std::ceil(s * fps_ - 1e-9)); }

bool MotionEvidence::down(std::int64_t t, bool kneeling) const {
  // Only frames whose trunk was seen: a track that slid onto a bush or a post gives a "body"
  // lying at any angle.
  if (!trunk_seen_[t]) return false;
  return pelvis_height_[t] < p_.down_pelvis_m ||
         (trunk_tilt_deg_[t] > p_.down_tilt_deg &&
          (pelvis_height_[t] < tilted_down_pelvis_ || (kneeling && knee_height_[t] < kneeling_knee_)));
}

bool MotionEvidence::upright(std::int64_t t) const {
  return trunk_seen_[t] && pelvis_height_[t] > p_.upright_pelvis_m && trunk_tilt_deg_[t] < p_.upright_tilt_deg;
}

MotionEvidence::SeenFall MotionEvidence::seen_fall(std::int64_t begin, std::int64_t end) const {
  SeenFall f;
  const std::int64_t T = frames();
  begin = std::clamp<std::int64_t>(begin, 0, T);
  end = std::clamp<std::int64_t>(end, begin, T);
  const std::int64_t descent = hold_frames(p_.seen_fall_descent_s), low_needed = hold_frames(p_.seen_fall_low_s);
  std::int64_t last_up = -1;
  for (std::int64_t t = std::max<std::int64_t>(0, begin - descent); t < end; ++t) {
    if (upright(t)) last_up = t;
    if (t < begin || !down(t, false) || last_up < 0 || t - last_up > descent) continue;
    std::int64_t e = t, seen = 0;
    for (; e < T && pelvis_height_[e] < p_.low_pelvis_m; ++e) seen += trunk_seen_[e] ? 1 : 0;
    // A track that ends while the body is still down (the clip ends, the person leaves the
    // frame on the floor) cannot show the full second down; what it shows counts.
    const std::int64_t needed = e >= T ? std::min(low_needed, hold_frames(p_.seen_fall_low_at_end_s)) : low_needed;
    if (e - t >= needed && static_cast<double>(seen) >= p_.seen_fraction_min * static_cast<double>(e - t)) {
      f.found = true;
      f.down_row = t;
      f.descent_s = (t - last_up) / fps_;
      f.low_s = (e - t) / fps_;
      char b[200];
      std::snprintf(b, sizeof b, "the body drops from upright to the floor in %.2f s and stays down %s%s", f.descent_s,
                    seconds(f.low_s).c_str(), e >= T ? ", to the end of the track" : "");
      f.finding = b;
      return f;
    }
    last_up = -1;  // this drop did not stay down: a new one needs a new upright frame
    t = std::max(t, e - 1);
  }
  return f;
}

// The condition → signature table, in classes.cpp's condition order. The descriptions are
// what `oad2d evidence-params` prints and docs/detection.md shows; keep them in step with
// the member functions they name.
const std::vector<MotionEvidence::Signature>& MotionEvidence::signatures() {
  static const char* const kFace =
      "a wrist within {head_reach_m} of the head joint for ≥ {brief_hold_s} (for every hand pose: not one held in half "
      "the frames of a track of ≥ {baseline_min_s}, the person's rest)";
  static const std::vector<Signature> table = {
      {"sneeze_cough", &MotionEvidence::hand_to_face, kFace},
      {"yawn", &MotionEvidence::hand_to_face, kFace},
      {"blow_nose", &MotionEvidence::hand_to_face, kFace},
      {"fan_self", &MotionEvidence::hand_to_face, kFace},
      {"headache", &MotionEvidence::hand_to_head,
       "a wrist within {head_reach_m} of the head joint for ≥ {held_hold_s} (the hand is held, not brushed past)"},
      {"neck_pain", &MotionEvidence::hand_to_neck, "a wrist within {neck_reach_m} of the neck or head joint for ≥ {held_hold_s}"},
      {"chest_pain", &MotionEvidence::hand_to_chest, "a wrist within {chest_reach_m} of spine3 for ≥ {held_hold_s}"},
      {"back_pain", &MotionEvidence::hand_to_back,
       "a wrist within {back_reach_m} of spine1 and ≥ {behind_m} behind it for ≥ {held_hold_s}"},
      {"stretch_oneself", &MotionEvidence::arms_raised,
       "both wrists above the head, or both ≥ {arms_out_m} out to the side of spine3, for ≥ {held_hold_s} (a held pose: "
       "sitting down or reaching up passes through it)"},
      {"nausea_vomiting", &MotionEvidence::trunk_bent,
       "the trunk bent ≥ {bend_deg} forward for ≥ {held_hold_s}, in frames where the trunk was seen (sitting down and "
       "standing up lean as far, but for less time)"},
      {"falling_down", &MotionEvidence::fall,
       "a frame of the window where the body is down (pelvis < {down_pelvis_m} above the lowest foot joint, or the trunk "
       "tilted > {down_tilt_deg} from vertical with the pelvis < {down_tilt_pelvis_m} up, or below "
       "{down_tilt_standing_fraction} × the person's standing pelvis height, the median over ≥ {standing_min_s} of "
       "upright-trunk frames, where that is higher, or with both knees below {down_knee_fraction} × the person's "
       "standing knee height, {standing_knee_m} when too little standing is seen: on the knees and hands) with an "
       "upright frame (pelvis > {upright_pelvis_m} up, trunk < "
       "{upright_tilt_deg} from vertical) at most {fall_lookback_s} before it, both with the trunk seen: a person found "
       "lying is not a fall seen"},
      {"staggering", &MotionEvidence::swaying_gait,
       "moving (median pelvis speed ≥ {moving_speed_m_per_s}, the path smoothed by a Gaussian of σ {trend_s}) with a "
       "swaying trunk: the robust spread (1.4826 × median absolute deviation) of its sideways lean, its trend (σ "
       "{trend_s}) removed, "
       "≥ {sway_deg} over the frames where the trunk was seen (at least {seen_fraction_min} of the window); the feet seen "
       "in at least {seen_fraction_min} of the window (legs guessed below the frame's edge are no gait)"},
  };
  return table;
}

const char* MotionEvidence::seen_fall_description() {
  return "an upright frame, at most {seen_fall_descent_s} later a down frame inside the window (the falling_down "
         "postures, trunk seen), then the pelvis below {low_pelvis_m} above the lowest foot for ≥ {seen_fall_low_s} (≥ "
         "{seen_fall_low_at_end_s} when that runs to the end of the track) from "
         "there (frames after the window count), the trunk seen in at least {seen_fraction_min} of those frames";
}

EvidenceCheck MotionEvidence::check(const std::string& condition, std::int64_t begin, std::int64_t end) const {
  const std::int64_t T = frames();
  begin = std::clamp<std::int64_t>(begin, 0, T);
  end = std::clamp<std::int64_t>(end, begin, T);
  if (!is_condition(condition)) return {};
  for (const auto& s : signatures())
    if (condition == s.condition) return (this->*s.check)(begin, end);
  return {};  // a condition without a signature here
}

EvidenceCheck MotionEvidence::reach(std::int64_t begin, std::int64_t end, const std::vector<double>& dist,
                                    const std::vector<int>& side, double radius, double hold_s, const char* where) const {
  EvidenceCheck c;
  c.checked = true;
  const auto [run, start] = longest_run(begin, end, [&](std::int64_t t) { return dist[t] < radius; });
  c.supported = run >= hold_frames(hold_s);
  if (c.supported && resting_pose(dist, radius)) {
    c.supported = false;
    c.finding = std::string("a hand is held ") + where + " in at least half of the person's " +
                seconds(static_cast<double>(frames()) / fps_) + ": their resting posture, not a sign";
    return c;
  }
  if (c.supported)
    c.finding = std::string("the ") + side_word(side[start]) + " hand is held " + where + " for " + seconds(run / fps_);
  else if (run > 0)
    c.finding = std::string("a hand comes ") + where + " for " + seconds(run / fps_) + " only";
  else
    c.finding = std::string("no hand comes ") + where;
  return c;
}

EvidenceCheck MotionEvidence::hand_to_face(std::int64_t begin, std::int64_t end) const {
  return reach(begin, end, hand_head_, hand_head_side_, p_.head_reach_m, p_.brief_hold_s, "to the face");
}

EvidenceCheck MotionEvidence::hand_to_head(std::int64_t begin, std::int64_t end) const {
  return reach(begin, end, hand_head_, hand_head_side_, p_.head_reach_m, p_.held_hold_s, "to the head");
}

EvidenceCheck MotionEvidence::hand_to_neck(std::int64_t begin, std::int64_t end) const {
  return reach(begin, end, hand_neck_, hand_neck_side_, p_.neck_reach_m, p_.held_hold_s, "to the neck");
}

EvidenceCheck MotionEvidence::hand_to_chest(std::int64_t begin, std::int64_t end) const {
  return reach(begin, end, hand_chest_, hand_chest_side_, p_.chest_reach_m, p_.held_hold_s, "to the chest");
}

EvidenceCheck MotionEvidence::hand_to_back(std::int64_t begin, std::int64_t end) const {
  return reach(begin, end, hand_back_, hand_back_side_, p_.back_reach_m, p_.held_hold_s, "behind the lower back");
}

EvidenceCheck MotionEvidence::arms_raised(std::int64_t begin, std::int64_t end) const {
  EvidenceCheck c;
  c.checked = true;
  const auto [run, start] = longest_run(begin, end, [&](std::int64_t t) { return arms_up_[t] != 0; });
  c.supported = run >= hold_frames(p_.held_hold_s);
  c.finding = run > 0 ? "both arms are raised or spread for " + seconds(run / fps_) + (c.supported ? "" : " only")
                      : std::string("the arms are never both raised or spread");
  return c;
}

EvidenceCheck MotionEvidence::trunk_bent(std::int64_t begin, std::int64_t end) const {
  EvidenceCheck c;
  c.checked = true;
  // Only frames whose trunk was seen: a track left on a bush or a rock "bends" at any angle.
  const auto [run, start] =
      longest_run(begin, end, [&](std::int64_t t) { return trunk_seen_[t] && trunk_forward_deg_[t] >= p_.bend_deg; });
  c.supported = run >= hold_frames(p_.held_hold_s);
  double most = -90;
  std::int64_t seen = 0;
  for (std::int64_t t = begin; t < end; ++t)
    if (trunk_seen_[t]) most = std::max(most, trunk_forward_deg_[t]), ++seen;
  if (!c.supported && static_cast<double>(seen) < p_.seen_fraction_min * static_cast<double>(end - begin)) {
    c.finding = "the trunk is hidden or guessed for most of the window, so there is no bend to judge";
    return c;
  }
  char b[200];
  if (run > 0)
    std::snprintf(b, sizeof b, "the trunk bends forward (up to %.0f°) for %s%s", most, seconds(run / fps_).c_str(),
                  c.supported ? "" : " only");
  else
    std::snprintf(b, sizeof b, "the trunk never bends forward (at most %.0f°)", most);
  c.finding = b;
  return c;
}

EvidenceCheck MotionEvidence::fall(std::int64_t begin, std::int64_t end) const {
  EvidenceCheck c;
  c.checked = true;
  c.supported = false;
  const std::int64_t look = hold_frames(p_.fall_lookback_s);
  std::int64_t last_up = -1;  // the latest upright frame before t (any time before `begin` too)
  for (std::int64_t t = std::max<std::int64_t>(0, begin - look); t < begin; ++t)
    if (upright(t)) last_up = t;
  bool any_down = false;
  for (std::int64_t t = begin; t < end && !c.supported; ++t) {
    if (down(t, true)) {
      any_down = true;
      if (last_up >= 0 && t - last_up <= look) {
        c.supported = true;
        char b[200];
        if (pelvis_height_[t] < 0.05)  // only the wording: "as low as the feet"
          std::snprintf(b, sizeof b, "the body goes from upright to the floor in %.1f s (the pelvis as low as the feet)",
                        (t - last_up) / fps_);
        else
          std::snprintf(b, sizeof b, "the body goes from upright to the floor in %.1f s (the pelvis %.2f m above the feet)",
                        (t - last_up) / fps_, pelvis_height_[t]);
        c.finding = b;
      }
    } else if (upright(t)) {
      last_up = t;
    }
  }
  if (!c.supported)
    c.finding = any_down ? "the body is already low, with no upright frame in the " + number(p_.fall_lookback_s) +
                               " s before: lying, not a fall seen"
                         : "the body never gets down to the floor";
  return c;
}

EvidenceCheck MotionEvidence::swaying_gait(std::int64_t begin, std::int64_t end) const {
  EvidenceCheck c;
  c.checked = true;
  if (end - begin < 3) {
    c.supported = false;
    c.finding = "too short to see a gait";
    return c;
  }
  std::int64_t seen = 0;
  for (std::int64_t t = begin; t < end; ++t) seen += feet_seen_[t] ? 1 : 0;
  if (static_cast<double>(seen) < p_.seen_fraction_min * static_cast<double>(end - begin)) {
    c.supported = false;
    c.finding = "the feet are out of view or hidden for most of the window, so there is no gait to judge";
    return c;
  }
  const double sigma = p_.trend_s * fps_;
  const auto sx = smooth(std::vector<double>(pelvis_x_.begin() + begin, pelvis_x_.begin() + end), sigma);
  const auto sz = smooth(std::vector<double>(pelvis_z_.begin() + begin, pelvis_z_.begin() + end), sigma);
  std::vector<double> speed;
  for (std::size_t t = 1; t < sx.size(); ++t) speed.push_back(std::hypot(sx[t] - sx[t - 1], sz[t] - sz[t - 1]) * fps_);
  const double median_speed = upper_median(std::move(speed));
  const auto sway = trunk_sway_deg(begin, end);
  if (!sway) {
    c.supported = false;
    c.finding = "the trunk is hidden or guessed for most of the window, so there is no sway to judge";
    return c;
  }
  c.supported = median_speed >= p_.moving_speed_m_per_s && *sway >= p_.sway_deg;
  char b[200];
  std::snprintf(b, sizeof b, "%s at %.2f m/s, the trunk swaying %.1f° sideways",
                median_speed >= p_.moving_speed_m_per_s ? "moving" : "standing still", median_speed, *sway);
  c.finding = b;
  return c;
}

std::vector<double> weigh_by_evidence(const std::vector<double>& p, const MotionEvidence& evidence, std::int64_t begin,
                                      std::int64_t end) {
  const auto& cls = all_classes();
  if (p.size() != cls.size())
    throw Error("weigh_by_evidence: " + std::to_string(p.size()) + " probabilities for " + std::to_string(cls.size()) +
                " classes");
  std::vector<double> out = p;
  double sum = 0;
  for (std::size_t i = 0; i < cls.size(); ++i) {
    if (cls[i].abnormal) {
      const EvidenceCheck c = evidence.check(cls[i].name, begin, end);
      if (c.checked && !c.supported) out[i] *= evidence.params().missing_evidence_likelihood;
    }
    sum += out[i];
  }
  if (sum > 0) {
    for (double& x : out) x /= sum;
    return out;
  }
  std::size_t normal = 0;
  for (const auto& c : cls) normal += c.abnormal ? 0 : 1;
  for (std::size_t i = 0; i < cls.size(); ++i) out[i] = cls[i].abnormal ? 0.0 : 1.0 / normal;
  return out;
}

// ---- Parameters ----------------------------------------------------------------------------

bool EvidenceParams::operator==(const EvidenceParams& o) const {
  for (const auto& i : evidence_param_table())
    if (!(this->*i.field == o.*i.field)) return false;
  return true;
}

namespace {

using P = EvidenceParams;
// Provenance: the commits that set or last changed each default (git log -p --follow
// src/detect/evidence.cpp) and the measurements docs/detection.md reports for them. "Corpus":
// the main segments of the 2 000 seed-1 synthetic clips (71–72 per class).
const char* const kHandGoal =
    "corpus: the generator's hand goal plus a margin; signature in 1.00 of the condition's clips, walking shows none of "
    "the hand signatures (0 of 71) (0adb401)";
const char* const kFallPosture =
    "corpus, with a margin: fall signature in 1.00 of the falls, 0 / 71 sit-down and walking clips, 34 % / 47 % of "
    "pick-up / tie-shoe clips (a deep squat is down; the check only lowers a condition) (0adb401)";
const std::vector<EvidenceParamInfo> kParamTable = {
    {"head_reach_m", &P::head_reach_m, "m", "a wrist this near the head joint is at the face or head",
     "corpus: the generator's face and head hand goals plus a margin; face signature in 0.83–1.00 of the face "
     "conditions' clips (a cough / yawn cover is drawn in 85 % / 80 % of them), headache's in 1.00; walking shows none "
     "of the hand signatures (0 of 71) (0adb401)"},
    {"neck_reach_m", &P::neck_reach_m, "m", "a wrist this near the neck (or head) joint is at the neck", kHandGoal},
    {"chest_reach_m", &P::chest_reach_m, "m", "a wrist this near spine3 is at the chest", kHandGoal},
    {"back_reach_m", &P::back_reach_m, "m", "a wrist this near spine1 (and behind it) is at the lower back",
     "corpus: back-pain hand goal spine1 + (±0.13, −0.05, −0.13) m plus a margin (0adb401)"},
    {"behind_m", &P::behind_m, "m", "how far behind spine1, along the body's facing, a wrist at the lower back is",
     "corpus: the back-pain hand goal spine1 + (±0.13, −0.05, −0.13) m, with a margin (0adb401)"},
    {"arms_out_m", &P::arms_out_m, "m", "both wrists this far out to the side of spine3 are spread (stretch)",
     "corpus, with a margin: stretch signature in 1.00 of its clips (0adb401)"},
    {"brief_hold_s", &P::brief_hold_s, "s", "how long a face gesture (cough, yawn, blow nose, fan self) must last",
     "corpus: face signature in 0.89 / 0.83 / 1.00 / 0.99 of those conditions' clips, the cover being drawn in 85 % / "
     "80 % of cough / yawn clips (0adb401)"},
    {"held_hold_s", &P::held_hold_s, "s",
     "how long a held pose (headache, neck, chest, back pain, stretch, forward bend) must last",
     "0adb401 for the hand poses; stretch and bend raised from 0.5 s: their 5th percentiles are 2.3 s and 3.6 s, while "
     "sitting down and standing up lean as far for 0.75–1.4 s (8b0a84b)"},
    {"bend_deg", &P::bend_deg, "°", "forward lean of the trunk (pelvis → neck) that is a vomiting bend",
     "corpus, with a margin: bend signature in 1.00 of the vomiting clips (0adb401)"},
    {"down_pelvis_m", &P::down_pelvis_m, "m", "pelvis height above the lowest foot joint below which the body is down",
     kFallPosture},
    {"down_tilt_deg", &P::down_tilt_deg, "°", "trunk tilt from vertical beyond which a low trunk is lying",
     kFallPosture},
    {"down_tilt_pelvis_m", &P::down_tilt_pelvis_m, "m", "a tilted trunk is down with the pelvis below this height",
     kFallPosture},
    {"down_tilt_standing_fraction", &P::down_tilt_standing_fraction, "fraction",
     "... or below this fraction of the person's own standing pelvis height, where that is higher",
     "UP-Fall high view: a lying body with the feet 0.75 m under the trunk, 1.3 m standing; 2 more real falls found, "
     "nothing else changed on 54 re-run clips (e7221a8)"},
    {"standing_min_s", &P::standing_min_s, "s", "upright-trunk frames needed to measure the standing pelvis height",
     "with down_tilt_standing_fraction (e7221a8)"},
    {"down_knee_fraction", &P::down_knee_fraction, "fraction",
     "... or with both knees below this fraction of the person's standing knee height (on the knees and hands)",
     "issue #20: NTU RGB+D performers fall onto the knees and hands, the pelvis still 0.5-0.77 m up; a squat keeps "
     "the knees near their standing height (shins near vertical), a kneel puts them on the floor; 0.5 is halfway"},
    {"standing_knee_m", &P::standing_knee_m, "m",
     "the standing knee height above the lowest foot joint when the motion shows too little standing",
     "the lifted standing frames of the NTU RGB+D tuning clips: 0.42-0.44 m"},
    {"upright_pelvis_m", &P::upright_pelvis_m, "m", "an upright frame has the pelvis above this height",
     kFallPosture},
    {"upright_tilt_deg", &P::upright_tilt_deg, "°", "an upright frame has the trunk nearer vertical than this",
     kFallPosture},
    {"fall_lookback_s", &P::fall_lookback_s, "s",
     "the latest an upright frame may precede a down one for falling_down: a person found lying is no fall seen",
     "a person found lying (no upright frame within it) is no fall seen, rather than an alarm in every window of "
     "someone resting on a bed (0adb401)"},
    {"seen_fall_descent_s", &P::seen_fall_descent_s, "s",
     "a fall seen by itself: the most time from the last upright frame to the first down one",
     "synthetic falls take 0.15–0.3 s (median 0.20), the real ones 0.15–0.35 s; lying down on purpose takes seconds "
     "(a40db16)"},
    {"low_pelvis_m", &P::low_pelvis_m, "m", "a fall seen by itself: the pelvis stays below this height ...",
     "synthetic pick-ups and tie-shoes reach down as fast, but none stays below 0.5 m for 1 s (a40db16)"},
    {"seen_fall_low_s", &P::seen_fall_low_s, "s", "... for at least this long",
     "a40db16: 79 % of the 72 synthetic falls (71 % at 1.5 s), none of the 1 928 other clips"},
    {"seen_fall_low_at_end_s", &P::seen_fall_low_at_end_s, "s",
     "... or this long when the low stretch runs to the end of the track (an event at the end of a clip counts)",
     "issue #20: NTU RGB+D falls end 0.5–1 s after the landing, and on the tuning split a fall whose track was lost "
     "0.3 s after the landing (Fall07) was missed; 0.3 s is the shortest low stretch there (docs/benchmark.md)"},
    {"moving_speed_m_per_s", &P::moving_speed_m_per_s, "m/s", "median smoothed pelvis speed of a gait (staggering)",
     "corpus, with a margin: staggering signature in 1.00 of its clips (0adb401)"},
    {"sway_deg", &P::sway_deg, "°",
     "robust spread (1.4826 × MAD) of the detrended sideways trunk lean that is a sway",
     "synthetic staggers' 5th percentile 4.13°, synthetic walking and jogging < 0.4°, 24 % of 134 real ordinary 4-s "
     "windows reach it (was a 2.5° standard deviation) (6b345ee)"},
    {"trend_s", &P::trend_s, "s", "Gaussian sigma of the pelvis-speed smoothing and of the lean's trend (staggering)",
     "the first staggering rule's smoothing and trend (0adb401)"},
    {"seen_confidence", &P::seen_confidence, "confidence",
     "lifted confidence at which a wrist, or the mean over the trunk's or the feet's joints, counts as seen",
     "BlazePose visibility, halved for joints the tracker inferred, 0.3 or less for bridged samples "
     "(lift/lift.hpp) (7a502cd)"},
    {"seen_fraction_min", &P::seen_fraction_min, "fraction",
     "share of a window's frames (or of a fall's low frames) whose trunk or feet must be seen to judge it",
     "half: legs guessed below the frame's edge are no gait (9cbba81); a track on a bush 'bent' with the trunk at "
     "confidence 0.12 (6012647); tracks sliding off their person are seen in 10–14 % of their low frames (a40db16)"},
    {"baseline_min_s", &P::baseline_min_s, "s",
     "a track this long has a resting posture of its own, that of its median frame: a hand pose (face, head, neck, "
     "chest, back) held in at least half its frames is that rest, not a sign",
     "tuning split (docs/benchmark.md): UP-Fall's desk worker has a hand 'at the chest' (on the keyboard) in 53 % and "
     "66 % of 43–45 s; tuning false alarms 7 → 6, nothing else changed; synthetic clips are ≤ 10 s and unchanged; 20 s "
     "keeps the baseline to tracks where one episode is a minority of the frames. A median forward lean as a baseline "
     "for the vomiting bend was tried and changed nothing on the tuning split, so it was left out"},
    {"missing_evidence_likelihood", &P::missing_evidence_likelihood, "ratio",
     "factor on a condition's probability when its signature is missing (before renormalising)",
     "0.02, then 0.005 were tried: the visual baseline's uncalibrated p ≥ 0.9999 outweighed any ratio (74edd7b)"},
    {"seen_fall_probability", &P::seen_fall_probability, "probability",
     "falling_down probability of a window whose motion shows a fall by itself (embedded backends)",
     "a40db16: the rule fired on none of the 1 928 non-fall synthetic clips nor on any person of the real ordinary clips "
     "and vtest.avi, and on 79 % of synthetic falls; 0.95 clears every tuned threshold (0.50)"},
};

}  // namespace

const std::vector<EvidenceParamInfo>& evidence_param_table() { return kParamTable; }

EvidenceParams evidence_params_from_json(const nlohmann::json& j, EvidenceParams base) {
  if (!j.is_object()) throw InputError("evidence parameters must be a JSON object {\"name\": number, ...}, got " + j.dump());
  const auto& table = evidence_param_table();
  for (const auto& [key, value] : j.items()) {
    const auto it = std::find_if(table.begin(), table.end(), [&](const EvidenceParamInfo& i) { return key == i.name; });
    if (it == table.end()) {
      std::string known;
      for (const auto& i : table) known += (known.empty() ? "" : ", ") + std::string(i.name);
      throw InputError("unknown evidence parameter '" + key + "' (known: " + known + ")");
    }
    if (!value.is_number())
      throw InputError("evidence parameter '" + key + "' must be a number, got " + value.dump());
    base.*(it->field) = value.get<double>();
  }
  return base;
}

nlohmann::ordered_json evidence_params_json(const EvidenceParams& p) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& i : evidence_param_table()) j[i.name] = p.*i.field;
  return j;
}

std::string render_evidence_text(const std::string& text, const EvidenceParams& p) {
  const auto& table = evidence_param_table();
  std::string out;
  for (std::size_t k = 0; k < text.size();) {
    const std::size_t open = text.find('{', k);
    if (open == std::string::npos) {
      out += text.substr(k);
      break;
    }
    const std::size_t close = text.find('}', open);
    if (close == std::string::npos) throw Error("render_evidence_text: unclosed '{' in \"" + text + "\"");
    out += text.substr(k, open - k);
    const std::string name = text.substr(open + 1, close - open - 1);
    const auto it = std::find_if(table.begin(), table.end(), [&](const EvidenceParamInfo& i) { return name == i.name; });
    if (it == table.end()) throw Error("render_evidence_text: no evidence parameter '" + name + "'");
    const std::string unit = it->unit;
    out += number(p.*(it->field));
    if (unit == "°") out += "°";
    else if (unit == "m" || unit == "s" || unit == "m/s") out += " " + unit;
    out += " (`" + name + "`)";
    k = close + 1;
  }
  return out;
}

namespace {

// Consecutive conditions sharing a description, as one row: ({"sneeze_cough", ...}, text).
std::vector<std::pair<std::vector<std::string>, std::string>> signature_rows() {
  std::vector<std::pair<std::vector<std::string>, std::string>> rows;
  for (const auto& s : MotionEvidence::signatures()) {
    if (!rows.empty() && rows.back().second == s.description) rows.back().first.push_back(s.condition);
    else rows.push_back({{s.condition}, s.description});
  }
  rows.push_back({{"falling_down (raised by the motion: MotionEvidence::seen_fall)"}, MotionEvidence::seen_fall_description()});
  return rows;
}

// A table cell: '|' would end it.
std::string cell(const std::string& s) {
  std::string o;
  for (char ch : s) o += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return o;
}

}  // namespace

std::string evidence_params_markdown(const EvidenceParams& p) {
  std::string md = "| condition | signature |\n|---|---|\n";
  for (const auto& [conditions, text] : signature_rows()) {
    std::string names;
    for (const auto& c : conditions) names += (names.empty() ? "" : ", ") + c;
    md += "| " + cell(names) + " | " + cell(render_evidence_text(text, p)) + " |\n";
  }
  md += "\n| parameter | default | unit | meaning | where the default came from |\n|---|---|---|---|---|\n";
  for (const auto& i : evidence_param_table())
    md += "| `" + std::string(i.name) + "` | " + number(p.*i.field) + " | " + i.unit + " | " + cell(i.meaning) + " | " +
          cell(i.source) + " |\n";
  return md;
}

nlohmann::ordered_json evidence_params_table_json(const EvidenceParams& p) {
  nlohmann::ordered_json j;
  j["signatures"] = nlohmann::ordered_json::array();
  for (const auto& [conditions, text] : signature_rows())
    j["signatures"].push_back({{"conditions", conditions}, {"signature", render_evidence_text(text, p)}});
  j["params"] = nlohmann::ordered_json::array();
  for (const auto& i : evidence_param_table())
    j["params"].push_back(
        {{"name", i.name}, {"default", p.*i.field}, {"unit", i.unit}, {"meaning", i.meaning}, {"source", i.source}});
  return j;
}

}  // namespace oad2d::detect
