// PoseDetector: pose_detection.tflite on our TfliteExecutor, with MediaPipe's pre- and
// post-processing (blazepose_detector.hpp).
#include <algorithm>
#include <cstring>

#include "oad2d/core/error.hpp"
#include "oad2d/vision/blazepose_detector.hpp"
#include "oad2d/vision/image_ops.hpp"
#include "oad2d/vision/model_paths.hpp"
#include "oad2d/vision/tflite_executor.hpp"
#include "oad2d/vision/worker_executors.hpp"

namespace oad2d::vision {
namespace {

constexpr int kInputSize = 224;

// The output whose shape is (1, boxes, k) for the given k.
int find_output(const std::vector<TfliteTensorInfo>& outs, std::int64_t boxes, std::int64_t k) {
  for (std::size_t i = 0; i < outs.size(); ++i) {
    const auto& s = outs[i].shape;
    if (s.size() == 3 && s[0] == 1 && s[1] == boxes && s[2] == k) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

struct PoseDetector::Impl {
  std::unique_ptr<WorkerExecutors> execs;  // one executor per worker
  int boxes_output = -1, scores_output = -1;
  DetectionDecodeOptions decode;
};

PoseDetector::PoseDetector(const PoseDetectorOptions& options)
    : options_(options), impl_(std::make_unique<Impl>()) {
  // The packaged detector comes out of the packed assets by its name (model_paths.hpp).
  model_path_ = options.model_path.empty() ? pose_detector_model_path() : options.model_path;
  const TfliteModel model =
      options.model_path.empty() ? load_pose_detector_model() : load_tflite_file(model_path_);
  impl_->execs = std::make_unique<WorkerExecutors>(model, TfliteExecutorOptions{}, options.workers);
  const auto& ins = impl_->execs->first().inputs();
  if (ins.size() != 1 || ins[0].shape != std::vector<std::int64_t>{1, kInputSize, kInputSize, 3})
    throw InputError(model_path_, "not a BlazePose detector: expected one (1, 224, 224, 3) input");
  anchors_ = ssd_anchors();
  const auto n = static_cast<std::int64_t>(anchors_.size());
  impl_->boxes_output = find_output(impl_->execs->first().outputs(), n, 12);
  impl_->scores_output = find_output(impl_->execs->first().outputs(), n, 1);
  if (impl_->boxes_output < 0 || impl_->scores_output < 0)
    throw InputError(model_path_, "not a BlazePose detector: expected (1, " + std::to_string(n) +
                                      ", 12) and (1, " + std::to_string(n) + ", 1) outputs");
  impl_->decode.num_boxes = static_cast<int>(n);
  impl_->decode.min_score_thresh = options.min_score;
}

PoseDetector::~PoseDetector() = default;
PoseDetector::PoseDetector(PoseDetector&&) noexcept = default;
PoseDetector& PoseDetector::operator=(PoseDetector&&) noexcept = default;

std::vector<Detection> PoseDetector::run(const cv::Mat& bgr, TfliteExecutor& exec) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw UsageError("PoseDetector: expected a CV_8UC3 image");
  // MediaPipe's ImageToTensor with keep_aspect_ratio: the whole image as ROI, widened to the
  // square tensor aspect, sampled with warpAffine (bilinear, zero border).
  const int side = std::max(bgr.cols, bgr.rows);
  RotatedRoi roi;
  roi.center = {bgr.cols / 2.0f - 0.5f, bgr.rows / 2.0f - 0.5f};
  roi.size = cv::Size2f(static_cast<float>(side), static_cast<float>(side));
  const TransformedImage crop =
      crop_rotated(bgr, roi, {kInputSize, kInputSize}, cv::BORDER_CONSTANT, cv::Scalar());
  const cv::Mat input = to_float_rgb(crop.image, -1.0f, 1.0f);
  Array a(DType::Float32, {1, kInputSize, kInputSize, 3});
  std::memcpy(a.raw(), input.ptr<float>(), a.nbytes());
  const std::vector<Array> out = exec.run({a});
  const Array& boxes = out.at(impl_->boxes_output);
  const Array& scores = out.at(impl_->scores_output);
  std::vector<Detection> dets =
      decode_detections(boxes.data<float>(), scores.data<float>(), anchors_, impl_->decode);
  dets = weighted_nms(dets, options_.nms_threshold, options_.max_detections);
  remove_letterbox(dets, letterbox_padding(bgr.cols, bgr.rows, kInputSize, kInputSize));
  return dets;
}

std::vector<Detection> PoseDetector::detect(const cv::Mat& bgr) const { return run(bgr, impl_->execs->first()); }

std::vector<Detection> PoseDetector::detect_in_region(const cv::Mat& bgr, cv::Rect region) const {
  return region_detections(bgr, region, impl_->execs->first());
}

std::vector<Detection> PoseDetector::detect_with_regions(const cv::Mat& bgr, const std::vector<cv::Rect>& regions) const {
  std::vector<std::vector<Detection>> found(1 + regions.size());
  impl_->execs->run(found.size(), [&](std::size_t task, TfliteExecutor& exec) {
    found[task] = task == 0 ? run(bgr, exec) : region_detections(bgr, regions[task - 1], exec);
  });
  std::vector<Detection> all;
  for (auto& f : found) all.insert(all.end(), f.begin(), f.end());
  return all;
}

std::vector<Detection> PoseDetector::region_detections(const cv::Mat& bgr, cv::Rect region, TfliteExecutor& exec) const {
  region &= cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (region.empty()) return {};
  std::vector<Detection> dets = run(bgr(region), exec);
  // Region-normalised → image-normalised.
  const float sx = static_cast<float>(region.width) / bgr.cols;
  const float sy = static_cast<float>(region.height) / bgr.rows;
  const float ox = static_cast<float>(region.x) / bgr.cols;
  const float oy = static_cast<float>(region.y) / bgr.rows;
  for (auto& d : dets) {
    d.xmin = d.xmin * sx + ox;
    d.ymin = d.ymin * sy + oy;
    d.width *= sx;
    d.height *= sy;
    for (auto& k : d.keypoints) k = {k.x * sx + ox, k.y * sy + oy};
  }
  return dets;
}

}  // namespace oad2d::vision
