#pragma once
// TfliteExecutor: runs the main subgraph of a TfliteModel with LibTorch CPU kernels, behind a
// torch-free header (oad2d::Array in and out). BlazePose-style float models are the target.
//
// Supported operators (FLOAT32 activations; constants may be FLOAT16 / INT8 / UINT8 behind
// DEQUANTIZE and sparse behind DENSIFY):
//   CONV_2D, DEPTHWISE_CONV_2D   SAME (TensorFlow's split: the odd pixel goes bottom/right) or
//                                VALID padding, strides, dilations, fused activation
//   MAX_POOL_2D                  SAME / VALID (padding never wins the max)
//   ADD                          numpy broadcasting, fused activation
//   PAD                          constant zero padding, any rank
//   RESHAPE                      to the declared output shape
//   RESIZE_BILINEAR              half_pixel_centers, align_corners, or neither, as TFLite does
//   LOGISTIC, RELU, RELU6
//   CONCATENATION                any axis, fused activation
//   DEQUANTIZE                   FLOAT16 → FLOAT32, (u)int8/int16 affine per tensor/channel
//   DENSIFY                      TFLite sparsity (tflite_sparse.hpp)
//   DEPTH_TO_SPACE               TensorFlow's DCR order:
//                                out[n, h·b+i, w·b+j, c] = in[n, h, w, (i·b+j)·C_out + c]
// Fused activations: NONE, RELU, RELU_N1_TO_1, RELU6, TANH.
// Anything else → oad2d::Error at construction naming every unsupported operator.
//
// Construction validates each operator against the declared tensor shapes (a mismatch is an
// oad2d::InputError naming the model file and the operator), folds every operator whose inputs
// are all constant (the DEQUANTIZE / DENSIFY chains of fp16 weights), and converts the
// weights to the layout the kernels want, once. Activations are held as NCHW tensors in
// channels_last memory (byte-identical to TFLite's NHWC, so no copies at the borders), which
// is the fast oneDNN path of this LibTorch build. Runs under c10::InferenceMode with the
// thread count already configured (oad2d::nn::ensure_torch_threads(): the core count only
// when nobody set one, so a caller's --threads survives loading a model).
//
// Batches: when every input declares a leading 1 and no operator mixes that axis with the
// others (no RESHAPE that changes it, no CONCATENATION along it: batchable()), the inputs may
// carry N items instead (shape (N, ...), the same N for all) and every output comes back with
// N rows, item k computed exactly as alone. One call on N crops costs less than N calls: the
// per-operator overhead is paid once (bench/tflite.cpp, BM_LandmarkBatch).
// Inputs/outputs follow the model's declared order, shapes (NHWC as in the file) and types;
// FLOAT32 inputs also accept float64 arrays (converted); outputs come back in the declared
// types whatever the precision. Wrong count/shape/dtype → InputError.
// One executor is not safe to run from two threads at once; use one per thread.
//
//   auto model = oad2d::vision::TfliteModel::load("pose_landmark_lite.tflite");
//   oad2d::vision::TfliteExecutor exec(model);
//   std::vector<oad2d::Array> out = exec.run({crop});   // crop: (1,256,256,3) float32 in [0,1]
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "oad2d/core/array.hpp"
#include "oad2d/vision/tflite_model.hpp"

namespace oad2d::vision {

struct TfliteExecutorOptions {
  // Float64 runs every activation and weight in double precision on ATen's generic kernels
  // (no oneDNN): slow, but a reference for how much float32 rounding moves the outputs.
  enum class Precision { Float32, Float64 } precision = Precision::Float32;
  // Positions (in outputs()) of the outputs to compute; empty = all. The others come back as
  // empty arrays (shape [0]) and the operators that feed only them never run (they are still
  // validated at load): BlazePose's landmark models spend about a third of their time on a
  // 256×256 segmentation mask that pose tracking never reads. Out of range → UsageError.
  std::vector<int> outputs;
  // Time every operator of every run (TfliteExecutor::profile); costs two clock reads per op.
  bool profile = false;
};

struct TfliteStepProfile {
  std::string label;    // "operator <k> (<OPNAME>)"
  std::string op;       // OPNAME
  std::string detail;   // "out [1,64,64,32]", convolutions also "w [O,kh,kw,I]" (file layout)
  double seconds = 0;   // wall time summed over all runs
  std::int64_t calls = 0;
};

class TfliteExecutor {
 public:
  explicit TfliteExecutor(const TfliteModel& model, const TfliteExecutorOptions& options = {});
  ~TfliteExecutor();
  TfliteExecutor(TfliteExecutor&&) noexcept;
  TfliteExecutor& operator=(TfliteExecutor&&) noexcept;

  std::vector<Array> run(const std::vector<Array>& inputs);

  const std::vector<TfliteTensorInfo>& inputs() const;
  const std::vector<TfliteTensorInfo>& outputs() const;
  // Operators left to run per call after folding and fusion (for tests and logs).
  std::size_t num_steps() const;
  std::size_t num_folded() const;  // operators evaluated once at load
  std::size_t num_fused() const;   // PADs merged into the following convolution
  std::size_t num_pruned() const;  // operators not run because only unwanted outputs need them
  bool batchable() const;          // inputs may carry a batch of N items (see "Batches" above)
  // Per step, in run order (empty unless TfliteExecutorOptions::profile).
  std::vector<TfliteStepProfile> profile() const;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// The operator names this executor can run (for docs, --help and error messages).
std::vector<std::string> tflite_supported_ops();

}  // namespace oad2d::vision
