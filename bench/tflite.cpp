// Our TFLite executor on the MediaPipe pose models: one landmark crop (1×256×256×3) through
// pose_landmark_{lite,full,heavy}.tflite and one detector input (1×224×224×3) through
// pose_detection.tflite, per iteration. Baseline in the same binary: a single 3×3 convolution
// (3 → 24 channels, stride 2, channels_last, as the models' first layer) on the same input
// size with LibTorch directly, i.e. the floor that any per-crop cost sits on.
// BM_Landmark*Pose: the same crop computing only the outputs PoseLandmarkModel reads
// (TfliteExecutorOptions::outputs without the 256×256 segmentation), i.e. what `oad2d pose`
// pays per crop; BM_Landmark* (all outputs) is its baseline in the same run.
// The models come from model_paths.hpp (OAD2D_MODEL_DIR / setup.sh); a missing model skips
// its benchmark with a message. The argument is the LibTorch thread count (1, and 2 = this
// machine's cores; oad2d::nn::configure_torch_threads). Wall time is reported ("Time"); "CPU"
// is the whole process's CPU time, so CPU > Time means the threads ran in parallel and
// CPU ≫ Time·threads cannot happen — while Time ≫ CPU/threads means the machine was busy.
#include <algorithm>
#include <cstdio>
#include <map>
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

// prune: compute only the outputs PoseLandmarkModel reads (no 256×256 segmentation).
void run_model(benchmark::State& state, const char* what, int side, bool signed_range, bool prune = false) {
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
  vi::TfliteExecutorOptions options;
  if (prune)
    for (int j = 0; j < int(model.outputs().size()); ++j)
      if (model.outputs()[std::size_t(j)].shape != std::vector<std::int64_t>{1, 256, 256, 1}) options.outputs.push_back(j);
  vi::TfliteExecutor exec(model, options);
  oad2d::nn::configure_torch_threads(int(state.range(0)));  // the executor keeps it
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
void BM_LandmarkLitePose(benchmark::State& s) { run_model(s, "lite", 256, false, true); }
void BM_LandmarkFullPose(benchmark::State& s) { run_model(s, "full", 256, false, true); }
void BM_LandmarkHeavyPose(benchmark::State& s) { run_model(s, "heavy", 256, false, true); }
#define OAD2D_TFLITE_BENCH(fn) \
  BENCHMARK(fn)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()
OAD2D_TFLITE_BENCH(BM_LandmarkLite);
OAD2D_TFLITE_BENCH(BM_LandmarkFull);
OAD2D_TFLITE_BENCH(BM_LandmarkHeavy);
OAD2D_TFLITE_BENCH(BM_Detector);
OAD2D_TFLITE_BENCH(BM_LandmarkLitePose);
OAD2D_TFLITE_BENCH(BM_LandmarkFullPose);
OAD2D_TFLITE_BENCH(BM_LandmarkHeavyPose);

// Where the time goes: the pose-output landmark models (and the detector) with
// TfliteExecutorOptions::profile. Counters: ms per call by operator kind (convolutions split
// into 1×1 and larger kernels, and by the output's side); the 8 slowest steps go to stderr.
void BM_Profile(benchmark::State& state) {
  namespace vi = oad2d::vision;
  const int which = int(state.range(0));  // 0 lite, 1 full, 2 heavy, 3 detector
  vi::TfliteModel model;
  try {
    model = which == 3 ? vi::load_pose_detector_model() : vi::load_pose_landmark_model(which);
  } catch (const oad2d::Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  vi::TfliteExecutorOptions options;
  options.profile = true;
  if (which < 3)
    for (int j = 0; j < int(model.outputs().size()); ++j)
      if (model.outputs()[std::size_t(j)].shape != std::vector<std::int64_t>{1, 256, 256, 1}) options.outputs.push_back(j);
  oad2d::nn::configure_torch_threads(1);
  vi::TfliteExecutor exec(model, options);
  const int side = which == 3 ? 224 : 256;
  const oad2d::Array in = oad2d::test::synthetic_image("figure", side, which == 3);
  for (int i = 0; i < 3; ++i) exec.run({in});
  const auto before = exec.profile();
  std::int64_t n = 0;
  for (auto _ : state) {
    auto out = exec.run({in});
    benchmark::DoNotOptimize(out.data());
    ++n;
  }
  const auto after = exec.profile();
  std::map<std::string, double> by_kind;
  std::vector<std::pair<double, std::string>> slowest;
  for (std::size_t k = 0; k < after.size(); ++k) {
    const double ms = (after[k].seconds - before[k].seconds) * 1e3 / double(std::max<std::int64_t>(n, 1));
    std::string kind = after[k].op;
    if (kind == "CONV_2D") kind += after[k].detail.find(",1,1,") != std::string::npos ? "_1x1" : "_kxk";
    if (kind.rfind("CONV", 0) == 0 || kind.rfind("DEPTHWISE", 0) == 0) {
      // output side: "out [1,H,..."
      const auto p = after[k].detail.find("[1,");
      if (p != std::string::npos) kind += "@" + after[k].detail.substr(p + 3, after[k].detail.find(',', p + 3) - p - 3);
    }
    by_kind[kind] += ms;
    slowest.emplace_back(ms, after[k].label + " " + after[k].detail);
  }
  double total = 0;
  for (const auto& [kind, ms] : by_kind) {
    state.counters[kind] = ms;
    total += ms;
  }
  state.counters["sum_ms"] = total;
  std::sort(slowest.rbegin(), slowest.rend());
  static const char* names[] = {"lite", "full", "heavy", "detector"};
  std::fprintf(stderr, "profile %s (1 thread, ms per call, %lld calls):\n", names[which], static_cast<long long>(n));
  for (const auto& [kind, ms] : by_kind) std::fprintf(stderr, "  %-26s %7.3f\n", kind.c_str(), ms);
  for (std::size_t i = 0; i < std::min<std::size_t>(8, slowest.size()); ++i)
    std::fprintf(stderr, "  slow: %7.3f  %s\n", slowest[i].first, slowest[i].second.c_str());
  state.SetLabel(names[which]);
}
BENCHMARK(BM_Profile)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();


}  // namespace
