#pragma once
// Synthetic-occlusion benchmark: paste moving grey rectangles over the people of a real clip
// and measure how far the landmarks of the occluded run land from those of the clean run.
//
// Occluders (per reference person and frame, from the clean run's landmark box B):
//   a grey (128) rectangle 0.7·B.width × 0.45·B.height that sweeps horizontally across the
//   person, centre x = B.x + B.width·(0.5 + 0.6·sin(2π·t / period)), alternately over the
//   lower body (legs) and the upper body (torso and arms), switching every period.
// Error (per frame, per reference person, per joint): the reference joint's distance to the
// same joint of the occluded run's nearest pose (hip centres within 0.5·B.height; otherwise
// the person counts as missed), in pixels and as a fraction of B.height. Joints are scored
// when the reference saw them (visibility ≥ 0.5) and the occluder covered them.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "oad2d/vision/pose_output.hpp"

namespace oad2d::vision {

struct OccluderPlan {
  // frame index → occluder rectangles on that frame (pixels)
  std::map<std::int64_t, std::vector<cv::Rect>> rects;
};

struct OccluderOptions {
  int period_frames = 40;
  float width_fraction = 0.7f, height_fraction = 0.45f;
  float sweep = 0.6f;
  int min_track_frames = 30;  // people seen on fewer clean frames get no occluder
  int max_people = 4;         // the longest tracks
};

// Plans occluders over the people of a clean run.
OccluderPlan plan_occluders(const std::vector<PoseRecord>& clean, const OccluderOptions& o = {});
// Draws the frame's occluders (grey, filled) into `image`.
void paste_occluders(cv::Mat& image, const OccluderPlan& plan, std::int64_t frame_index);

struct OcclusionErrorStats {
  std::int64_t persons = 0;        // (frame, reference person) pairs with an occluder
  std::int64_t missed = 0;         // of those, no pose of the occluded run near the person
  std::int64_t joints = 0;         // occluded, reference-visible joints scored
  double mean_px = 0, median_px = 0, mean_rel = 0;  // over scored joints of found persons
  double pck10 = 0;                // fraction of scored joints within 0.1·B.height (missed → 0)
  double all_joints_mean_px = 0;   // every reference-visible joint of the found persons
};

OcclusionErrorStats occlusion_error(const std::vector<PoseRecord>& clean,
                                    const std::vector<PoseRecord>& occluded, const OccluderPlan& plan);

}  // namespace oad2d::vision
