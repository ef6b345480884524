#pragma once
// Torch-facing entry to TfliteExecutor for code that already holds ATen tensors (the BlazePose
// stages): no copies through oad2d::Array. Includes ATen — keep it out of torch-free headers.
//
// Inputs: one float32 CPU tensor per model input, in the model's declared (NHWC) shape; any
// strides. Outputs: contiguous tensors in the declared (NHWC) shapes, float32 for float models.
// Same errors as TfliteExecutor::run.
//
//   at::Tensor crop = ...;                                   // (1,256,256,3) float32
//   auto out = oad2d::vision::run_tensors(exec, {crop});     // out[0]: (1,195) landmarks
#include <vector>

#include <ATen/ATen.h>

#include "oad2d/vision/tflite_executor.hpp"

namespace oad2d::vision {

std::vector<at::Tensor> run_tensors(TfliteExecutor& exec, const std::vector<at::Tensor>& inputs);

}  // namespace oad2d::vision
