// The track-quality gate of the back end (back_end.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>

#include "oad2d/pipeline/back_end.hpp"

namespace oad2d::pipeline {

namespace {

// The value of v at index n / `divisor` in sorted order (2: the median, 10: the value below
// which a tenth lies); 0 for an empty v.
double order_statistic(std::vector<double> v, std::size_t divisor) {
  if (v.empty()) return 0;
  const std::size_t k = v.size() / divisor;
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

double pose_inconsistency(const vision::PoseLandmarks& pose) {
  const int n = static_cast<int>(std::min(pose.image.size(), pose.world.size()));
  if (n < 4) return 0;
  Eigen::MatrixXd W(n, 3), I(n, 2);
  for (int k = 0; k < n; ++k) {
    W.row(k) << pose.world[k].x, pose.world[k].y, pose.world[k].z;
    I.row(k) << pose.image[k].x, pose.image[k].y;
  }
  W.rowwise() -= W.colwise().mean();
  I.rowwise() -= I.colwise().mean();
  const Eigen::MatrixXd A = W.colPivHouseholderQr().solve(I);  // 3×2: the affine camera
  const double spread = I.rowwise().norm().mean();
  if (!(spread > 0)) return 0;
  return (I - W * A).rowwise().norm().mean() / spread;
}

TrackQuality track_quality(const vision::PersonTrack& track) {
  // BlazePose shoulders, elbows, wrists, hips, knees, ankles: the limbs a judgement reads.
  static const int kMajor[] = {11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28};
  std::vector<double> extents, inconsistency;
  double vis = 0;
  std::int64_t n = 0;
  for (const auto& f : track.frames) {
    const vision::PoseLandmarks& pose = f.person.pose;
    if (!f.person.observed || pose.image.size() != vision::kPoseLandmarkCount) continue;
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (const auto& p : pose.image) x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
    extents.push_back(std::max(x1 - x0, y1 - y0));
    if (const double x = pose_inconsistency(pose); std::isfinite(x)) inconsistency.push_back(x);
    if (pose.visibility.size() == vision::kPoseLandmarkCount) {
      for (int k : kMajor) vis += pose.visibility[k];
      n += static_cast<std::int64_t>(std::size(kMajor));
    }
  }
  TrackQuality q;
  q.median_extent_px = order_statistic(std::move(extents), 2);
  // At its best: a person is seen as a body in some frames at least (before a fall, between
  // occlusions), however a high view renders a lying body; furniture never is.
  q.pose_inconsistency = order_statistic(std::move(inconsistency), 10);
  q.visibility = n ? vis / n : 1.0;
  return q;
}

std::optional<std::string> gate_track(const vision::PersonTrack& track, cv::Size image_size, const TrackGate& gate,
                                      std::optional<TrackQuality>* quality) {
  char buf[200];
  if (track.duration_s() < gate.min_person_s) {
    std::snprintf(buf, sizeof buf, "seen for %.1f s only, shorter than the %.1f s a judgement needs", track.duration_s(),
                  gate.min_person_s);
    return std::string(buf);
  }
  const TrackQuality q = track_quality(track);
  if (quality) *quality = q;
  if (image_size.height > 0 && q.median_extent_px < gate.min_extent_fraction * image_size.height) {
    std::snprintf(buf, sizeof buf, "seen too small to judge reliably (body %.0f px tall in a %d px frame)",
                  q.median_extent_px, image_size.height);
    return std::string(buf);
  }
  if (track.frames_seen() > 0 && vision::observed_fraction(track) < gate.min_observed_fraction)
    return std::string("mostly carried by optical flow rather than seen (likely a false detection or a hidden person)");
  if (q.pose_inconsistency > gate.max_pose_inconsistency) {
    std::snprintf(buf, sizeof buf,
                  "does not look like a person: its image landmarks are no view of a body (inconsistency %.2f, "
                  "people %.2f or less)",
                  q.pose_inconsistency, gate.max_pose_inconsistency);
    return std::string(buf);
  }
  if (q.visibility < gate.min_visibility) {
    std::snprintf(buf, sizeof buf, "body mostly hidden (mean visibility of the limbs %.2f)", q.visibility);
    return std::string(buf);
  }
  return std::nullopt;
}

}  // namespace oad2d::pipeline
