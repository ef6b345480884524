#include "oad2d/lift/lift.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include <Eigen/Dense>

#include "oad2d/core/error.hpp"
#include "oad2d/motion/resample.hpp"
#include "oad2d/skeleton/joint_maps.hpp"
#include "oad2d/trajectory/cues.hpp"
#include "oad2d/skeleton/joint_sets.hpp"

namespace oad2d::lift {
namespace {

constexpr int kJ = skeleton::kHumanML3DJoints;  // HumanML3D-22
constexpr double kPi = 3.14159265358979323846;
constexpr int kParents22[22] = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19};

// BlazePose-33 landmark indices used here (MediaPipe order).
enum : int {
  kLShoulder = 11, kRShoulder = 12, kLHip = 23, kRHip = 24, kLKnee = 25, kRKnee = 26,
  kLAnkle = 27, kRAnkle = 28
};

Eigen::Vector3d lm(const std::array<float, 3 * kPoseLandmarkCount>& w, int j) { return {w[3 * j], w[3 * j + 1], w[3 * j + 2]}; }

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double na = a.norm(), nb = b.norm();
  if (!(na > 1e-9) || !(nb > 1e-9)) return kPi;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0));
}

// Robust mean direction: weighted mean, then again without the samples > max_dev from it.
bool robust_mean_direction(const std::vector<Eigen::Vector3d>& dirs, const std::vector<double>& w,
                           double max_dev, Eigen::Vector3d& out, int& used) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < dirs.size(); ++i) m += w[i] * dirs[i];
  if (!(m.norm() > 1e-9)) return false;
  m.normalize();
  Eigen::Vector3d m2 = Eigen::Vector3d::Zero();
  used = 0;
  for (std::size_t i = 0; i < dirs.size(); ++i)
    if (angle_between(dirs[i], m) <= max_dev) {
      m2 += w[i] * dirs[i];
      ++used;
    }
  if (used == 0 || !(m2.norm() > 1e-9)) return false;
  out = m2.normalized();
  return true;
}

double weighted_median(std::vector<std::pair<double, double>> vw) {
  vw.erase(std::remove_if(vw.begin(), vw.end(), [](const auto& p) { return !(p.second > 0) || !std::isfinite(p.first); }),
           vw.end());
  if (vw.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(vw.begin(), vw.end());
  double total = 0;
  for (const auto& p : vw) total += p.second;
  double acc = 0;
  for (const auto& p : vw) {
    acc += p.second;
    if (acc >= 0.5 * total) return p.first;
  }
  return vw.back().first;
}

}  // namespace

std::array<double, 9> world_from_camera_for_up(const std::array<double, 3>& up_in) {
  Eigen::Vector3d u(up_in[0], up_in[1], up_in[2]);
  if (!(u.norm() > 1e-9)) u = Eigen::Vector3d(0, -1, 0);
  u.normalize();
  // Motion-frame Z points towards the camera: −(optical axis) made horizontal. If the camera
  // looked straight down (u ∥ z) the image's −y is used instead.
  Eigen::Vector3d zc(0, 0, 1);
  Eigen::Vector3d zw = -(zc - zc.dot(u) * u);
  if (zw.norm() < 1e-6) {
    const Eigen::Vector3d yc(0, 1, 0);
    zw = yc - yc.dot(u) * u;
  }
  zw.normalize();
  const Eigen::Vector3d xw = u.cross(zw);
  // Rows: the motion frame's axes in camera coordinates, so v_motion = M v_camera.
  return {xw.x(), xw.y(), xw.z(), u.x(), u.y(), u.z(), zw.x(), zw.y(), zw.z()};
}

CameraUp estimate_up(const std::vector<std::array<float, 3 * kPoseLandmarkCount>>& world,
                     const std::vector<std::array<float, kPoseLandmarkCount>>& conf) {
  CameraUp cu;
  const Eigen::Vector3d image_up(0, -1, 0);
  std::vector<Eigen::Vector3d> dirs;
  std::vector<double> w;
  for (std::size_t t = 0; t < world.size(); ++t) {
    const auto& p = world[t];
    const auto& c = conf[t];
    const double cmin = std::min({c[kLShoulder], c[kRShoulder], c[kLHip], c[kRHip], c[kLKnee], c[kRKnee],
                                  c[kLAnkle], c[kRAnkle]});
    if (!(cmin >= 0.5)) continue;
    const double kl = angle_between(lm(p, kLKnee) - lm(p, kLHip), lm(p, kLAnkle) - lm(p, kLKnee));
    const double kr = angle_between(lm(p, kRKnee) - lm(p, kRHip), lm(p, kRAnkle) - lm(p, kRKnee));
    if (kl > 25 * kPi / 180 || kr > 25 * kPi / 180) continue;
    const Eigen::Vector3d a = 0.5 * (lm(p, kLShoulder) + lm(p, kRShoulder)) - 0.5 * (lm(p, kLAnkle) + lm(p, kRAnkle));
    if (angle_between(a, image_up) > 45 * kPi / 180) continue;
    dirs.push_back(a.normalized());
    w.push_back(cmin);
  }
  Eigen::Vector3d up;
  int used = 0;
  if (!dirs.empty() && robust_mean_direction(dirs, w, 15 * kPi / 180, up, used)) {
    cu.method = "standing";
  } else {
    dirs.clear();
    w.clear();
    for (std::size_t t = 0; t < world.size(); ++t) {
      const auto& p = world[t];
      const auto& c = conf[t];
      const double cmin = std::min({c[kLShoulder], c[kRShoulder], c[kLHip], c[kRHip]});
      if (!(cmin >= 0.5)) continue;
      const Eigen::Vector3d a = 0.5 * (lm(p, kLShoulder) + lm(p, kRShoulder)) - 0.5 * (lm(p, kLHip) + lm(p, kRHip));
      if (angle_between(a, image_up) > 30 * kPi / 180) continue;
      dirs.push_back(a.normalized());
      w.push_back(cmin);
    }
    if (!dirs.empty() && robust_mean_direction(dirs, w, 15 * kPi / 180, up, used)) {
      cu.method = "trunk";
    } else {
      up = image_up;
      used = 0;
      cu.method = "level";
    }
  }
  cu.up_camera = {up.x(), up.y(), up.z()};
  cu.frames_used = used;
  cu.pitch_deg = std::asin(std::clamp(-up.z(), -1.0, 1.0)) * 180 / kPi;
  cu.roll_deg = std::atan2(-up.x(), -up.y()) * 180 / kPi;
  cu.world_from_camera = world_from_camera_for_up(cu.up_camera);
  return cu;
}

std::vector<double> fix_bone_lengths(Motion& m) {
  if (m.num_joints != kJ) throw InputError("fix_bone_lengths: expected 22 joints");
  const std::int64_t T = m.frames();
  const bool has_conf = static_cast<std::int64_t>(m.confidence.size()) == T * kJ;
  std::vector<double> len(kJ, 0.0);
  for (int j = 1; j < kJ; ++j) {
    const int p = kParents22[j];
    std::vector<std::pair<double, double>> vw;
    vw.reserve(T);
    for (std::int64_t t = 0; t < T; ++t) {
      const float* a = m.joint(t, j);
      const float* b = m.joint(t, p);
      const double d = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
      const double w = has_conf ? std::min(m.confidence[t * kJ + j], m.confidence[t * kJ + p]) : 1.0;
      vw.emplace_back(d, std::max(w, 1e-3));
    }
    len[j] = weighted_median(std::move(vw));
    if (!std::isfinite(len[j])) len[j] = 0;
  }
  const std::vector<float> old = m.positions;
  for (std::int64_t t = 0; t < T; ++t) {
    for (int j = 1; j < kJ; ++j) {  // parents precede children in HumanML3D order
      const int p = kParents22[j];
      const float* oj = old.data() + (t * kJ + j) * 3;
      const float* op = old.data() + (t * kJ + p) * 3;
      Eigen::Vector3d d(oj[0] - op[0], oj[1] - op[1], oj[2] - op[2]);
      const double n = d.norm();
      if (n > 1e-9) d /= n; else d = Eigen::Vector3d::Zero();
      const float* np = m.joint(t, p);
      float* nj = m.joint(t, j);
      for (int k = 0; k < 3; ++k) nj[k] = static_cast<float>(np[k] + len[j] * d[k]);
    }
  }
  return len;
}

namespace {

constexpr int kL = kPoseLandmarkCount;

// The frames the lifting reads: those with a full landmark set (the tracker always gives one;
// a hand-made track may not).
std::vector<const vision::TrackedFrame*> complete_frames(const vision::PersonTrack& track) {
  std::vector<const vision::TrackedFrame*> out;
  out.reserve(track.frames.size());
  for (const auto& f : track.frames)
    if (f.person.pose.world.size() == kL && f.person.confidence.size() == kL) out.push_back(&f);
  return out;
}

// A pose carried by the flow while the person was lost is a guess: it bridges, at the
// confidence the completer gave it, but counts as inferred everywhere.
// The factor on joint j's confidence: inferred_weight for a guessed position, else 1.
float inferred_factor(const vision::TrackedPerson& p, int j, const LiftOptions& o) {
  const bool inferred = !p.observed || (j < static_cast<int>(p.inferred.size()) && p.inferred[j]);
  return inferred ? static_cast<float>(o.inferred_weight) : 1.0f;
}

std::array<float, 3 * kL> world_array(const vision::TrackedPerson& p) {
  std::array<float, 3 * kL> w{};
  for (int j = 0; j < kL; ++j) {
    w[3 * j] = p.pose.world[j].x;
    w[3 * j + 1] = p.pose.world[j].y;
    w[3 * j + 2] = p.pose.world[j].z;
  }
  return w;
}

using Frames = std::vector<const vision::TrackedFrame*>;

void validate(const Frames& F, const std::string& who) {
  for (std::size_t i = 0; i < F.size(); ++i) {
    const auto where = [&] { return who + ", frame " + std::to_string(F[i]->frame_index); };
    if (!std::isfinite(F[i]->time_s)) throw InputError(where() + ": non-finite time stamp");
    if (i > 0 && !(F[i]->time_s > F[i - 1]->time_s)) throw InputError(where() + ": time stamps must increase");
    for (const auto& v : F[i]->person.pose.world)
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) throw InputError(where() + ": non-finite world landmark");
    for (float v : F[i]->person.confidence)
      if (!std::isfinite(v)) throw InputError(where() + ": non-finite confidence");
  }
}

// Steps 1–2: the camera's up direction from every frame of the track.
CameraUp camera_up(const Frames& F, const LiftOptions& o) {
  std::vector<std::array<float, 3 * kL>> w(F.size());
  std::vector<std::array<float, kL>> c(F.size());
  for (std::size_t i = 0; i < F.size(); ++i) {
    const vision::TrackedPerson& p = F[i]->person;
    w[i] = world_array(p);
    for (int j = 0; j < kL; ++j) c[i][j] = p.confidence[j] * inferred_factor(p, j, o);
  }
  return estimate_up(w, c);
}

// Step 3's split: [first, last] frame positions of the pieces between jumps longer than max_gap_s.
std::vector<std::pair<std::size_t, std::size_t>> split_at_gaps(const Frames& F, double period, const LiftOptions& o) {
  std::vector<std::pair<std::size_t, std::size_t>> segs;
  std::size_t s0 = 0;
  for (std::size_t i = 1; i <= F.size(); ++i) {
    if (i == F.size() || F[i]->time_s - F[i - 1]->time_s > o.max_gap_s + 0.5 * period) {
      segs.emplace_back(s0, i - 1);
      s0 = i;
    }
  }
  return segs;
}

// One segment on a regular grid of source-frame slots: HumanML3D-22 joints in the motion frame,
// confidences, which slots hold a frame, and the person's box in the image (for the cues).
struct SlotGrid {
  std::int64_t slots = 0;
  double fps = 30, t0 = 0;
  std::vector<float> pos, conf;      // slots × 22 × 3, slots × 22
  std::vector<char> present;
  std::vector<double> bx, by, bw, bh;
  std::vector<char> bvalid;
  std::vector<float> feet;           // slots × 4 × 2: image x, y of kFootJoints (valid with bvalid)
  std::int64_t flipped = 0;          // frames dropped as upside-down (step 2b)

  explicit SlotGrid(std::int64_t n)
      : slots(n), pos(n * 3 * kJ, 0.0f), conf(n * kJ, 0.0f), present(n, 0), bx(n, 0), by(n, 0), bw(n, 0), bh(n, 0),
        bvalid(n, 0), feet(n * 8, 0.0f) {}
  Eigen::Vector3d joint(std::int64_t k, int j) const {
    const float* p = pos.data() + k * 3 * kJ + 3 * j;
    return {p[0], p[1], p[2]};
  }
};

// HumanML3D-22 left ankle, left foot, right ankle, right foot: the image points whose stillness
// says a foot is planted.
constexpr int kFootJoints[4] = {7, 10, 8, 11};

// The HumanML3D-22 box of a frame's image landmarks into slot k (step 3's cues).
void put_box(SlotGrid& g, std::int64_t k, const vision::TrackedPerson& person, const skeleton::JointMap& jm) {
  std::array<float, 3 * kL> im;
  for (int j = 0; j < kL; ++j) {
    im[3 * j] = person.pose.image[j].x;
    im[3 * j + 1] = person.pose.image[j].y;
    im[3 * j + 2] = 0;
  }
  std::array<float, 3 * kJ> ih;
  skeleton::apply_joint_map(jm, im.data(), 1, ih.data());
  double x0 = 1e18, x1 = -1e18, y0 = 1e18, y1 = -1e18;
  for (int j = 0; j < kJ; ++j) {
    x0 = std::min(x0, double(ih[3 * j]));
    x1 = std::max(x1, double(ih[3 * j]));
    y0 = std::min(y0, double(ih[3 * j + 1]));
    y1 = std::max(y1, double(ih[3 * j + 1]));
  }
  for (int f = 0; f < 4; ++f)
    for (int d = 0; d < 2; ++d) g.feet[k * 8 + 2 * f + d] = ih[3 * kFootJoints[f] + d];
  if (std::isfinite(x0) && std::isfinite(y0) && y1 > y0) {
    g.bx[k] = 0.5 * (x0 + x1);
    g.by[k] = 0.5 * (y0 + y1);
    g.bw[k] = x1 - x0;
    g.bh[k] = y1 - y0;
    g.bvalid[k] = 1;
  }
}

// Frames [a, b] into slots: BlazePose world (camera axes) → motion frame → HumanML3D-22.
SlotGrid fill_slots(const Frames& F, std::size_t a, std::size_t b, std::int64_t slots, double fps, const Eigen::Matrix3d& M,
                    bool cues_possible, const LiftOptions& o) {
  const skeleton::JointMap& jm = skeleton::joint_map(skeleton::JointSetId::BlazePose33, skeleton::JointSetId::HumanML3D22);
  SlotGrid g(slots);
  g.fps = fps;
  g.t0 = F[a]->time_s;
  const double cos_max_tilt = std::cos(o.max_trunk_tilt_deg * kPi / 180);
  for (std::size_t i = a; i <= b; ++i) {
    const vision::TrackedPerson& person = F[i]->person;
    const std::int64_t k = std::clamp<std::int64_t>(std::llround((F[i]->time_s - g.t0) * fps), 0, slots - 1);
    std::array<float, 3 * kL> wm;
    std::array<float, kL> cs;
    for (int j = 0; j < kL; ++j) {
      const cv::Point3f& q = person.pose.world[j];
      const Eigen::Vector3d v = M * Eigen::Vector3d(q.x, q.y, q.z);
      for (int d = 0; d < 3; ++d) wm[3 * j + d] = static_cast<float>(v[d]);
      cs[j] = std::clamp(person.confidence[j], 0.0f, 1.0f) * inferred_factor(person, j, o);
    }
    skeleton::apply_joint_map(jm, wm.data(), cs.data(), 1, g.pos.data() + k * 3 * kJ, g.conf.data() + k * kJ,
                              skeleton::ConfidenceRule::Weighted);
    const float* p = g.pos.data() + k * 3 * kJ;  // pelvis → neck, in float as the joints are
    const Eigen::Vector3d trunk(p[3 * 12] - p[0], p[3 * 12 + 1] - p[1], p[3 * 12 + 2] - p[2]);
    if (trunk.norm() > 1e-6 && trunk.y() / trunk.norm() < cos_max_tilt) {
      ++g.flipped;
      continue;  // upside down: missing (step 2b)
    }
    g.present[k] = 1;
    if (cues_possible && person.pose.image.size() == kL) put_box(g, k, person, jm);
  }
  return g;
}

// The confidence-weighted mean of up to gap_context usable slots of joint j from `from`, walking
// in `dir`; false when the first slot is already unusable.
bool bridge_anchor(const SlotGrid& g, int j, std::int64_t from, int dir, const LiftOptions& o, Eigen::Vector3d& v) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  double sw = 0;
  int n = 0;
  for (std::int64_t k = from; k >= 0 && k < g.slots && n < o.gap_context; k += dir) {
    if (!g.present[k] || g.conf[k * kJ + j] < o.min_confidence) break;
    const double w = g.conf[k * kJ + j];
    s += w * g.joint(k, j);
    sw += w;
    ++n;
  }
  if (sw > 0) v = s / sw;
  return sw > 0;
}

// Step 3's bridging, per joint: missing = absent frame or confidence < min_confidence.
void bridge_gaps(SlotGrid& g, const LiftOptions& o) {
  const double period = 1.0 / g.fps;
  for (int j = 0; j < kJ; ++j) {
    auto ok = [&](std::int64_t k) { return g.present[k] && g.conf[k * kJ + j] >= o.min_confidence; };
    for (std::int64_t k = 0; k < g.slots;) {
      if (ok(k)) {
        ++k;
        continue;
      }
      std::int64_t e = k;
      while (e < g.slots && !ok(e)) ++e;  // [k, e) missing
      Eigen::Vector3d va, vb;
      const bool ha = k > 0 && bridge_anchor(g, j, k - 1, -1, o, va);
      const bool hb = e < g.slots && bridge_anchor(g, j, e, +1, o, vb);
      const bool short_gap = (e - k) * period <= o.max_gap_s;
      for (std::int64_t q = k; q < e; ++q) {
        Eigen::Vector3d v;
        float c;
        if (ha && hb) {
          const double u = static_cast<double>(q - k + 1) / static_cast<double>(e - k + 1);
          v = (1 - u) * va + u * vb;
          c = static_cast<float>(short_gap ? o.bridge_confidence : 0.1 * o.bridge_confidence);
        } else if (ha || hb) {
          v = ha ? va : vb;  // at a segment end: held
          c = static_cast<float>(0.5 * o.bridge_confidence);
        } else {
          continue;  // this joint is never seen in the segment: keep the map's value
        }
        for (int d = 0; d < 3; ++d) g.pos[q * 3 * kJ + 3 * j + d] = static_cast<float>(v[d]);
        g.conf[q * kJ + j] = c;
      }
      k = e;
    }
  }
}

// Step 4: zero-phase Gaussian smoothing, confidence-weighted.
void smooth_slots(SlotGrid& g, const LiftOptions& o) {
  if (o.smooth_sigma_s <= 0) return;
  const double sigma = o.smooth_sigma_s * g.fps;
  std::vector<double> x(g.slots), w(g.slots);
  for (int j = 0; j < kJ; ++j) {
    for (std::int64_t q = 0; q < g.slots; ++q) w[q] = std::max(0.02, double(g.conf[q * kJ + j]));
    for (int d = 0; d < 3; ++d) {
      for (std::int64_t q = 0; q < g.slots; ++q) x[q] = g.pos[q * 3 * kJ + 3 * j + d];
      const auto s = trajectory::weighted_gaussian_smooth(x, w, sigma);
      for (std::int64_t q = 0; q < g.slots; ++q) g.pos[q * 3 * kJ + 3 * j + d] = static_cast<float>(s[q]);
    }
  }
}

// Steps 5–7: resampled to the target rate, bone lengths fixed, pelvis at the origin.
Motion resample_root_relative(const SlotGrid& g, const LiftOptions& o) {
  Motion dense;
  dense.fps = g.fps;
  dense.joint_set = "humanml3d22";
  dense.num_joints = kJ;
  dense.positions = g.pos;
  dense.confidence = g.conf;
  Motion out = motion::resample(dense, o.target_fps);
  if (out.frames() < 2) return out;
  if (o.fix_bone_lengths) fix_bone_lengths(out);
  for (std::int64_t t = 0; t < out.frames(); ++t) {
    const float r0 = out.joint(t, 0)[0], r1 = out.joint(t, 0)[1], r2 = out.joint(t, 0)[2];
    for (int j = 0; j < kJ; ++j) {
      float* p = out.joint(t, j);
      p[0] -= r0;
      p[1] -= r1;
      p[2] -= r2;
    }
  }
  out.joint_names.clear();
  return out;
}

// Foot contacts from the image (step 3's cues): a foot is planted at output frame t when its
// ankle and toe both stand still in the image over [t − k, t + k] (k = contact_half_window),
// measured in box diagonals per second, with both joints seen (confidence ≥
// contact_min_confidence) and the box valid throughout. With them the root's steps follow the
// planted feet (trajectory/cues.hpp, foot locking); without, the steps are the CVAE's. Off by
// default (LiftOptions::contact_speed_diag_per_s = 0): measured on the real-video tuning split
// it did not pay (docs/benchmark.md, issue #20). A still camera is assumed, as everywhere in
// step 3. Called only with contacts on (contact_speed_diag_per_s > 0).
void foot_contacts(trajectory::ImageCues& cues, const std::vector<double>& feet, const Motion& out,
                   const LiftOptions& o) {
  const std::int64_t T = out.frames(), k = o.contact_half_window;
  for (std::int64_t t = k; t + k < T; ++t) {
    const trajectory::ImageCue& a = cues.frames[t - k];
    const trajectory::ImageCue& b = cues.frames[t + k];
    if (!a.valid || !b.valid || !cues.frames[t].valid) continue;
    const double diag = std::max(1.0, std::hypot(cues.frames[t].bbox_w, cues.frames[t].bbox_h));
    const double dt = 2.0 * static_cast<double>(k) / o.target_fps;
    for (int side = 0; side < 2; ++side) {
      bool still = true;
      for (int f = 2 * side; f < 2 * side + 2 && still; ++f) {
        const double dx = feet[(t + k) * 8 + 2 * f] - feet[(t - k) * 8 + 2 * f];
        const double dy = feet[(t + k) * 8 + 2 * f + 1] - feet[(t - k) * 8 + 2 * f + 1];
        const bool seen = out.confidence[t * kJ + kFootJoints[f]] >= o.contact_min_confidence;
        still = seen && std::hypot(dx, dy) / dt / diag < o.contact_speed_diag_per_s;
      }
      (side == 0 ? cues.frames[t].contact_left : cues.frames[t].contact_right) = still ? 1 : 0;
    }
  }
}

// Per output frame: confidence, bridged flag and image cue (interpolated between the slots).
void per_output_frame(LiftedSegment& seg, const SlotGrid& g, const Motion& out, bool cues_possible, const LiftOptions& o) {
  const std::int64_t T = out.frames();
  seg.bridged.assign(T, 0);
  seg.motion.frame_confidence.assign(T, 0.0f);
  if (cues_possible) seg.cues.frames.resize(T);
  const bool contacts = cues_possible && o.contact_speed_diag_per_s > 0;
  std::vector<double> feet(contacts ? T * 8 : 0, 0.0);  // output frames × kFootJoints × (x, y)
  for (std::int64_t t = 0; t < T; ++t) {
    double fc = 0;
    for (int j = 0; j < kJ; ++j) fc += out.confidence[t * kJ + j];
    seg.motion.frame_confidence[t] = static_cast<float>(fc / kJ);
    const double s = t * g.fps / o.target_fps;
    const std::int64_t lo = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(s + 1e-9)), 0, g.slots - 1);
    const std::int64_t hi = std::min<std::int64_t>(lo + 1, g.slots - 1);
    const double u = std::max(0.0, s - static_cast<double>(lo));
    if (!g.present[lo] || (u > 1e-9 && !g.present[hi])) seg.bridged[t] = 1;
    if (!cues_possible || !g.bvalid[lo] || (u > 1e-9 && !g.bvalid[hi])) continue;
    trajectory::ImageCue& c = seg.cues.frames[t];
    const std::int64_t h2 = u > 1e-9 ? hi : lo;
    c.valid = true;
    c.bbox_cx = (1 - u) * g.bx[lo] + u * g.bx[h2];
    c.bbox_cy = (1 - u) * g.by[lo] + u * g.by[h2];
    c.bbox_w = (1 - u) * g.bw[lo] + u * g.bw[h2];
    c.bbox_h = (1 - u) * g.bh[lo] + u * g.bh[h2];
    c.confidence = seg.motion.frame_confidence[t];
    if (contacts)
      for (int i = 0; i < 8; ++i) feet[t * 8 + i] = (1 - u) * g.feet[lo * 8 + i] + u * g.feet[h2 * 8 + i];
  }
  if (contacts) foot_contacts(seg.cues, feet, out, o);
}

}  // namespace

LiftResult lift_person(const vision::PersonTrack& track, cv::Size image_size, const LiftOptions& o) {
  LiftResult res;
  res.person_id = track.id;
  if (!(o.target_fps > 0)) throw UsageError("lift_person: target_fps must be > 0");
  const double fps = 1.0 / vision::median_frame_period(track), period = 1.0 / fps;
  const Frames F = complete_frames(track);
  validate(F, "person " + std::to_string(track.id));
  if (F.empty()) return res;
  res.camera = camera_up(F, o);
  Eigen::Matrix3d M;
  const auto& m = res.camera.world_from_camera;
  M << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  const bool cues_possible = image_size.width > 0 && image_size.height > 0;
  for (const auto& [a, b] : split_at_gaps(F, period, o)) {
    const double t0 = F[a]->time_s;
    const std::int64_t slots = static_cast<std::int64_t>(std::llround((F[b]->time_s - t0) * fps)) + 1;
    if ((slots - 1) * period < o.min_segment_s || slots < 2) {
      res.dropped.emplace_back(t0, F[b]->time_s);
      continue;
    }
    SlotGrid grid = fill_slots(F, a, b, slots, fps, M, cues_possible, o);
    if (2 * grid.flipped > static_cast<std::int64_t>(b - a + 1)) {
      res.dropped.emplace_back(t0, F[b]->time_s);
      continue;
    }
    bridge_gaps(grid, o);
    smooth_slots(grid, o);
    Motion out = resample_root_relative(grid, o);
    if (out.frames() < 2) {
      res.dropped.emplace_back(t0, F[b]->time_s);
      continue;
    }
    LiftedSegment seg;
    seg.start_time_s = t0;
    seg.first_source = static_cast<std::int64_t>(a);
    seg.last_source = static_cast<std::int64_t>(b);
    seg.flipped_frames = grid.flipped;
    const std::int64_t first_index = F[a]->frame_index;
    for (std::int64_t q = 0; q < slots; ++q)
      if (!grid.present[q] && first_index >= 0)  // the source indices advance one per period
        seg.bridged_source_frames.push_back(first_index + static_cast<std::int64_t>(std::llround(q * period * fps)));
    if (cues_possible) {
      seg.cues.image_width = image_size.width;
      seg.cues.image_height = image_size.height;
      seg.cues.world_from_camera = res.camera.world_from_camera;
    }
    per_output_frame(seg, grid, out, cues_possible, o);
    seg.motion.motion = std::move(out);
    res.segments.push_back(std::move(seg));
  }
  return res;
}

}  // namespace oad2d::lift
