#pragma once
// The per-frame landmark records of `oad2d pose` and their two files (written atomically).
//
// DIR/landmarks.npz — one row per (frame, person), N rows, frames in order, ids ascending:
//   frame_index  (N,)       int64    source frame index (frame.hpp)
//   time_s       (N,)       float64  presentation time, seconds
//   person_id    (N,)       int32    stable track id (0, 1, ... in order of appearance)
//   observed     (N,)       bool     false: the whole pose was carried by optical flow
//   score        (N,)       float32  pose flag of the landmark model (0 when not observed)
//   image        (N,33,3)   float32  x, y in image pixels (OpenCV pixel-centre origin), z in
//                                    the same pixel scale, relative to the hips
//   world        (N,33,3)   float32  metres, origin between the hips, camera-aligned axes
//                                    (x right, y down, z away from the camera)
//   visibility   (N,33)     float32  model visibility (sigmoid, smoothed)
//   presence     (N,33)     float32  model presence (sigmoid)
//   confidence   (N,33)     float32  per-joint confidence after occlusion completion
//   inferred     (N,33)     bool     position propagated (occluded / out of frame), not observed
// DIR/landmarks.json — the same, by frame (every processed frame appears, also with no person):
//   {"format": "oad2d-pose", "version": 1, "video", "width", "height", "fps", "frames",
//    "model", "flow", "person_found", "message", "person_ids", "joint_names",
//    "frames_data": [{"frame_index", "time_s", "people": [{"id", "observed", "score",
//        "image": [[x,y,z]...], "world": [...], "visibility": [...], "presence": [...],
//        "confidence": [...], "inferred": [0/1...]}]}]}
// Pixel values are rounded to 0.01 px, metres to 0.1 mm, scores to 1e-4 in the JSON only.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace oad2d::vision {

struct PoseRecord {
  std::int64_t frame_index = 0;
  double time_s = 0;
  int person_id = 0;
  bool observed = true;
  float score = 0;
  std::vector<cv::Point3f> image, world;         // 33 each
  std::vector<float> visibility, presence, confidence;
  std::vector<std::uint8_t> inferred;
};

struct PoseRunInfo {
  std::string video, model, flow;
  int width = 0, height = 0;
  double fps = 0;
  std::vector<std::pair<std::int64_t, double>> frames;  // (index, time) of every processed frame
};

// DIR/landmarks.npz and DIR/landmarks.json (DIR is created if missing).
void write_pose_outputs(const std::string& dir, const std::vector<PoseRecord>& records,
                        const PoseRunInfo& info);
// Reads a landmarks.npz back (InputError naming the file on a malformed one).
std::vector<PoseRecord> load_pose_records(const std::string& npz_path);

}  // namespace oad2d::vision
