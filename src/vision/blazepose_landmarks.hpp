#pragma once
// BlazePose landmark model (pose_landmark_{lite,full,heavy}.tflite) and its post-processing,
// following MediaPipe's pose_landmark_by_roi_cpu / tensors_to_pose_landmarks_and_segmentation
// graphs (option values from the @mediapipe/pose package's graph):
//
//   ImageToTensor      the rotated ROI cropped to 256×256 (keep aspect ratio: the ROI is
//                      square in pixels, so no padding; border replicated), RGB in [0, 1]
//   model outputs      (matched by shape)
//                        landmarks        (1, 195)          39 × (x, y, z, visibility logit,
//                                                            presence logit), x/y/z in input
//                                                            pixels (0..256)
//                        pose flag        (1, 1)            pose presence, already a
//                                                            probability; present iff ≥ 0.5
//                        segmentation     (1, 256, 256, 1)  unused here
//                        heatmap          (1, 64, 64, 39)   logits, HWC
//                        world landmarks  (1, 117)          39 × (x, y, z) metres, hip-centred
//   TensorsToLandmarks x, y, z divided by 256; sigmoid on visibility and presence
//   RefineLandmarksFromHeatmap  kernel 7, min_confidence_to_refine 0.5 (tfjs-models' value;
//                      the graph leaves the proto default): inside the kernel around the
//                      landmark's heatmap cell, x = Σ col·σ(h) / Σ σ(h) / W (same for y) when
//                      max σ(h) ≥ 0.5; the window is clipped at the heatmap border
//   LandmarkProjection crop → image: rotate (u − ½, v − ½) by the ROI rotation, scale by the
//                      ROI size, add the centre; z scaled by the ROI width
//   WorldLandmarkProjection  (x, y) rotated by the ROI rotation, z unchanged
//   landmarks 0..32 are the pose, 33 and 34 the auxiliary alignment points (hip centre and
//   full-body scale point) for the next frame's ROI, 35..38 unused.
//
// Coordinates handed out (PoseLandmarks): image points in pixels of the frame with OpenCV's
// pixel-centre origin (frame.hpp): x_px = x_norm · W − ½; z in the same pixel scale as x,
// relative to the hips (smaller is nearer the camera). World points in metres, origin between
// the hips, axes aligned with the camera (x right, y down, z away from the camera).
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "oad2d/skeleton/joint_sets.hpp"
#include "oad2d/vision/blazepose_roi.hpp"

namespace oad2d::vision {

class TfliteExecutor;

constexpr int kPoseLandmarkCount = skeleton::kBlazePoseJoints;  // registry "blazepose33"
constexpr int kPoseModelLandmarkCount = 39;
constexpr int kPoseLandmarkInputSize = 256;
constexpr float kPosePresenceThreshold = 0.5f;
// PoseLandmarkModel::run_batch sends at most this many crops through the network at once.
// Measured (bench_pose BM_PoseLandmarkPeople, full model, 1 thread): 4 crops in one batch take
// 28 ms against 35 ms one by one, 8 take 232 ms against 69 ms: the first layers' activations
// of 8 crops (128×128×64 floats each, 4 MiB) no longer fit the cache.
constexpr std::size_t kMaxLandmarkBatch = 4;

struct Landmark {
  float x = 0, y = 0, z = 0;  // normalised (to the crop or the image, see where it comes from)
  float visibility = 0, presence = 0;
};

// TensorsToLandmarksCalculator: raw (n × 5) → normalised crop landmarks with sigmoid
// visibility / presence.
std::vector<Landmark> decode_landmarks(const float* raw, int num_landmarks = kPoseModelLandmarkCount,
                                       int input_width = kPoseLandmarkInputSize,
                                       int input_height = kPoseLandmarkInputSize);

// RefineLandmarksFromHeatmapCalculator on an HWC heatmap of logits with one channel per
// landmark (hm_channels must equal lms.size()).
void refine_landmarks_from_heatmap(std::vector<Landmark>& lms, const float* heatmap, int hm_height,
                                   int hm_width, int hm_channels, int kernel_size = 7,
                                   float min_confidence_to_refine = 0.5f);

// LandmarkProjectionCalculator: crop-normalised → image-normalised (z · roi.width).
std::vector<Landmark> project_landmarks(const std::vector<Landmark>& crop, const Roi& roi);

// WorldLandmarkProjectionCalculator: raw (n × 3) world points rotated by `rotation`.
std::vector<cv::Point3f> project_world_landmarks(const float* raw, int num_landmarks,
                                                 float rotation);

// One person's landmarks on one frame.
struct PoseLandmarks {
  float score = 0;                  // pose flag (presence probability)
  Roi roi;                          // the ROI the model looked at
  std::vector<cv::Point3f> image;   // 33, pixels (pixel-centre origin), z in x's pixel scale
  std::vector<float> visibility;    // 33, sigmoid
  std::vector<float> presence;      // 33, sigmoid
  std::vector<cv::Point3f> world;   // 33, metres
  std::array<cv::Point2f, 2> aux{}; // auxiliary landmarks 33, 34, image-normalised

  bool present() const { return score >= kPosePresenceThreshold; }
  // The ROI for the next frame from the auxiliary landmarks (pose_landmarks_to_roi).
  Roi next_roi(int image_width, int image_height) const;
};

// Fills a PoseLandmarks from the model's raw outputs (already in float32): landmarks 39×5,
// heatmap hm_h×hm_w×39 (may be null: no refinement), world 39×3, pose flag.
PoseLandmarks assemble_pose_landmarks(const float* raw_landmarks, const float* heatmap, int hm_height,
                                      int hm_width, const float* raw_world, float pose_flag,
                                      const Roi& roi, int image_width, int image_height);

// Normalised image point (corner origin) ↔ OpenCV pixel (centre origin).
inline cv::Point2f norm_to_px(cv::Point2f p, int W, int H) { return {p.x * W - 0.5f, p.y * H - 0.5f}; }
inline cv::Point2f px_to_norm(cv::Point2f p, int W, int H) {
  return {(p.x + 0.5f) / W, (p.y + 0.5f) / H};
}

// ---- the model ---------------------------------------------------------------------------------

enum class PoseModelComplexity { Lite, Full, Heavy };
PoseModelComplexity parse_pose_model_complexity(const std::string& name);  // lite|full|heavy
const char* pose_model_complexity_name(PoseModelComplexity c);

struct PoseLandmarkModelOptions {
  std::string model_path;  // "" → the packaged model of `complexity` (model_paths)
  PoseModelComplexity complexity = PoseModelComplexity::Full;
  bool refine_with_heatmap = true;
  // Threads that share a frame's crops in run_batch (the caller counts as one; each has its own
  // copy of the network, with one intra-op thread: the thread policy's streaming default).
  int workers = 1;
};

class PoseLandmarkModel {
 public:
  explicit PoseLandmarkModel(const PoseLandmarkModelOptions& options = {});
  ~PoseLandmarkModel();
  PoseLandmarkModel(PoseLandmarkModel&&) noexcept;
  PoseLandmarkModel& operator=(PoseLandmarkModel&&) noexcept;

  // Runs the model on the ROI of `bgr` (CV_8UC3). Check present() before using the points.
  PoseLandmarks run(const cv::Mat& bgr, const Roi& roi) const;
  // The same for several ROIs of one frame: item k equals run(bgr, rois[k]). The crops go
  // through the network in batches of at most kMaxLandmarkBatch, the batches shared among
  // `workers` threads, so a frame of N people costs much less than N runs
  // (bench/pose.cpp, BM_PoseLandmarkPeople). Not safe to call from two threads at once.
  std::vector<PoseLandmarks> run_batch(const cv::Mat& bgr, const std::vector<Roi>& rois) const;
  // The 256×256 RGB float input for `roi` (exposed for tests and benchmarks).
  cv::Mat crop_input(const cv::Mat& bgr, const Roi& roi) const;

  const std::string& model_path() const { return model_path_; }

 private:
  void run_one_batch(TfliteExecutor& exec, const cv::Mat& bgr, const std::vector<Roi>& rois,
                     std::size_t begin, std::size_t end, std::vector<PoseLandmarks>& poses) const;

  PoseLandmarkModelOptions options_;
  std::string model_path_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace oad2d::vision
