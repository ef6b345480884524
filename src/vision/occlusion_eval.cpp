// Synthetic-occlusion benchmark helpers (see occlusion_eval.hpp).
#include "oad2d/vision/occlusion_eval.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "oad2d/vision/pose_tracker.hpp"

namespace oad2d::vision {
namespace {

constexpr int kLeftHip = 23, kRightHip = 24;

cv::Point2f hip_center(const PoseRecord& r) {
  return {0.5f * (r.image[kLeftHip].x + r.image[kRightHip].x),
          0.5f * (r.image[kLeftHip].y + r.image[kRightHip].y)};
}

bool covered(const std::vector<cv::Rect>& rects, const cv::Point3f& p) {
  for (const auto& r : rects)
    if (p.x >= r.x && p.x < r.x + r.width && p.y >= r.y && p.y < r.y + r.height) return true;
  return false;
}

}  // namespace

OccluderPlan plan_occluders(const std::vector<PoseRecord>& clean, const OccluderOptions& o) {
  std::map<int, int> counts;
  for (const auto& r : clean)
    if (r.observed) ++counts[r.person_id];
  std::vector<std::pair<int, int>> people(counts.begin(), counts.end());
  std::sort(people.begin(), people.end(), [](auto& a, auto& b) { return a.second > b.second; });
  std::vector<int> chosen;
  for (const auto& [id, n] : people)
    if (n >= o.min_track_frames && static_cast<int>(chosen.size()) < o.max_people) chosen.push_back(id);

  OccluderPlan plan;
  std::map<int, int> phase;  // frames since the person's first occluded frame
  for (const auto& r : clean) {
    if (!r.observed || std::find(chosen.begin(), chosen.end(), r.person_id) == chosen.end()) continue;
    const cv::Rect2f b = landmark_box(r.image, r.visibility, 0.5f);
    if (b.height < 8) continue;
    const int t = phase[r.person_id]++;
    const double angle = 2 * M_PI * t / std::max(1, o.period_frames);
    const bool lower = (t / std::max(1, o.period_frames)) % 2 == 0;
    const float w = o.width_fraction * b.width, h = o.height_fraction * b.height;
    const float cx = b.x + b.width * (0.5f + o.sweep * static_cast<float>(std::sin(angle)));
    const float y = lower ? b.y + 0.55f * b.height : b.y + 0.1f * b.height;
    plan.rects[r.frame_index].emplace_back(static_cast<int>(std::lround(cx - w / 2)),
                                           static_cast<int>(std::lround(y)),
                                           std::max(2, static_cast<int>(std::lround(w))),
                                           std::max(2, static_cast<int>(std::lround(h))));
  }
  return plan;
}

void paste_occluders(cv::Mat& image, const OccluderPlan& plan, std::int64_t frame_index) {
  const auto it = plan.rects.find(frame_index);
  if (it == plan.rects.end()) return;
  for (const auto& r : it->second) cv::rectangle(image, r, cv::Scalar(128, 128, 128), cv::FILLED);
}

OcclusionErrorStats occlusion_error(const std::vector<PoseRecord>& clean,
                                    const std::vector<PoseRecord>& occluded, const OccluderPlan& plan) {
  std::map<std::int64_t, std::vector<const PoseRecord*>> by_frame;
  for (const auto& r : occluded) by_frame[r.frame_index].push_back(&r);
  OcclusionErrorStats s;
  std::vector<double> errs;
  double sum_rel = 0, sum_all = 0;
  std::int64_t n_all = 0, within = 0;
  for (const auto& ref : clean) {
    const auto pit = plan.rects.find(ref.frame_index);
    if (!ref.observed || pit == plan.rects.end()) continue;
    const cv::Rect2f b = landmark_box(ref.image, ref.visibility, 0.5f);
    const cv::Point2f hc = hip_center(ref);
    // Only the people the plan covers: an occluder must touch this person's box.
    bool mine = false;
    for (const auto& r : pit->second)
      if ((cv::Rect2f(r) & b).area() > 0) mine = true;
    if (!mine || b.height < 8) continue;
    ++s.persons;
    const PoseRecord* best = nullptr;
    float best_d = 0.5f * b.height;
    for (const PoseRecord* o : by_frame[ref.frame_index]) {
      const float d = static_cast<float>(cv::norm(hip_center(*o) - hc));
      if (d <= best_d) {
        best_d = d;
        best = o;
      }
    }
    std::int64_t scored_here = 0;
    for (int j = 0; j < static_cast<int>(ref.image.size()); ++j) {
      if (ref.visibility[j] < 0.5f) continue;
      const bool hid = covered(pit->second, ref.image[j]);
      if (best) {
        const double e = std::hypot(best->image[j].x - ref.image[j].x, best->image[j].y - ref.image[j].y);
        sum_all += e;
        ++n_all;
        if (hid) {
          errs.push_back(e);
          sum_rel += e / b.height;
          if (e <= 0.1 * b.height) ++within;
        }
      }
      if (hid) ++scored_here;
    }
    if (!best) ++s.missed;
    s.joints += scored_here;
  }
  if (!errs.empty()) {
    double sum = 0;
    for (double e : errs) sum += e;
    s.mean_px = sum / errs.size();
    s.mean_rel = sum_rel / errs.size();
    std::nth_element(errs.begin(), errs.begin() + errs.size() / 2, errs.end());
    s.median_px = errs[errs.size() / 2];
  }
  s.pck10 = s.joints > 0 ? static_cast<double>(within) / s.joints : 0.0;
  s.all_joints_mean_px = n_all > 0 ? sum_all / n_all : 0.0;
  return s;
}

}  // namespace oad2d::vision
