#include "oad2d/detect/evidence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "oad2d/core/error.hpp"
#include "oad2d/detect/classes.hpp"
#include "oad2d/motion/humanml3d_kinematics.hpp"

namespace oad2d::detect {
namespace {

// HumanML3D-22 joint indices (DESIGN.md joint order).
constexpr int kPelvis = 0, kLHip = 1, kRHip = 2, kSpine1 = 3, kLAnkle = 7, kRAnkle = 8, kSpine3 = 9, kLFoot = 10,
              kRFoot = 11, kNeck = 12, kHead = 15, kLShoulder = 16, kRShoulder = 17, kLWrist = 20, kRWrist = 21;
constexpr double kPi = 3.14159265358979323846;

// Thresholds (evidence.hpp lists them with their meaning; docs/detection.md how they were set).
constexpr double kHeadReach = 0.35, kNeckReach = 0.25, kChestReach = 0.30, kBackReach = 0.30, kBehind = 0.05;
constexpr double kArmsOut = 0.55;
constexpr double kBriefHold_s = 0.5, kHeldHold_s = 1.5;
constexpr double kBendDeg = 25;
constexpr double kDownPelvis = 0.35, kDownTiltDeg = 55, kDownTiltPelvis = 0.55, kDownTiltStandingFraction = 0.6;
constexpr double kUprightPelvis = 0.65, kUprightTiltDeg = 35, kFallLookback_s = 3.0;
constexpr double kSeenFallDescent_s = 0.5, kLowPelvis = 0.5, kSeenFallLow_s = 1.0;
constexpr double kMovingSpeed = 0.15, kSwayDeg = 3.75, kTrend_s = 1.0;
// A joint counts as seen at lifted confidence ≥ 0.5 (BlazePose visibility, halved for joints
// the tracker inferred, 0.3 or less for bridged samples: pipeline/lift_landmarks.hpp).
constexpr double kSeen = 0.5;
constexpr int kTrunk[] = {kPelvis, kLHip, kRHip, kSpine1, kSpine3, kNeck, kLShoulder, kRShoulder};

using V3 = Eigen::Vector3d;

V3 at(const Motion& m, std::int64_t t, int j) {
  const float* p = m.joint(t, j);
  return V3(p[0], p[1], p[2]);
}

const char* side_word(int s) { return s == 0 ? "left" : "right"; }

std::string seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", s);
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

MotionEvidence::MotionEvidence(const Motion& m) {
  if (m.num_joints != 22 || (!m.joint_set.empty() && m.joint_set != "humanml3d22"))
    throw InputError("kinematic evidence needs HumanML3D-22 joints, got " + std::to_string(m.num_joints) + " joints (" +
                     (m.joint_set.empty() ? std::string("no joint set") : m.joint_set) + ")");
  fps_ = m.fps > 0 ? m.fps : 20.0;
  const std::int64_t T = m.frames();
  for (auto* v : {&hand_head_, &hand_neck_, &hand_chest_, &hand_back_, &trunk_forward_deg_, &trunk_tilt_deg_,
                  &trunk_roll_deg_, &pelvis_height_, &pelvis_x_, &pelvis_z_})
    v->resize(T);
  for (auto* v : {&hand_head_side_, &hand_neck_side_, &hand_chest_side_, &hand_back_side_}) v->resize(T);
  arms_up_.resize(T);
  feet_seen_.assign(T, 1);
  trunk_seen_.assign(T, 1);
  const bool has_confidence = static_cast<std::int64_t>(m.confidence.size()) == T * 22;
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
    const bool wrist_seen[2] = {!has_confidence || m.confidence[t * 22 + kLWrist] >= kSeen,
                                !has_confidence || m.confidence[t * 22 + kRWrist] >= kSeen};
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
          return rel.dot(fwd) < -kBehind ? rel.norm() : std::numeric_limits<double>::infinity();
        },
        hand_back_[t], hand_back_side_[t]);
    const bool overhead = wrist_seen[0] && wrist_seen[1] && wrist[0].y() > head.y() && wrist[1].y() > head.y();
    const bool spread = wrist_seen[0] && wrist_seen[1] && std::abs((wrist[0] - spine3).dot(lateral)) >= kArmsOut &&
                        std::abs((wrist[1] - spine3).dot(lateral)) >= kArmsOut;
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
    if (has_confidence) {
      double c = 0;
      for (int j : {kLAnkle, kRAnkle, kLFoot, kRFoot}) c += m.confidence[t * 22 + j];
      feet_seen_[t] = c / 4 >= kSeen;
      double k = 0;
      for (int j : kTrunk) k += m.confidence[t * 22 + j];
      trunk_seen_[t] = k / std::size(kTrunk) >= kSeen;
    }
    pelvis_x_[t] = pelvis.x();
    pelvis_z_[t] = pelvis.z();
  }
  // The person's own standing pelvis height: the median over seen upright-trunk frames. Lifted
  // skeletons differ in scale and in how they fold the legs of a lying body (on UP-Fall's high
  // view the feet stay 0.75 m under a horizontal trunk, against 1.3 m standing).
  std::vector<double> standing;
  for (std::int64_t t = 0; t < T; ++t)
    if (trunk_seen_[t] && trunk_tilt_deg_[t] < kUprightTiltDeg) standing.push_back(pelvis_height_[t]);
  if (static_cast<double>(standing.size()) >= 0.5 * fps_) {  // at least 0.5 s of it
    tilted_down_pelvis_ = std::max(kDownTiltPelvis, kDownTiltStandingFraction * upper_median(std::move(standing)));
  }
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
  if (2 * seen_count < n || seen_count < 3) return std::nullopt;
  // The trend over seen frames only: the ratio of two renormalised Gaussians is the
  // seen-weighted Gaussian mean.
  const double sigma = kTrend_s * fps_;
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

bool MotionEvidence::down(std::int64_t t) const {
  // Only frames whose trunk was seen: a track that slid onto a bush or a post gives a "body"
  // lying at any angle.
  if (!trunk_seen_[t]) return false;
  return pelvis_height_[t] < kDownPelvis || (trunk_tilt_deg_[t] > kDownTiltDeg && pelvis_height_[t] < tilted_down_pelvis_);
}

bool MotionEvidence::upright(std::int64_t t) const {
  return trunk_seen_[t] && pelvis_height_[t] > kUprightPelvis && trunk_tilt_deg_[t] < kUprightTiltDeg;
}

MotionEvidence::SeenFall MotionEvidence::seen_fall(std::int64_t begin, std::int64_t end) const {
  SeenFall f;
  const std::int64_t T = frames();
  begin = std::clamp<std::int64_t>(begin, 0, T);
  end = std::clamp<std::int64_t>(end, begin, T);
  const std::int64_t descent = hold_frames(kSeenFallDescent_s), low_needed = hold_frames(kSeenFallLow_s);
  std::int64_t last_up = -1;
  for (std::int64_t t = std::max<std::int64_t>(0, begin - descent); t < end; ++t) {
    if (upright(t)) last_up = t;
    if (t < begin || !down(t) || last_up < 0 || t - last_up > descent) continue;
    std::int64_t e = t, seen = 0;
    for (; e < T && pelvis_height_[e] < kLowPelvis; ++e) seen += trunk_seen_[e] ? 1 : 0;
    if (e - t >= low_needed && 2 * seen >= e - t) {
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

EvidenceCheck MotionEvidence::check(const std::string& condition, std::int64_t begin, std::int64_t end) const {
  EvidenceCheck c;
  const std::int64_t T = frames();
  begin = std::clamp<std::int64_t>(begin, 0, T);
  end = std::clamp<std::int64_t>(end, begin, T);
  if (!is_condition(condition)) return c;
  c.checked = true;

  // A wrist held near a body part.
  auto reach = [&](const std::vector<double>& dist, const std::vector<int>& side, double radius, double hold_s,
                   const char* where) {
    const auto [run, start] = longest_run(begin, end, [&](std::int64_t t) { return dist[t] < radius; });
    c.supported = run >= hold_frames(hold_s);
    if (c.supported)
      c.finding = std::string("the ") + side_word(side[start]) + " hand is held " + where + " for " + seconds(run / fps_);
    else if (run > 0)
      c.finding = std::string("a hand comes ") + where + " for " + seconds(run / fps_) + " only";
    else
      c.finding = std::string("no hand comes ") + where;
  };

  if (condition == "sneeze_cough" || condition == "yawn" || condition == "blow_nose" || condition == "fan_self") {
    reach(hand_head_, hand_head_side_, kHeadReach, kBriefHold_s, "to the face");
  } else if (condition == "headache") {
    reach(hand_head_, hand_head_side_, kHeadReach, kHeldHold_s, "to the head");
  } else if (condition == "neck_pain") {
    reach(hand_neck_, hand_neck_side_, kNeckReach, kHeldHold_s, "to the neck");
  } else if (condition == "chest_pain") {
    reach(hand_chest_, hand_chest_side_, kChestReach, kHeldHold_s, "to the chest");
  } else if (condition == "back_pain") {
    reach(hand_back_, hand_back_side_, kBackReach, kHeldHold_s, "behind the lower back");
  } else if (condition == "stretch_oneself") {
    const auto [run, start] = longest_run(begin, end, [&](std::int64_t t) { return arms_up_[t] != 0; });
    c.supported = run >= hold_frames(kHeldHold_s);
    c.finding = run > 0 ? "both arms are raised or spread for " + seconds(run / fps_) + (c.supported ? "" : " only")
                        : std::string("the arms are never both raised or spread");
  } else if (condition == "nausea_vomiting") {
    // Only frames whose trunk was seen: a track left on a bush or a rock "bends" at any angle.
    const auto [run, start] =
        longest_run(begin, end, [&](std::int64_t t) { return trunk_seen_[t] && trunk_forward_deg_[t] >= kBendDeg; });
    c.supported = run >= hold_frames(kHeldHold_s);
    double most = -90;
    std::int64_t seen = 0;
    for (std::int64_t t = begin; t < end; ++t)
      if (trunk_seen_[t]) most = std::max(most, trunk_forward_deg_[t]), ++seen;
    if (!c.supported && 2 * seen < end - begin) {
      c.finding = "the trunk is hidden or guessed for most of the window, so there is no bend to judge";
      return c;
    }
    char b[160];
    if (run > 0)
      std::snprintf(b, sizeof b, "the trunk bends forward (up to %.0f°) for %s%s", most, seconds(run / fps_).c_str(),
                    c.supported ? "" : " only");
    else
      std::snprintf(b, sizeof b, "the trunk never bends forward (at most %.0f°)", most);
    c.finding = b;
  } else if (condition == "falling_down") {
    c.supported = false;
    const std::int64_t look = hold_frames(kFallLookback_s);
    std::int64_t last_up = -1;  // the latest upright frame before t (any time before `begin` too)
    for (std::int64_t t = std::max<std::int64_t>(0, begin - look); t < begin; ++t)
      if (upright(t)) last_up = t;
    bool any_down = false;
    for (std::int64_t t = begin; t < end && !c.supported; ++t) {
      if (down(t)) {
        any_down = true;
        if (last_up >= 0 && t - last_up <= look) {
          c.supported = true;
          char b[200];
          if (pelvis_height_[t] < 0.05)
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
      c.finding = any_down ? "the body is already low, with no upright frame in the 3 s before: lying, not a fall seen"
                           : "the body never gets down to the floor";
  } else if (condition == "staggering") {
    if (end - begin < 3) {
      c.supported = false;
      c.finding = "too short to see a gait";
      return c;
    }
    std::int64_t seen = 0;
    for (std::int64_t t = begin; t < end; ++t) seen += feet_seen_[t] ? 1 : 0;
    if (2 * seen < end - begin) {
      c.supported = false;
      c.finding = "the feet are out of view or hidden for most of the window, so there is no gait to judge";
      return c;
    }
    const double sigma = kTrend_s * fps_;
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
    c.supported = median_speed >= kMovingSpeed && *sway >= kSwayDeg;
    char b[200];
    std::snprintf(b, sizeof b, "%s at %.2f m/s, the trunk swaying %.1f° sideways",
                  median_speed >= kMovingSpeed ? "moving" : "standing still", median_speed, *sway);
    c.finding = b;
  } else {
    c.checked = false;  // a condition without a signature here
  }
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
      if (c.checked && !c.supported) out[i] *= kMissingEvidenceLikelihood;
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

}  // namespace oad2d::detect
