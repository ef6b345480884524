// BlazePose landmark post-processing (see blazepose_landmarks.hpp); the model runs in
// blazepose_landmark_model.cpp.
#include "oad2d/vision/blazepose_landmarks.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "oad2d/core/error.hpp"

namespace oad2d::vision {
namespace {

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

}  // namespace

std::vector<Landmark> decode_landmarks(const float* raw, int n, int input_width, int input_height) {
  std::vector<Landmark> out(n);
  for (int i = 0; i < n; ++i) {
    const float* r = raw + 5 * i;
    out[i].x = r[0] / input_width;
    out[i].y = r[1] / input_height;
    out[i].z = r[2] / input_width;  // normalize_z = 1, scaled like x
    out[i].visibility = sigmoid(r[3]);
    out[i].presence = sigmoid(r[4]);
  }
  return out;
}

void refine_landmarks_from_heatmap(std::vector<Landmark>& lms, const float* hm, int hm_h, int hm_w,
                                   int hm_c, int kernel_size, float min_confidence) {
  if (hm_c != static_cast<int>(lms.size()))
    throw Error("refine_landmarks_from_heatmap: " + std::to_string(hm_c) + " heatmap channels for " +
                std::to_string(lms.size()) + " landmarks");
  const int offset = (kernel_size - 1) / 2;
  for (int i = 0; i < hm_c; ++i) {
    Landmark& lm = lms[i];
    if (!std::isfinite(lm.x) || !std::isfinite(lm.y)) continue;
    // Truncation toward zero, as the int conversion in MediaPipe.
    const int col = static_cast<int>(lm.x * hm_w), row = static_cast<int>(lm.y * hm_h);
    // A point outside the heatmap keeps its regressed position. (A value in (-1, 0)
    // truncates to 0 and counts as inside, as in MediaPipe.)
    if (col < 0 || col >= hm_w || row < 0 || row >= hm_h) continue;
    const int c0 = std::max(0, col - offset), c1 = std::min(hm_w, col + offset + 1);
    const int r0 = std::max(0, row - offset), r1 = std::min(hm_h, row + offset + 1);
    float sum = 0, wc = 0, wr = 0, max_conf = 0;
    for (int r = r0; r < r1; ++r)
      for (int c = c0; c < c1; ++c) {
        const float conf = sigmoid(hm[(static_cast<std::size_t>(r) * hm_w + c) * hm_c + i]);
        sum += conf;
        max_conf = std::max(max_conf, conf);
        wc += c * conf;
        wr += r * conf;
      }
    if (max_conf >= min_confidence && sum > 0) {
      lm.x = wc / hm_w / sum;
      lm.y = wr / hm_h / sum;
    }
  }
}

std::vector<Landmark> project_landmarks(const std::vector<Landmark>& crop, const Roi& roi) {
  const float c = std::cos(roi.rotation), s = std::sin(roi.rotation);
  std::vector<Landmark> out = crop;
  for (auto& lm : out) {
    const float x = lm.x - 0.5f, y = lm.y - 0.5f;
    lm.x = (c * x - s * y) * roi.width + roi.x_center;
    lm.y = (s * x + c * y) * roi.height + roi.y_center;
    lm.z = lm.z * roi.width;
  }
  return out;
}

std::vector<cv::Point3f> project_world_landmarks(const float* raw, int n, float rotation) {
  const float c = std::cos(rotation), s = std::sin(rotation);
  std::vector<cv::Point3f> out(n);
  for (int i = 0; i < n; ++i) {
    const float x = raw[3 * i], y = raw[3 * i + 1];
    out[i] = {c * x - s * y, s * x + c * y, raw[3 * i + 2]};
  }
  return out;
}

Roi PoseLandmarks::next_roi(int W, int H) const {
  return roi_from_alignment_landmarks(aux[0], aux[1], W, H);
}

PoseLandmarks assemble_pose_landmarks(const float* raw_landmarks, const float* heatmap, int hm_h,
                                      int hm_w, const float* raw_world, float pose_flag,
                                      const Roi& roi, int W, int H) {
  std::vector<Landmark> crop = decode_landmarks(raw_landmarks);
  if (heatmap) refine_landmarks_from_heatmap(crop, heatmap, hm_h, hm_w, kPoseModelLandmarkCount);
  const std::vector<Landmark> img = project_landmarks(crop, roi);
  PoseLandmarks p;
  p.score = pose_flag;
  p.roi = roi;
  p.image.resize(kPoseLandmarkCount);
  p.visibility.resize(kPoseLandmarkCount);
  p.presence.resize(kPoseLandmarkCount);
  for (int i = 0; i < kPoseLandmarkCount; ++i) {
    const cv::Point2f px = norm_to_px({img[i].x, img[i].y}, W, H);
    p.image[i] = {px.x, px.y, img[i].z * W};
    p.visibility[i] = img[i].visibility;
    p.presence[i] = img[i].presence;
  }
  p.aux = {cv::Point2f(img[33].x, img[33].y), cv::Point2f(img[34].x, img[34].y)};
  std::vector<cv::Point3f> world =
      raw_world ? project_world_landmarks(raw_world, kPoseModelLandmarkCount, roi.rotation)
                : std::vector<cv::Point3f>(kPoseModelLandmarkCount);
  p.world.assign(world.begin(), world.begin() + kPoseLandmarkCount);
  return p;
}

PoseModelComplexity parse_pose_model_complexity(const std::string& name) {
  std::string n;
  for (char ch : name) n += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (n == "lite" || n == "0") return PoseModelComplexity::Lite;
  if (n == "full" || n == "1") return PoseModelComplexity::Full;
  if (n == "heavy" || n == "2") return PoseModelComplexity::Heavy;
  throw UsageError("unknown pose model '" + name + "' (expected lite, full or heavy)");
}

const char* pose_model_complexity_name(PoseModelComplexity c) {
  switch (c) {
    case PoseModelComplexity::Lite: return "lite";
    case PoseModelComplexity::Full: return "full";
    case PoseModelComplexity::Heavy: return "heavy";
  }
  return "full";
}

}  // namespace oad2d::vision
