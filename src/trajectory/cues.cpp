#include "oad2d/trajectory/cues.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Dense>

#include "oad2d/core/error.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/skeleton/joint_sets.hpp"

namespace oad2d::trajectory {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d mat(const std::array<double, 9>& m) {
  Eigen::Matrix3d r;
  r << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return r;
}

Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace

double cue_focal_px(const ImageCues& cues) {
  if (cues.focal_px > 0) return cues.focal_px;
  if (cues.image_width <= 0) throw InputError("image cues: image width is not set");
  const double hfov = std::clamp(cues.hfov_deg, 5.0, 170.0) * kPi / 180.0;
  return cues.image_width / (2.0 * std::tan(hfov / 2.0));
}

std::vector<double> weighted_gaussian_smooth(const std::vector<double>& x,
                                             const std::vector<double>& w, double sigma) {
  const std::int64_t T = static_cast<std::int64_t>(x.size());
  if (static_cast<std::int64_t>(w.size()) != T) throw Error("weighted_gaussian_smooth: size mismatch");
  std::vector<double> out(T, 0.0);
  std::vector<char> defined(T, 0);
  const int radius = sigma > 0 ? static_cast<int>(std::ceil(3 * sigma)) : 0;
  for (std::int64_t t = 0; t < T; ++t) {
    // Weighted local linear fit a + b (k − t) with Gaussian × w weights; the value is a. Unlike a
    // weighted mean it has no bias on a ramp next to a gap or at the ends of the signal.
    double s0 = 0, s1 = 0, s2 = 0, sx = 0, sxk = 0;
    bool left = false, right = false, self = w[t] > 0;
    for (std::int64_t k = std::max<std::int64_t>(0, t - radius); k <= std::min(T - 1, t + radius); ++k) {
      if (!(w[k] > 0)) continue;
      const double d = static_cast<double>(k - t);
      const double g = sigma > 0 ? std::exp(-0.5 * d * d / (sigma * sigma)) * w[k] : w[k];
      left = left || k < t;
      right = right || k > t;
      s0 += g;
      s1 += g * d;
      s2 += g * d * d;
      sx += g * x[k];
      sxk += g * d * x[k];
    }
    // Inside a hole with samples on one side only: no extrapolation, the fill below bridges it.
    if (!(s0 > 1e-9) || (!self && !(left && right))) continue;
    const double det = s0 * s2 - s1 * s1;
    // Samples on one point only, or too lopsided for a slope: the weighted mean.
    out[t] = det > 1e-6 * s0 * s0 ? (s2 * sx - s1 * sxk) / det : sx / s0;
    defined[t] = 1;
  }
  // Frames with no weighted sample within reach: linear between the nearest defined frames
  // (held constant beyond the ends), so a missing stretch gets no step.
  std::int64_t prev = -1;
  for (std::int64_t t = 0; t < T; ++t) {
    if (defined[t]) {
      if (prev + 1 < t) {
        for (std::int64_t k = prev + 1; k < t; ++k) {
          if (prev < 0) {
            out[k] = out[t];
          } else {
            const double a = static_cast<double>(k - prev) / static_cast<double>(t - prev);
            out[k] = (1 - a) * out[prev] + a * out[t];
          }
        }
      }
      prev = t;
    }
  }
  if (prev < 0) return std::vector<double>(T, 0.0);
  for (std::int64_t k = prev + 1; k < T; ++k) out[k] = out[prev];
  return out;
}

CueRoots cue_root_positions(const Motion& rr, const ImageCues& cues) {
  const std::int64_t T = rr.frames();
  if (rr.num_joints != skeleton::kHumanML3DJoints) throw InputError("image cues: motion must have 22 joints");
  if (static_cast<std::int64_t>(cues.frames.size()) != T)
    throw InputError("image cues: " + std::to_string(cues.frames.size()) + " cues for " +
                     std::to_string(T) + " frames");
  CueRoots out;
  out.root.assign(T, {0, 0, 0});
  out.weight.assign(T, 0.0);
  // Contacts-only cue sets (no box anywhere) need no camera.
  if (std::none_of(cues.frames.begin(), cues.frames.end(), [](const ImageCue& c) { return c.valid; })) return out;
  const double f = cue_focal_px(cues);
  const Eigen::Matrix3d W = mat(cues.world_from_camera);
  const Eigen::Matrix3d C = W.transpose();
  const double cx0 = cues.image_width / 2.0, cy0 = cues.image_height / 2.0;
  for (std::int64_t t = 0; t < T; ++t) {
    const ImageCue& c = cues.frames[t];
    if (!c.valid || !(c.bbox_h > 2.0) || !std::isfinite(c.bbox_cx) || !std::isfinite(c.bbox_cy)) continue;
    double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
    const float* r = rr.joint(t, 0);
    for (int j = 0; j < skeleton::kHumanML3DJoints; ++j) {
      const float* p = rr.joint(t, j);
      const Eigen::Vector3d q = C * Eigen::Vector3d(p[0] - r[0], p[1] - r[1], p[2] - r[2]);
      xmin = std::min(xmin, q.x());
      xmax = std::max(xmax, q.x());
      ymin = std::min(ymin, q.y());
      ymax = std::max(ymax, q.y());
    }
    const double ey = ymax - ymin;
    // A body seen end-on (< 15 cm tall in the image direction) gives no usable scale.
    if (!(ey > 0.15)) continue;
    // First guess: the pose's extent seen at one depth (orthographic within the body).
    const double Z = f * ey / c.bbox_h;
    const double u = (c.bbox_cx - cx0) / f, v = (c.bbox_cy - cy0) / f;
    Eigen::Vector3d P(u * Z - 0.5 * (xmin + xmax), v * Z - 0.5 * (ymin + ymax), Z);
    // Then Gauss–Newton on the pinhole projection of the whole pose: the pelvis P whose
    // projected joint box has the observed centre and height (3 equations, 3 unknowns). This
    // removes the perspective error of the first guess (head nearer than feet under a tilted
    // camera, a lying body stretched in depth).
    std::array<Eigen::Vector3d, skeleton::kHumanML3DJoints> q;
    for (int j = 0; j < skeleton::kHumanML3DJoints; ++j) {
      const float* pj = rr.joint(t, j);
      q[j] = C * Eigen::Vector3d(pj[0] - r[0], pj[1] - r[1], pj[2] - r[2]);
    }
    auto box = [&](const Eigen::Vector3d& pel, Eigen::Vector3d& out3) {
      double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
      for (int j = 0; j < skeleton::kHumanML3DJoints; ++j) {
        const Eigen::Vector3d x = q[j] + pel;
        if (x.z() < 0.05) return false;
        const double uu = f * x.x() / x.z(), vv = f * x.y() / x.z();
        u0 = std::min(u0, uu);
        u1 = std::max(u1, uu);
        v0 = std::min(v0, vv);
        v1 = std::max(v1, vv);
      }
      out3 = {0.5 * (u0 + u1), 0.5 * (v0 + v1), v1 - v0};
      return true;
    };
    const Eigen::Vector3d target(c.bbox_cx - cx0, c.bbox_cy - cy0, c.bbox_h);
    for (int it = 0; it < 6; ++it) {
      Eigen::Vector3d b0;
      if (!box(P, b0)) break;
      const Eigen::Vector3d res = b0 - target;
      if (res.cwiseAbs().maxCoeff() < 1e-3) break;
      Eigen::Matrix3d Jm;
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d[k] = 1e-3 * std::max(1.0, P.z());
        Eigen::Vector3d b1;
        if (!box(P + d, b1)) {
          ok = false;
          break;
        }
        Jm.col(k) = (b1 - b0) / d[k];
      }
      if (!ok || std::abs(Jm.determinant()) < 1e-12) break;
      Eigen::Vector3d step = Jm.fullPivLu().solve(-res);
      // Damped: never move the depth by more than a quarter of itself in one iteration.
      const double lim = 0.25 * P.z();
      if (step.norm() > lim) step *= lim / step.norm();
      P += step;
    }
    const Eigen::Vector3d p = W * P;
    out.root[t] = {p.x(), p.y(), p.z()};
    out.weight[t] = std::clamp(static_cast<double>(c.confidence), 0.0, 1.0);
  }
  return out;
}

namespace {

// The axes the residual is weighted along, as columns in the motion frame: the camera's
// lateral and depth directions laid flat on the ground, and gravity's up. With the camera's own
// axes, a pitched camera's depth axis leans into the vertical, so the depth correction (box
// size, smoothed over cue_smoothing_s) moved the height that cue_weight_height = 0 is meant to
// leave to the CVAE and the planted feet: on NTU RGB+D's 20°-pitched views a standing person
// sank 0.2 m in the second before a fall as its drop leaked back through the smoothing (issue
// #20). Axes are orthonormal; a camera looking straight down takes its image "up" as depth.
Eigen::Matrix3d gravity_aligned_camera_axes(const Eigen::Matrix3d& world_from_camera) {
  const Eigen::Vector3d up(0, 1, 0);
  Eigen::Vector3d depth = world_from_camera.col(2);
  depth.y() = 0;
  if (depth.norm() < 1e-6) {
    depth = -world_from_camera.col(1);
    depth.y() = 0;
  }
  if (depth.norm() < 1e-6) return Eigen::Matrix3d::Identity();
  depth.normalize();
  Eigen::Vector3d lateral = up.cross(depth);
  if (lateral.dot(world_from_camera.col(0)) < 0) lateral = -lateral;
  Eigen::Matrix3d G;
  G.col(0) = lateral;
  G.col(1) = up;
  G.col(2) = depth;
  return G;
}

}  // namespace

std::vector<std::array<double, 3>> fuse_cues(const std::vector<std::array<double, 3>>& cvae,
                                             const Motion& rr, const ImageCues& cues,
                                             const PredictOptions& o, std::int64_t* used) {
  const std::int64_t T = rr.frames();
  if (static_cast<std::int64_t>(cvae.size()) != T) throw Error("fuse_cues: trajectory length mismatch");
  const CueRoots img = cue_root_positions(rr, cues);
  std::vector<std::array<double, 3>> out = cvae;
  if (o.lock_planted_feet) {
    // A foot planted at t−1 and t does not move, so the root's step is minus the foot's motion
    // relative to the root: step_t = f_{t−1} − f_t with f the foot (mean of ankle and toe) in
    // root-relative motion-frame coordinates. Both feet planted: the mean of the two. Other
    // frames keep the CVAE's step; the steps are re-integrated from frame 0.
    auto foot = [&](std::int64_t t, int ankle, int toe) {
      const float* a = rr.joint(t, ankle);
      const float* b = rr.joint(t, toe);
      return Eigen::Vector3d(0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2]));
    };
    std::vector<std::array<double, 3>> locked(T);
    if (T > 0) locked[0] = cvae[0];
    for (std::int64_t t = 1; t < T; ++t) {
      Eigen::Vector3d step = vec(cvae[t]) - vec(cvae[t - 1]);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n_lock = 0;
      const ImageCue& c0 = cues.frames[t - 1];
      const ImageCue& c1 = cues.frames[t];
      if (c0.contact_left == 1 && c1.contact_left == 1) {
        sum += foot(t - 1, 7, 10) - foot(t, 7, 10);
        ++n_lock;
      }
      if (c0.contact_right == 1 && c1.contact_right == 1) {
        sum += foot(t - 1, 8, 11) - foot(t, 8, 11);
        ++n_lock;
      }
      if (n_lock > 0) step = sum / n_lock;
      const Eigen::Vector3d p = vec(locked[t - 1]) + step;
      locked[t] = {p.x(), p.y(), p.z()};
    }
    out = locked;
  }
  const std::vector<std::array<double, 3>> base = out;
  double sw = 0;
  Eigen::Vector3d off = Eigen::Vector3d::Zero();
  std::int64_t n = 0;
  for (std::int64_t t = 0; t < T; ++t) {
    if (!(img.weight[t] > 0)) continue;
    off += img.weight[t] * (vec(img.root[t]) - vec(base[t]));
    sw += img.weight[t];
    ++n;
  }
  if (used) *used = n;
  const double fps = rr.fps > 0 ? rr.fps : motion::kMotionFps;
  const double sigma = std::max(0.0, o.cue_smoothing_s) * fps;
  if (n > 0) {
    off /= sw;
    const Eigen::Matrix3d W = gravity_aligned_camera_axes(mat(cues.world_from_camera));
    const Eigen::Matrix3d C = W.transpose();
    std::vector<double> rc[3];
    for (auto& v : rc) v.assign(T, 0.0);
    for (std::int64_t t = 0; t < T; ++t) {
      if (!(img.weight[t] > 0)) continue;
      const Eigen::Vector3d r = C * (vec(img.root[t]) - vec(base[t]) - off);
      for (int k = 0; k < 3; ++k) rc[k][t] = r[k];
    }
    const double wk[3] = {o.cue_weight_lateral, o.cue_weight_height, o.cue_weight_depth};
    std::vector<double> sm[3];
    for (int k = 0; k < 3; ++k) sm[k] = weighted_gaussian_smooth(rc[k], img.weight, sigma);
    for (std::int64_t t = 0; t < T; ++t) {
      const Eigen::Vector3d r(wk[0] * sm[0][t], wk[1] * sm[1][t], wk[2] * sm[2][t]);
      const Eigen::Vector3d p = vec(base[t]) + off + W * r;
      out[t] = {p.x(), p.y(), p.z()};
    }
  }
  return out;
}

std::array<double, 9> VirtualCamera::world_from_camera() const {
  const double c = std::cos(pitch_rad), s = std::sin(pitch_rad);
  // Columns: camera x, y (down), z (forward) in world coordinates; the camera looks along −Z,
  // pitched down by pitch_rad.
  return {1, 0, 0, 0, -c, -s, 0, s, -c};
}

VirtualCamera camera_for(const Motion& g, double distance, double height) {
  const std::int64_t T = g.frames();
  if (T == 0 || g.num_joints != skeleton::kHumanML3DJoints) throw InputError("camera_for: empty or non-HumanML3D motion");
  double xmin = 1e9, xmax = -1e9, zmin = 1e9, zmax = -1e9;
  for (std::int64_t t = 0; t < T; ++t)
    for (int j = 0; j < skeleton::kHumanML3DJoints; ++j) {
      const float* p = g.joint(t, j);
      xmin = std::min(xmin, double(p[0]));
      xmax = std::max(xmax, double(p[0]));
      zmin = std::min(zmin, double(p[2]));
      zmax = std::max(zmax, double(p[2]));
    }
  VirtualCamera cam;
  const double cx = 0.5 * (xmin + xmax), cz = 0.5 * (zmin + zmax);
  const double d = std::max(distance, 0.5 * (zmax - zmin) + 2.0);
  cam.position = {cx, height, cz + d};
  cam.pitch_rad = std::atan2(height - 0.9, d);
  // Focal length: the smaller of the nominal one and the one that keeps every joint inside.
  const Eigen::Matrix3d C = mat(cam.world_from_camera()).transpose();
  double mx = 1e-6, my = 1e-6;
  for (std::int64_t t = 0; t < T; ++t)
    for (int j = 0; j < skeleton::kHumanML3DJoints; ++j) {
      const float* p = g.joint(t, j);
      const Eigen::Vector3d q = C * (Eigen::Vector3d(p[0], p[1], p[2]) - vec(cam.position));
      if (q.z() < 0.5) continue;
      mx = std::max(mx, std::abs(q.x() / q.z()));
      my = std::max(my, std::abs(q.y() / q.z()));
    }
  const double nominal = cam.width / (2.0 * std::tan(cam.hfov_deg * kPi / 360.0));
  cam.focal_px = std::min(nominal, 0.95 * std::min(cam.width / 2.0 / mx, cam.height / 2.0 / my));
  return cam;
}

ImageCues simulate_cues(const Motion& g, const VirtualCamera& cam, double noise_px, double scale_noise,
                        std::mt19937_64& rng, bool with_contacts) {
  const std::int64_t T = g.frames();
  ImageCues cues;
  cues.image_width = cam.width;
  cues.image_height = cam.height;
  cues.focal_px = cam.focal_px > 0 ? cam.focal_px : cam.width / (2.0 * std::tan(cam.hfov_deg * kPi / 360.0));
  cues.hfov_deg = cam.hfov_deg;
  cues.world_from_camera = cam.world_from_camera();
  cues.frames.resize(T);
  const Eigen::Matrix3d C = mat(cues.world_from_camera).transpose();
  std::normal_distribution<double> n01(0.0, 1.0);
  const double f = cues.focal_px;
  const double fps = g.fps > 0 ? g.fps : motion::kMotionFps;
  for (std::int64_t t = 0; t < T; ++t) {
    double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
    bool ok = true;
    for (int j = 0; j < skeleton::kHumanML3DJoints; ++j) {
      const float* p = g.joint(t, j);
      const Eigen::Vector3d q = C * (Eigen::Vector3d(p[0], p[1], p[2]) - vec(cam.position));
      if (q.z() < 0.1) {
        ok = false;
        break;
      }
      const double u = f * q.x() / q.z() + cam.width / 2.0, v = f * q.y() / q.z() + cam.height / 2.0;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
    ImageCue& c = cues.frames[t];
    // Noise is drawn for every frame (also invalid ones) so the stream does not depend on validity.
    const double ex = n01(rng), ey = n01(rng), es = n01(rng);
    if (!ok) continue;
    c.valid = true;
    c.bbox_cx = 0.5 * (umin + umax) + noise_px * ex;
    c.bbox_cy = 0.5 * (vmin + vmax) + noise_px * ey;
    c.bbox_w = umax - umin;
    c.bbox_h = std::max(1.0, (vmax - vmin) * (1.0 + scale_noise * es));
    if (with_contacts) {
      auto planted = [&](int ankle, int toe) {
        const std::int64_t a = std::max<std::int64_t>(0, t - 1), b = std::min(T - 1, t + 1);
        double low = 1e9, speed = 0;
        for (int j : {ankle, toe}) {
          low = std::min(low, double(g.joint(t, j)[1]));
          if (b > a) {
            const float* p0 = g.joint(a, j);
            const float* p1 = g.joint(b, j);
            const double dx = p1[0] - p0[0], dy = p1[1] - p0[1], dz = p1[2] - p0[2];
            speed = std::max(speed, std::sqrt(dx * dx + dy * dy + dz * dz) * fps / double(b - a));
          }
        }
        return low < 0.06 && speed < 0.3 ? 1 : 0;
      };
      c.contact_left = planted(7, 10);
      c.contact_right = planted(8, 11);
    }
  }
  return cues;
}

}  // namespace oad2d::trajectory
