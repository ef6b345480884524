// Our TFLite executor on the MediaPipe pose models: one landmark crop (1×256×256×3) through
// pose_landmark_{lite,full,heavy}.tflite and one detector input (1×224×224×3) through
// pose_detection.tflite, per iteration. Baseline in the same binary: a single 3×3 convolution
// (3 → 24 channels, stride 2, channels_last, as the models' first layer) on the same input
// size with LibTorch directly, i.e. the floor that any per-crop cost sits on.
// The models come from model_paths.hpp (OAD2D_MODEL_DIR / setup.sh); a missing model skips
// its benchmark with a message. The argument is the LibTorch thread count (1, and 2 = this
// machine's cores; oad2d::nn::configure_torch_threads). Wall time is reported ("Time"); "CPU"
// is the whole process's CPU time, so CPU > Time means the threads ran in parallel and
// CPU ≫ Time·threads cannot happen — while Time ≫ CPU/threads means the machine was busy.
#include <string>

#include <ATen/ATen.h>
#include <benchmark/benchmark.h>
#include <c10/core/InferenceMode.h>

#include "../tests/vision/tflite_test_inputs.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/vision/model_paths.hpp"
#include "oad2d/vision/tflite_executor.hpp"
#include "oad2d/vision/tflite_executor_torch.hpp"

namespace {

void run_model(benchmark::State& state, const char* what, int side, bool signed_range) {
  namespace vi = oad2d::vision;
  vi::TfliteModel model;
  try {
    const std::string w = what;
    model = w == "detector" ? vi::load_pose_detector_model()
                            : vi::load_pose_landmark_model(w == "lite" ? 0 : w == "full" ? 1 : 2);
  } catch (const oad2d::Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  vi::TfliteExecutor exec(model);
  oad2d::nn::configure_torch_threads(int(state.range(0)));  // after: the executor sets all cores
  const oad2d::Array in = oad2d::test::synthetic_image("figure", side, signed_range);
  for (int i = 0; i < 3; ++i) exec.run({in});  // warm-up: allocator, oneDNN primitive caches
  for (auto _ : state) {
    auto out = exec.run({in});
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["threads"] = oad2d::nn::torch_threads();
  state.counters["steps"] = double(exec.num_steps());
}

void BM_Baseline_Conv3x3(benchmark::State& state) {
  oad2d::nn::configure_torch_threads(int(state.range(1)));
  c10::InferenceMode guard;
  const auto side = state.range(0);
  const auto cl = at::MemoryFormat::ChannelsLast;
  const at::Tensor x = at::rand({1, 3, side, side}).contiguous(cl);
  const at::Tensor w = at::rand({24, 3, 3, 3}).contiguous(cl);
  const at::Tensor b = at::rand({24});
  for (auto _ : state) {
    at::Tensor y = at::conv2d(x, w, b, {2, 2}, {1, 1});
    benchmark::DoNotOptimize(y.data_ptr());
  }
}
BENCHMARK(BM_Baseline_Conv3x3)
    ->ArgsProduct({{224, 256}, {1, 2}})
    ->ArgNames({"side", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_LandmarkLite(benchmark::State& s) { run_model(s, "lite", 256, false); }
void BM_LandmarkFull(benchmark::State& s) { run_model(s, "full", 256, false); }
void BM_LandmarkHeavy(benchmark::State& s) { run_model(s, "heavy", 256, false); }
void BM_Detector(benchmark::State& s) { run_model(s, "detector", 224, true); }
#define OAD2D_TFLITE_BENCH(fn) \
  BENCHMARK(fn)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()
OAD2D_TFLITE_BENCH(BM_LandmarkLite);
OAD2D_TFLITE_BENCH(BM_LandmarkFull);
OAD2D_TFLITE_BENCH(BM_LandmarkHeavy);
OAD2D_TFLITE_BENCH(BM_Detector);

}  // namespace
