// PoseLandmarkModel: pose_landmark_*.tflite on our TfliteExecutor (blazepose_landmarks.hpp).
#include <algorithm>
#include <cstring>
#include <iterator>

#include "oad2d/core/error.hpp"
#include "oad2d/vision/blazepose_landmarks.hpp"
#include "oad2d/vision/image_ops.hpp"
#include "oad2d/vision/model_paths.hpp"
#include "oad2d/vision/tflite_executor.hpp"
#include "oad2d/vision/worker_executors.hpp"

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
  std::unique_ptr<WorkerExecutors> execs;  // one executor per worker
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
  impl_->execs = std::make_unique<WorkerExecutors>(model, eo, options.workers);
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
  return run_batch(bgr, {roi}).front();
}

namespace {

// [begin, end) of each batch: as few batches as the size limit `most` allows but at least one
// per worker, of sizes that differ by at most one.
std::vector<std::pair<std::size_t, std::size_t>> split_batches(std::size_t n, std::size_t workers, std::size_t most) {
  const std::size_t count = std::min(n, std::max(workers, (n + most - 1) / most));
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t k = 0, begin = 0; k < count; ++k) {
    const std::size_t size = n / count + (k < n % count ? 1 : 0);
    out.emplace_back(begin, begin + size);
    begin += size;
  }
  return out;
}

}  // namespace

std::vector<PoseLandmarks> PoseLandmarkModel::run_batch(const cv::Mat& bgr, const std::vector<Roi>& rois) const {
  if (rois.empty()) return {};
  std::vector<PoseLandmarks> poses(rois.size());
  // A model whose graph cannot take a batch (a user's --landmark-model) runs one crop a call.
  const std::size_t most = impl_->execs->first().batchable() ? kMaxLandmarkBatch : 1;
  const auto batches = split_batches(rois.size(), std::size_t(impl_->execs->workers()), most);
  impl_->execs->run(batches.size(), [&](std::size_t task, TfliteExecutor& exec) {
    const auto [begin, end] = batches[task];
    run_one_batch(exec, bgr, rois, begin, end, poses);
  });
  return poses;
}

void PoseLandmarkModel::run_one_batch(TfliteExecutor& exec, const cv::Mat& bgr, const std::vector<Roi>& rois,
                                      std::size_t begin, std::size_t end, std::vector<PoseLandmarks>& poses) const {
  const std::int64_t n = static_cast<std::int64_t>(end - begin);
  const std::size_t crop_floats = std::size_t(kIn) * kIn * 3;
  Array a(DType::Float32, {n, kIn, kIn, 3});
  for (std::size_t k = begin; k < end; ++k) {
    const cv::Mat input = crop_input(bgr, rois[k]);
    std::memcpy(a.data<float>() + (k - begin) * crop_floats, input.ptr<float>(), crop_floats * sizeof(float));
  }
  const std::vector<Array> out = exec.run({a});
  const bool refine = options_.refine_with_heatmap && impl_->heatmap >= 0;
  const std::size_t lm = 5 * kPoseModelLandmarkCount, world = 3 * kPoseModelLandmarkCount;
  const std::size_t hm = std::size_t(impl_->hm_h) * impl_->hm_w * kPoseModelLandmarkCount;
  for (std::size_t i = 0; i < std::size_t(n); ++i) {
    const float flag = out.at(impl_->flag).data<float>()[i];
    const float* heatmap = refine ? out.at(impl_->heatmap).data<float>() + i * hm : nullptr;
    poses[begin + i] = assemble_pose_landmarks(out.at(impl_->landmarks).data<float>() + i * lm, heatmap,
                                               impl_->hm_h, impl_->hm_w,
                                               out.at(impl_->world).data<float>() + i * world, flag,
                                               rois[begin + i], bgr.cols, bgr.rows);
  }
}

}  // namespace oad2d::vision
