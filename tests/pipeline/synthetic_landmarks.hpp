#pragma once
// Test aid: what BlazePose would report for a synthetic HumanML3D-22 motion seen by a camera —
// per frame a TrackedPerson with 33 world landmarks (metres, hip-centred, camera axes x right,
// y down, z away), 33 image landmarks (px, pinhole) and the landmark box. The landmarks are
// placed so that the registry's BlazePose → SMPL map gives back (approximately) the input joints:
// hips, knees, ankles, shoulders, elbows, wrists copied; ears beside the head joint (SMPL head =
// mid-ear); face points in front of it; heel and toe around the foot joint (foot = 3/4 heel →
// toe); hand points past the wrist.
#include <array>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

#include "oad2d/core/motion.hpp"
#include "oad2d/vision/pose_tracker.hpp"

namespace oad2d::test {

struct SyntheticCamera {
  // Level camera at `position` (world, Y up) looking along −Z; pinhole focal `focal` px.
  cv::Point3d position{0, 1.6, 6.0};
  double focal = 520;
  int width = 640, height = 480;
  // World → camera (OpenCV axes): x right = world x, y down = −world y, z forward = −world z.
  cv::Point3d to_camera(const cv::Point3d& p) const {
    return {p.x - position.x, -(p.y - position.y), -(p.z - position.z)};
  }
  cv::Point2f project(const cv::Point3d& c) const {
    return {static_cast<float>(focal * c.x / c.z + width / 2.0), static_cast<float>(focal * c.y / c.z + height / 2.0)};
  }
};

inline cv::Point3d unit(const cv::Point3d& v) {
  const double n = std::sqrt(v.dot(v));
  return n > 1e-9 ? v * (1.0 / n) : cv::Point3d(0, 0, 0);
}

// The 33 BlazePose landmarks (world frame, Y up) of HumanML3D-22 frame t.
inline std::array<cv::Point3d, 33> blazepose_from_hml22(const Motion& m, std::int64_t t) {
  auto J = [&](int j) {
    const float* p = m.joint(t, j);
    return cv::Point3d(p[0], p[1], p[2]);
  };
  std::array<cv::Point3d, 33> b{};
  const cv::Point3d lateral = unit(J(16) - J(17));           // right → left shoulder
  const cv::Point3d up = unit(J(12) - J(0));                  // pelvis → neck
  const cv::Point3d forward = unit(lateral.cross(up));        // facing direction
  const cv::Point3d head = J(15);
  b[0] = head + forward * 0.10 - up * 0.02;                   // nose
  const double eye_off[3] = {0.02, 0.032, 0.045};
  for (int k = 0; k < 3; ++k) {
    b[1 + k] = head + forward * 0.08 + up * 0.03 + lateral * eye_off[k];  // left eye inner/eye/outer
    b[4 + k] = head + forward * 0.08 + up * 0.03 - lateral * eye_off[k];  // right
  }
  b[7] = head + lateral * 0.075;   // left ear
  b[8] = head - lateral * 0.075;   // right ear
  b[9] = head + forward * 0.09 - up * 0.05 + lateral * 0.025;
  b[10] = head + forward * 0.09 - up * 0.05 - lateral * 0.025;
  b[11] = J(16), b[12] = J(17), b[13] = J(18), b[14] = J(19), b[15] = J(20), b[16] = J(21);
  for (int side = 0; side < 2; ++side) {
    const cv::Point3d wrist = J(20 + side), elbow = J(18 + side);
    const cv::Point3d along = unit(wrist - elbow);
    const double s = side == 0 ? 1 : -1;
    b[17 + side] = wrist + along * 0.08 - lateral * (0.02 * s);  // pinky
    b[19 + side] = wrist + along * 0.09 + lateral * (0.02 * s);  // index
    b[21 + side] = wrist + along * 0.05 + lateral * (0.03 * s);  // thumb
  }
  b[23] = J(1), b[24] = J(2), b[25] = J(4), b[26] = J(5), b[27] = J(7), b[28] = J(8);
  for (int side = 0; side < 2; ++side) {
    const cv::Point3d ankle = J(7 + side), foot = J(10 + side);
    const cv::Point3d heel = ankle + unit(ankle - foot) * 0.05 - up * 0.04;
    b[29 + side] = heel;
    b[31 + side] = heel + (foot - heel) * (1.0 / 0.75);
  }
  return b;
}

// One TrackedPerson per motion frame, as the front end would hand them over.
inline std::vector<vision::TrackedPerson> synthetic_tracked_person(const Motion& m, const SyntheticCamera& cam,
                                                                  int id = 0, float confidence = 0.95f) {
  std::vector<vision::TrackedPerson> out;
  for (std::int64_t t = 0; t < m.frames(); ++t) {
    const auto b = blazepose_from_hml22(m, t);
    std::array<cv::Point3d, 33> c;
    for (int j = 0; j < 33; ++j) c[j] = cam.to_camera(b[j]);
    const cv::Point3d mid_hip = (c[23] + c[24]) * 0.5;
    vision::TrackedPerson p;
    p.id = id;
    p.observed = true;
    p.pose.score = 0.99f;
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (int j = 0; j < 33; ++j) {
      const cv::Point2f px = cam.project(c[j]);
      p.pose.image.emplace_back(px.x, px.y, static_cast<float>((c[j].z - mid_hip.z) * cam.focal / mid_hip.z));
      const cv::Point3d w = c[j] - mid_hip;
      p.pose.world.emplace_back(static_cast<float>(w.x), static_cast<float>(w.y), static_cast<float>(w.z));
      x0 = std::min(x0, px.x), y0 = std::min(y0, px.y), x1 = std::max(x1, px.x), y1 = std::max(y1, px.y);
    }
    p.pose.visibility.assign(33, confidence);
    p.pose.presence.assign(33, confidence);
    p.confidence.assign(33, confidence);
    p.inferred.assign(33, 0);
    p.box = cv::Rect2f(x0, y0, x1 - x0, y1 - y0);
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace oad2d::test
