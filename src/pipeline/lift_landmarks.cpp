#include "oad2d/pipeline/lift_landmarks.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include <Eigen/Dense>

#include "oad2d/core/error.hpp"
#include "oad2d/motion/resample.hpp"
#include "oad2d/skeleton/joint_maps.hpp"
#include "oad2d/trajectory/cues.hpp"

namespace oad2d::pipeline {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kParents22[22] = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19};

// BlazePose-33 landmark indices used here (MediaPipe order).
enum : int {
  kLShoulder = 11, kRShoulder = 12, kLHip = 23, kRHip = 24, kLKnee = 25, kRKnee = 26,
  kLAnkle = 27, kRAnkle = 28
};

Eigen::Vector3d lm(const std::array<float, 99>& w, int j) { return {w[3 * j], w[3 * j + 1], w[3 * j + 2]}; }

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

CameraUp estimate_up(const std::vector<std::array<float, 99>>& world,
                     const std::vector<std::array<float, 33>>& conf) {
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
  if (m.num_joints != 22) throw InputError("fix_bone_lengths: expected 22 joints");
  const std::int64_t T = m.frames();
  const bool has_conf = static_cast<std::int64_t>(m.confidence.size()) == T * 22;
  std::vector<double> len(22, 0.0);
  for (int j = 1; j < 22; ++j) {
    const int p = kParents22[j];
    std::vector<std::pair<double, double>> vw;
    vw.reserve(T);
    for (std::int64_t t = 0; t < T; ++t) {
      const float* a = m.joint(t, j);
      const float* b = m.joint(t, p);
      const double d = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
      const double w = has_conf ? std::min(m.confidence[t * 22 + j], m.confidence[t * 22 + p]) : 1.0;
      vw.emplace_back(d, std::max(w, 1e-3));
    }
    len[j] = weighted_median(std::move(vw));
    if (!std::isfinite(len[j])) len[j] = 0;
  }
  const std::vector<float> old = m.positions;
  for (std::int64_t t = 0; t < T; ++t) {
    for (int j = 1; j < 22; ++j) {  // parents precede children in HumanML3D order
      const int p = kParents22[j];
      const float* oj = old.data() + (t * 22 + j) * 3;
      const float* op = old.data() + (t * 22 + p) * 3;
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

LiftResult lift_landmarks(const LandmarkTrack& track, const LiftOptions& o) {
  LiftResult res;
  res.person_id = track.person_id;
  const std::string who = "person " + std::to_string(track.person_id);
  if (!(track.fps > 0)) throw InputError(who + ": frame rate must be > 0");
  if (!(o.target_fps > 0)) throw UsageError("lift_landmarks: target_fps must be > 0");
  const auto& F = track.frames;
  for (std::size_t i = 0; i < F.size(); ++i) {
    const auto where = [&] { return who + ", frame " + std::to_string(F[i].frame_index >= 0 ? F[i].frame_index : static_cast<std::int64_t>(i)); };
    if (!std::isfinite(F[i].time_s)) throw InputError(where() + ": non-finite time stamp");
    if (i > 0 && !(F[i].time_s > F[i - 1].time_s)) throw InputError(where() + ": time stamps must increase");
    for (float v : F[i].world)
      if (!std::isfinite(v)) throw InputError(where() + ": non-finite world landmark");
    for (float v : F[i].confidence)
      if (!std::isfinite(v)) throw InputError(where() + ": non-finite confidence");
  }
  if (F.empty()) return res;

  // 1–2. Camera up, from every frame of the track.
  {
    std::vector<std::array<float, 99>> w(F.size());
    std::vector<std::array<float, 33>> c(F.size());
    for (std::size_t i = 0; i < F.size(); ++i) {
      w[i] = F[i].world;
      for (int j = 0; j < 33; ++j) c[i][j] = F[i].confidence[j] * (F[i].inferred[j] ? static_cast<float>(o.inferred_weight) : 1.0f);
    }
    res.camera = estimate_up(w, c);
  }
  Eigen::Matrix3d M;
  {
    const auto& m = res.camera.world_from_camera;
    M << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  }
  const skeleton::JointMap& jm = skeleton::joint_map(skeleton::JointSetId::BlazePose33, skeleton::JointSetId::HumanML3D22);

  // 3. Segments: split where the time stamp jumps by more than max_gap_s.
  const double period = 1.0 / track.fps;
  std::vector<std::pair<std::size_t, std::size_t>> segs;  // [first, last]
  std::size_t s0 = 0;
  for (std::size_t i = 1; i <= F.size(); ++i) {
    if (i == F.size() || F[i].time_s - F[i - 1].time_s > o.max_gap_s + 0.5 * period) {
      segs.emplace_back(s0, i - 1);
      s0 = i;
    }
  }
  const bool cues_possible = track.image_width > 0 && track.image_height > 0;
  for (const auto& [a, b] : segs) {
    const double t0 = F[a].time_s;
    const std::int64_t slots = static_cast<std::int64_t>(std::llround((F[b].time_s - t0) * track.fps)) + 1;
    const double seg_len = (slots - 1) * period;
    if (seg_len < o.min_segment_s || slots < 2) {
      res.dropped.emplace_back(t0, F[b].time_s);
      continue;
    }
    std::vector<float> pos(slots * 66, 0.0f), conf(slots * 22, 0.0f);
    std::vector<char> present(slots, 0);
    std::vector<double> bx(slots, 0), by(slots, 0), bw(slots, 0), bh(slots, 0);
    std::vector<char> bvalid(slots, 0);
    std::vector<std::int64_t> slot_frame(slots, -1);
    const double cos_max_tilt = std::cos(o.max_trunk_tilt_deg * 3.14159265358979323846 / 180);
    std::int64_t flipped = 0;
    for (std::size_t i = a; i <= b; ++i) {
      const std::int64_t k = std::clamp<std::int64_t>(std::llround((F[i].time_s - t0) * track.fps), 0, slots - 1);
      // BlazePose world (camera axes) → motion frame, then → HumanML3D-22.
      std::array<float, 99> wm;
      std::array<float, 33> cs;
      for (int j = 0; j < 33; ++j) {
        const Eigen::Vector3d v = M * Eigen::Vector3d(F[i].world[3 * j], F[i].world[3 * j + 1], F[i].world[3 * j + 2]);
        for (int d = 0; d < 3; ++d) wm[3 * j + d] = static_cast<float>(v[d]);
        cs[j] = std::clamp(F[i].confidence[j], 0.0f, 1.0f) * (F[i].inferred[j] ? static_cast<float>(o.inferred_weight) : 1.0f);
      }
      skeleton::apply_joint_map(jm, wm.data(), cs.data(), 1, pos.data() + k * 66, conf.data() + k * 22,
                                skeleton::ConfidenceRule::Weighted);
      {
        const float* p = pos.data() + k * 66;
        const Eigen::Vector3d trunk(p[3 * 12] - p[0], p[3 * 12 + 1] - p[1], p[3 * 12 + 2] - p[2]);
        if (trunk.norm() > 1e-6 && trunk.y() / trunk.norm() < cos_max_tilt) {
          ++flipped;
          continue;  // upside down: missing (step 2b)
        }
      }
      present[k] = 1;
      slot_frame[k] = F[i].frame_index;
      if (cues_possible && F[i].has_image) {
        std::array<float, 99> im;
        for (int j = 0; j < 33; ++j) {
          im[3 * j] = F[i].image[3 * j];
          im[3 * j + 1] = F[i].image[3 * j + 1];
          im[3 * j + 2] = 0;
        }
        std::array<float, 66> ih;
        skeleton::apply_joint_map(jm, im.data(), 1, ih.data());
        double x0 = 1e18, x1 = -1e18, y0 = 1e18, y1 = -1e18;
        for (int j = 0; j < 22; ++j) {
          x0 = std::min(x0, double(ih[3 * j]));
          x1 = std::max(x1, double(ih[3 * j]));
          y0 = std::min(y0, double(ih[3 * j + 1]));
          y1 = std::max(y1, double(ih[3 * j + 1]));
        }
        if (std::isfinite(x0) && std::isfinite(y0) && y1 > y0) {
          bx[k] = 0.5 * (x0 + x1);
          by[k] = 0.5 * (y0 + y1);
          bw[k] = x1 - x0;
          bh[k] = y1 - y0;
          bvalid[k] = 1;
        }
      }
    }
    if (2 * flipped > static_cast<std::int64_t>(b - a + 1)) {
      res.dropped.emplace_back(t0, F[b].time_s);
      continue;
    }
    // Bridging, per joint: missing = absent frame or confidence < min_confidence.
    for (int j = 0; j < 22; ++j) {
      auto ok = [&](std::int64_t k) { return present[k] && conf[k * 22 + j] >= o.min_confidence; };
      auto anchor = [&](std::int64_t from, int dir, Eigen::Vector3d& v) {
        Eigen::Vector3d s = Eigen::Vector3d::Zero();
        double sw = 0;
        int n = 0;
        for (std::int64_t k = from; k >= 0 && k < slots && n < o.gap_context; k += dir) {
          if (!ok(k)) break;
          const double w = conf[k * 22 + j];
          s += w * Eigen::Vector3d(pos[k * 66 + 3 * j], pos[k * 66 + 3 * j + 1], pos[k * 66 + 3 * j + 2]);
          sw += w;
          ++n;
        }
        if (sw > 0) v = s / sw;
        return sw > 0;
      };
      std::int64_t k = 0;
      while (k < slots) {
        if (ok(k)) {
          ++k;
          continue;
        }
        std::int64_t e = k;
        while (e < slots && !ok(e)) ++e;  // [k, e) missing
        Eigen::Vector3d va, vb;
        const bool ha = k > 0 && anchor(k - 1, -1, va);
        const bool hb = e < slots && anchor(e, +1, vb);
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
          for (int d = 0; d < 3; ++d) pos[q * 66 + 3 * j + d] = static_cast<float>(v[d]);
          conf[q * 22 + j] = c;
        }
        k = e;
      }
    }
    // 4. Zero-phase Gaussian smoothing, confidence-weighted.
    if (o.smooth_sigma_s > 0) {
      const double sigma = o.smooth_sigma_s * track.fps;
      std::vector<double> x(slots), w(slots);
      for (int j = 0; j < 22; ++j) {
        for (std::int64_t q = 0; q < slots; ++q) w[q] = std::max(0.02, double(conf[q * 22 + j]));
        for (int d = 0; d < 3; ++d) {
          for (std::int64_t q = 0; q < slots; ++q) x[q] = pos[q * 66 + 3 * j + d];
          const auto s = trajectory::weighted_gaussian_smooth(x, w, sigma);
          for (std::int64_t q = 0; q < slots; ++q) pos[q * 66 + 3 * j + d] = static_cast<float>(s[q]);
        }
      }
    }
    // 5. Resample to the target rate.
    Motion dense;
    dense.fps = track.fps;
    dense.joint_set = "humanml3d22";
    dense.num_joints = 22;
    dense.positions = pos;
    dense.confidence = conf;
    Motion out = motion::resample(dense, o.target_fps);
    const std::int64_t T = out.frames();
    if (T < 2) {
      res.dropped.emplace_back(t0, F[b].time_s);
      continue;
    }
    // 6. Bone lengths; 7. root-relative.
    if (o.fix_bone_lengths) fix_bone_lengths(out);
    for (std::int64_t t = 0; t < T; ++t) {
      const float r0 = out.joint(t, 0)[0], r1 = out.joint(t, 0)[1], r2 = out.joint(t, 0)[2];
      for (int j = 0; j < 22; ++j) {
        float* p = out.joint(t, j);
        p[0] -= r0;
        p[1] -= r1;
        p[2] -= r2;
      }
    }
    LiftedSegment seg;
    seg.start_time_s = t0;
    seg.first_source = static_cast<std::int64_t>(a);
    seg.flipped_frames = flipped;
    seg.last_source = static_cast<std::int64_t>(b);
    seg.bridged.assign(T, 0);
    seg.motion.frame_confidence.assign(T, 0.0f);
    const std::int64_t first_index = F[a].frame_index;
    for (std::int64_t q = 0; q < slots; ++q)
      if (!present[q] && first_index >= 0) {
        // Frame indices of the missing slots, assuming the source indices advance one per period.
        seg.bridged_source_frames.push_back(first_index + static_cast<std::int64_t>(std::llround(q * period * track.fps)));
      }
    if (cues_possible) {
      seg.cues.image_width = track.image_width;
      seg.cues.image_height = track.image_height;
      seg.cues.world_from_camera = res.camera.world_from_camera;
      seg.cues.frames.resize(T);
    }
    for (std::int64_t t = 0; t < T; ++t) {
      double fc = 0;
      for (int j = 0; j < 22; ++j) fc += out.confidence[t * 22 + j];
      seg.motion.frame_confidence[t] = static_cast<float>(fc / 22);
      const double s = t * track.fps / o.target_fps;
      const std::int64_t lo = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(s + 1e-9)), 0, slots - 1);
      const std::int64_t hi = std::min<std::int64_t>(lo + 1, slots - 1);
      const double u = std::max(0.0, s - static_cast<double>(lo));
      if (!present[lo] || (u > 1e-9 && !present[hi])) seg.bridged[t] = 1;
      if (cues_possible) {
        trajectory::ImageCue& c = seg.cues.frames[t];
        if (bvalid[lo] && (u <= 1e-9 || bvalid[hi])) {
          const std::int64_t h2 = u > 1e-9 ? hi : lo;
          c.valid = true;
          c.bbox_cx = (1 - u) * bx[lo] + u * bx[h2];
          c.bbox_cy = (1 - u) * by[lo] + u * by[h2];
          c.bbox_w = (1 - u) * bw[lo] + u * bw[h2];
          c.bbox_h = (1 - u) * bh[lo] + u * bh[h2];
          c.confidence = seg.motion.frame_confidence[t];
        }
      }
    }
    out.joint_names.clear();
    seg.motion.motion = std::move(out);
    res.segments.push_back(std::move(seg));
  }
  return res;
}

}  // namespace oad2d::pipeline
