#pragma once
// BlazePose person detector (pose_detection.tflite) and the SSD post-processing around it,
// following MediaPipe's pose_detection_cpu graph. The option values below are the ones in the
// graph shipped with the @mediapipe/pose npm package (decoded from its wasm bundle; they match
// mediapipe/modules/pose_detection/pose_detection_cpu.pbtxt):
//
//   ImageToTensor         224×224, keep aspect ratio (letterbox, centred, zero border), RGB
//                         values mapped to [-1, 1]
//   SsdAnchors            num_layers 5, min_scale 0.1484375, max_scale 0.75, input 224×224,
//                         anchor offset 0.5, strides 8,16,32,32,32, aspect_ratios {1.0},
//                         interpolated_scale_aspect_ratio 1.0 (default), fixed_anchor_size
//                         → 28²·2 + 14²·2 + 7²·6 = 2254 anchors
//   TensorsToDetections   1 class, 2254 boxes, 12 coords (box x,y,w,h + 4 keypoints x,y; the
//                         "reverse" x-first order), scales 224, sigmoid score clipped to
//                         ±100, min_score_thresh 0.5
//   NonMaxSuppression     WEIGHTED, IoU, min_suppression_threshold 0.3
//   DetectionLetterboxRemoval
//
// Model tensors: input (1, 224, 224, 3) float32 NHWC; outputs (1, 2254, 12) regressors and
// (1, 2254, 1) score logits (matched by shape, not by order).
//
// A Detection is normalised to the image it was detected in: x in [0,1] across the width,
// y across the height, MediaPipe's convention (x·W is a position in pixels with the origin at
// the image's top-left corner, so pixel centre c is at (c + 0.5) / W).
// The 4 keypoints: 0 mid-hip centre, 1 a point whose distance from 0 encodes the full-body
// size and whose direction the body's rotation, 2 mid-shoulder centre, 3 the same for the
// upper body.
//
//   oad2d::vision::PoseDetector det({"models/.../pose_detection.tflite"});
//   for (const auto& d : det.detect(frame.image)) { ... d.score, d.keypoints[0] ... }
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace oad2d::vision {

class TfliteExecutor;

// ---- SSD anchors (MediaPipe SsdAnchorsCalculator) ------------------------------------------

struct SsdAnchorOptions {
  int input_width = 224, input_height = 224;
  float min_scale = 0.1484375f, max_scale = 0.75f;
  float anchor_offset_x = 0.5f, anchor_offset_y = 0.5f;
  int num_layers = 5;
  std::vector<int> strides{8, 16, 32, 32, 32};
  std::vector<float> aspect_ratios{1.0f};
  bool reduce_boxes_in_lowest_layer = false;
  float interpolated_scale_aspect_ratio = 1.0f;
  bool fixed_anchor_size = true;
};

struct Anchor {
  float x_center = 0, y_center = 0, w = 1, h = 1;  // normalised to the model input
};

// Layers with equal strides are merged into one feature map (their anchors interleaved per
// cell), as MediaPipe does. UsageError for inconsistent options.
std::vector<Anchor> ssd_anchors(const SsdAnchorOptions& options = {});

// ---- decoding --------------------------------------------------------------------------------

struct Detection {
  float xmin = 0, ymin = 0, width = 0, height = 0;  // normalised box (the face for BlazePose)
  float score = 0;
  std::vector<cv::Point2f> keypoints;              // normalised
};

struct DetectionDecodeOptions {
  int num_boxes = 2254;
  int num_coords = 12;
  int box_coord_offset = 0;
  int keypoint_coord_offset = 4;
  int num_keypoints = 4;
  int num_values_per_keypoint = 2;
  float x_scale = 224, y_scale = 224, w_scale = 224, h_scale = 224;
  bool reverse_output_order = true;  // x before y in the raw tensor
  bool sigmoid_score = true;
  float score_clipping_thresh = 100.0f;
  float min_score_thresh = 0.5f;
};

// raw_boxes: num_boxes × num_coords, raw_scores: num_boxes (one class). Returns the boxes whose
// score reaches min_score_thresh, in anchor order, normalised to the model input.
std::vector<Detection> decode_detections(const float* raw_boxes, const float* raw_scores,
                                         const std::vector<Anchor>& anchors,
                                         const DetectionDecodeOptions& options = {});

// Intersection over union of the two boxes (0 when they do not intersect).
float box_iou(const Detection& a, const Detection& b);

// MediaPipe's WEIGHTED non-maximum suppression: take the best remaining detection, gather
// every remaining detection whose IoU with it exceeds `min_suppression_threshold` (itself
// included), and output the best one with its box and keypoints replaced by the
// score-weighted means of the group (score unchanged). Repeats until none remain.
// max_detections < 0: no limit.
std::vector<Detection> weighted_nms(const std::vector<Detection>& detections,
                                    float min_suppression_threshold = 0.3f,
                                    int max_detections = -1);

// Letterbox padding as fractions of the padded (model input) side: left, top, right, bottom.
struct LetterboxPadding {
  float left = 0, top = 0, right = 0, bottom = 0;
};

// MediaPipe's letterbox for keep_aspect_ratio: the image is fitted into the output aspect,
// centred; the padding is symmetric.
LetterboxPadding letterbox_padding(int image_width, int image_height, int out_width,
                                   int out_height);

// Maps detections on the letterboxed input back to the image without the padding
// (DetectionLetterboxRemovalCalculator).
void remove_letterbox(std::vector<Detection>& detections, const LetterboxPadding& padding);

// ---- the detector ----------------------------------------------------------------------------

struct PoseDetectorOptions {
  std::string model_path;          // pose_detection.tflite ("" → looked up, see model_paths)
  float min_score = 0.5f;          // the package's min_score_thresh
  float nms_threshold = 0.3f;
  int max_detections = -1;         // MediaPipe keeps only the first; we keep all people
  int workers = 1;                 // threads detect_with_regions shares its looks among
};

class PoseDetector {
 public:
  explicit PoseDetector(const PoseDetectorOptions& options = {});
  ~PoseDetector();
  PoseDetector(PoseDetector&&) noexcept;
  PoseDetector& operator=(PoseDetector&&) noexcept;

  // Detections normalised to `bgr` (CV_8UC3), best first.
  std::vector<Detection> detect(const cv::Mat& bgr) const;
  // Detections inside `region` of the image (clipped to it), normalised to the whole image.
  // Used to look at small people: the region is letterboxed to 224×224 on its own.
  std::vector<Detection> detect_in_region(const cv::Mat& bgr, cv::Rect region) const;
  // detect(bgr) followed by detect_in_region(bgr, r) for every r, concatenated in that order,
  // the looks shared among `workers` threads (each with its own copy of the network).
  // Not safe to call from two threads at once.
  std::vector<Detection> detect_with_regions(const cv::Mat& bgr, const std::vector<cv::Rect>& regions) const;

  const PoseDetectorOptions& options() const { return options_; }
  const std::string& model_path() const { return model_path_; }

 private:
  std::vector<Detection> run(const cv::Mat& bgr_region, TfliteExecutor& exec) const;
  std::vector<Detection> region_detections(const cv::Mat& bgr, cv::Rect region, TfliteExecutor& exec) const;

  PoseDetectorOptions options_;
  std::string model_path_;
  std::vector<Anchor> anchors_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace oad2d::vision
