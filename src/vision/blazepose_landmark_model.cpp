// PoseLandmarkModel: pose_landmark_*.tflite on our TfliteExecutor (blazepose_landmarks.hpp).
#include <cstring>

#include "oad2d/core/error.hpp"
#include "oad2d/vision/blazepose_landmarks.hpp"
#include "oad2d/vision/image_ops.hpp"
#include "oad2d/vision/model_paths.hpp"
#include "oad2d/vision/tflite_executor.hpp"

namespace oad2d::vision {
namespace {

constexpr int kIn = kPoseLandmarkInputSize;

int find_output(const std::vector<TfliteTensorInfo>& outs, const std::vector<std::int64_t>& shape) {
  for (std::size_t i = 0; i < outs.size(); ++i)
    if (outs[i].shape == shape) return static_cast<int>(i);
  return -1;
}

}  // namespace

struct PoseLandmarkModel::Impl {
  std::unique_ptr<TfliteExecutor> exec;
  int landmarks = -1, flag = -1, heatmap = -1, world = -1;
  int hm_h = 0, hm_w = 0;
};

PoseLandmarkModel::PoseLandmarkModel(const PoseLandmarkModelOptions& options)
    : options_(options), impl_(std::make_unique<Impl>()) {
  model_path_ = options.model_path.empty()
                    ? pose_landmark_model_path(pose_model_complexity_name(options.complexity))
                    : options.model_path;
  const TfliteModel model = options.model_path.empty()
                                ? load_pose_landmark_model(static_cast<int>(options.complexity))
                                : load_tflite_file(model_path_);
  const auto ins = model.inputs();
  if (ins.size() != 1 || ins[0].shape != std::vector<std::int64_t>{1, kIn, kIn, 3})
    throw InputError(model_path_, "not a BlazePose landmark model: expected one (1, 256, 256, 3) input");
  const auto outs = model.outputs();
  const std::int64_t n = kPoseModelLandmarkCount;
  impl_->landmarks = find_output(outs, {1, 5 * n});
  impl_->flag = find_output(outs, {1, 1});
  impl_->world = find_output(outs, {1, 3 * n});
  for (std::size_t i = 0; i < outs.size(); ++i) {
    const auto& s = outs[i].shape;
    if (s.size() == 4 && s[0] == 1 && s[3] == n) {
      impl_->heatmap = static_cast<int>(i);
      impl_->hm_h = static_cast<int>(s[1]);
      impl_->hm_w = static_cast<int>(s[2]);
    }
  }
  if (impl_->landmarks < 0 || impl_->flag < 0 || impl_->world < 0)
    throw InputError(model_path_, "not a BlazePose landmark model: expected (1, 195), (1, 1) and "
                                  "(1, 117) outputs");
  // Only what run() reads: the segmentation decoder (256×256) is a third of the model's time.
  TfliteExecutorOptions eo;
  eo.outputs = {impl_->landmarks, impl_->flag, impl_->world};
  if (options.refine_with_heatmap && impl_->heatmap >= 0) eo.outputs.push_back(impl_->heatmap);
  impl_->exec = std::make_unique<TfliteExecutor>(model, eo);
}

PoseLandmarkModel::~PoseLandmarkModel() = default;
PoseLandmarkModel::PoseLandmarkModel(PoseLandmarkModel&&) noexcept = default;
PoseLandmarkModel& PoseLandmarkModel::operator=(PoseLandmarkModel&&) noexcept = default;

cv::Mat PoseLandmarkModel::crop_input(const cv::Mat& bgr, const Roi& roi) const {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw UsageError("PoseLandmarkModel: expected a CV_8UC3 image");
  if (!roi.valid()) throw UsageError("PoseLandmarkModel: invalid ROI");
  const int W = bgr.cols, H = bgr.rows;
  // MediaPipe's ROI is corner-origin normalised; image_ops uses pixel centres.
  RotatedRoi r;
  r.center = norm_to_px({roi.x_center, roi.y_center}, W, H);
  r.size = cv::Size2f(roi.width * W, roi.height * H);
  r.rotation = roi.rotation;
  // ImageToTensor's default border for the landmark model is BORDER_REPLICATE.
  const TransformedImage crop = crop_rotated(bgr, r, {kIn, kIn}, cv::BORDER_REPLICATE);
  return to_float_rgb(crop.image, 0.0f, 1.0f);
}

PoseLandmarks PoseLandmarkModel::run(const cv::Mat& bgr, const Roi& roi) const {
  const cv::Mat input = crop_input(bgr, roi);
  Array a(DType::Float32, {1, kIn, kIn, 3});
  std::memcpy(a.raw(), input.ptr<float>(), a.nbytes());
  const std::vector<Array> out = impl_->exec->run({a});
  const float flag = out.at(impl_->flag).data<float>()[0];
  const float* hm = options_.refine_with_heatmap && impl_->heatmap >= 0
                        ? out.at(impl_->heatmap).data<float>()
                        : nullptr;
  return assemble_pose_landmarks(out.at(impl_->landmarks).data<float>(), hm, impl_->hm_h,
                                 impl_->hm_w, out.at(impl_->world).data<float>(), flag, roi,
                                 bgr.cols, bgr.rows);
}

}  // namespace oad2d::vision
