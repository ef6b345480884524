// What `watch` adds per frame and per alert on top of analyze's stages: keeping the frame for
// alerts (skeletons drawn, JPEG-encoded; full and skeleton-only privacy), cutting a clip,
// rendering /metrics, and an alert's JSON with its snapshot. Baseline: copying the frame
// (BM_FrameCopyBaseline), the least any keeping of it costs. The models' share (a verdict per
// person per second) is measured end to end by benchmarks/watch_capacity.sh (docs/watch.md).
//   bench_watch --benchmark_filter=.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include <opencv2/imgproc.hpp>

#include "oad2d/alerts/alert.hpp"
#include "oad2d/alerts/metrics.hpp"
#include "oad2d/pipeline/event_media.hpp"

namespace p = oad2d::pipeline;
namespace fs = std::filesystem;

namespace {

// A 640×480 frame with texture (JPEG cost depends on the content) and one person's landmarks.
oad2d::vision::Frame textured_frame(int index) {
  cv::Mat img(480, 640, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(img, img, {0, 0}, 3);
  return {img, index, index / 15.0};
}

std::vector<oad2d::vision::TrackedPerson> one_person() {
  oad2d::vision::TrackedPerson person;
  person.id = 0;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> x(200, 440), y(80, 460);
  for (int i = 0; i < oad2d::vision::kPoseLandmarkCount; ++i) {
    person.pose.image.emplace_back(x(rng), y(rng), 0.f);
    person.pose.world.emplace_back(0.f, 0.f, 0.f);
  }
  person.pose.visibility.assign(oad2d::vision::kPoseLandmarkCount, 1.f);
  person.pose.presence.assign(oad2d::vision::kPoseLandmarkCount, 1.f);
  person.confidence.assign(oad2d::vision::kPoseLandmarkCount, 1.f);
  person.inferred.assign(oad2d::vision::kPoseLandmarkCount, 0);
  person.box = cv::Rect2f(200, 80, 240, 380);
  return {person};
}

void BM_FrameCopyBaseline(benchmark::State& state) {
  const auto f = textured_frame(0);
  for (auto _ : state) benchmark::DoNotOptimize(f.image.clone());
}
BENCHMARK(BM_FrameCopyBaseline)->Unit(benchmark::kMicrosecond);

void BM_EventMediaPush(benchmark::State& state) {
  p::EventMedia media({}, state.range(0) ? p::Privacy::Skeleton : p::Privacy::Full);
  const auto f = textured_frame(0);
  const auto people = one_person();
  int i = 0;
  for (auto _ : state) {
    auto g = f;
    g.timestamp = i++ / 15.0;
    media.push(g, people);
  }
  state.SetLabel(state.range(0) ? "privacy skeleton" : "privacy full");
}
BENCHMARK(BM_EventMediaPush)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_WriteClip(benchmark::State& state) {
  p::EventMedia media({}, p::Privacy::Full);
  const auto people = one_person();
  for (int i = 0; i < 90; ++i) media.push(textured_frame(i), people);  // 6 s at 15 frames/s
  const std::string path = (fs::temp_directory_path() / "oad2d_bench_clip.avi").string();
  for (auto _ : state) benchmark::DoNotOptimize(media.write_clip(path, 0, 6));
  fs::remove(path);
  state.SetLabel("6 s, 640x480, 15 frames/s");
}
BENCHMARK(BM_WriteClip)->Unit(benchmark::kMillisecond);

void BM_MetricsText(benchmark::State& state) {
  oad2d::alerts::Metrics m;
  for (int c = 0; c < 4; ++c)
    for (int k = 0; k < 14; ++k) m.counter("oad2d_metric_" + std::to_string(k), "help", {{"camera", "cam" + std::to_string(c)}}).add(k);
  for (auto _ : state) benchmark::DoNotOptimize(m.prometheus_text());
  state.SetLabel("4 cameras x 14 series");
}
BENCHMARK(BM_MetricsText)->Unit(benchmark::kMicrosecond);

void BM_AlertJsonWithSnapshot(benchmark::State& state) {
  p::EventMedia media({}, p::Privacy::Full);
  media.push(textured_frame(0), one_person());
  oad2d::alerts::AlertEvent e;
  e.kind = "alert";
  e.snapshot_jpeg = media.newest();
  e.explanation = std::string(400, 'x');
  for (auto _ : state) benchmark::DoNotOptimize(oad2d::alerts::alert_json(e, true).dump());
  state.SetLabel(std::to_string(e.snapshot_jpeg.size() / 1024) + " KB snapshot");
}
BENCHMARK(BM_AlertJsonWithSnapshot)->Unit(benchmark::kMicrosecond);

}  // namespace
