// Trajectory stage throughput: the CVAE's predict() on one 200-frame clip (10 s at 20 fps)
// without and with image cues, EgoToGlobal alone, one training step (batch 32, window 64), and
// lifting 10 s of 30 fps BlazePose landmarks to 20 fps HumanML3D-22 motion. The network is the
// default configuration with random weights (speed does not depend on the values).
// Counters: clips/s, frames/s.
//
//   build-traj/bench/bench_trajectory --benchmark_min_time=1
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>

#include "bench_threads.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/lift/lift.hpp"
#include "oad2d/trajectory/cues.hpp"
#include "oad2d/trajectory/pose_features.hpp"
#include "oad2d/trajectory/trajectory.hpp"
#include "oad2d/trajectory/trajectory_net_torch.hpp"

namespace {

namespace tr = oad2d::trajectory;
constexpr std::int64_t kFrames = 200;

// A standing body walking in a circle: pelvis at 0.9 m, 22 joints spread around it.
oad2d::Motion circle_walk() {
  oad2d::Motion m;
  m.fps = 20;
  m.joint_set = "humanml3d22";
  m.num_joints = 22;
  m.positions.resize(kFrames * 66);
  std::mt19937_64 rng(1);
  std::normal_distribution<float> n(0.0f, 0.2f);
  std::vector<float> offs(66);
  for (auto& v : offs) v = n(rng);
  offs[0] = offs[1] = offs[2] = 0;
  // Hips and shoulders across X so the heading is defined.
  offs[3] = 0.1f, offs[6] = -0.1f, offs[48] = 0.18f, offs[51] = -0.18f;
  for (std::int64_t t = 0; t < kFrames; ++t) {
    const double a = 0.02 * t, c = std::cos(a), s = std::sin(a);
    for (int j = 0; j < 22; ++j) {
      const double x = offs[3 * j], y = offs[3 * j + 1] + 0.9, z = offs[3 * j + 2];
      m.positions[(t * 22 + j) * 3] = static_cast<float>(c * x + s * z + 2 * std::sin(a));
      m.positions[(t * 22 + j) * 3 + 1] = static_cast<float>(y);
      m.positions[(t * 22 + j) * 3 + 2] = static_cast<float>(-s * x + c * z + 2 * std::cos(a));
    }
  }
  return m;
}

void rate(benchmark::State& state, std::int64_t clips, std::int64_t frames) {
  state.counters["clips/s"] = benchmark::Counter(static_cast<double>(clips), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_TrajectoryPredict(benchmark::State& state) {
  oad2d::nn::configure_torch_threads(oad2d::bench::intra_op_threads());
  const tr::TrajectoryModel model = tr::TrajectoryModel::create(tr::TrajectoryConfig{}, 0);
  const tr::RootRelativeMotion rr = tr::root_relative(circle_walk());
  for (auto _ : state) benchmark::DoNotOptimize(model.predict(rr));
  rate(state, 1, kFrames);
}
BENCHMARK(BM_TrajectoryPredict)->Unit(benchmark::kMillisecond);

void BM_TrajectoryPredictWithCues(benchmark::State& state) {
  oad2d::nn::configure_torch_threads(oad2d::bench::intra_op_threads());
  const tr::TrajectoryModel model = tr::TrajectoryModel::create(tr::TrajectoryConfig{}, 0);
  const oad2d::Motion g = circle_walk();
  const tr::RootRelativeMotion rr = tr::root_relative(g);
  std::mt19937_64 rng(2);
  const tr::ImageCues cues = tr::simulate_cues(g, tr::camera_for(g, 5.0, 1.8), 2.0, 0.03, rng);
  for (auto _ : state) benchmark::DoNotOptimize(model.predict(rr, &cues));
  rate(state, 1, kFrames);
}
BENCHMARK(BM_TrajectoryPredictWithCues)->Unit(benchmark::kMillisecond);

void BM_EgoToGlobal(benchmark::State& state) {
  const tr::EgoTrajectory e = tr::global_to_ego(tr::trajectory_from_joints(circle_walk()));
  for (auto _ : state) benchmark::DoNotOptimize(tr::ego_to_global(e));
  rate(state, 1, kFrames);
}
BENCHMARK(BM_EgoToGlobal)->Unit(benchmark::kMicrosecond);

void BM_TrajectoryTrainStep(benchmark::State& state) {
  oad2d::nn::configure_torch_threads(oad2d::bench::intra_op_threads());
  torch::manual_seed(0);
  tr::detail::TrajectoryNet net(tr::TrajectoryConfig{});
  net->train();
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(1e-3));
  const auto x = torch::randn({32, 64, tr::kInputDims}), y = torch::randn({32, 64, tr::kEgoDims});
  for (auto _ : state) {
    const auto out = net->forward(x, y);
    const auto loss = (out.y - y).pow(2).mean() + 1e-3 * tr::detail::kl_divergence(out.q, out.p);
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  rate(state, 32, 32 * 64);
}
BENCHMARK(BM_TrajectoryTrainStep)->Unit(benchmark::kMillisecond);

void BM_LiftPerson(benchmark::State& state) {
  oad2d::vision::PersonTrack track;
  track.id = 0;
  std::mt19937_64 rng(3);
  std::normal_distribution<float> n(0.0f, 0.3f);
  std::array<float, 3 * oad2d::vision::kPoseLandmarkCount> base;
  for (auto& v : base) v = n(rng);
  for (int i = 0; i < 300; ++i) {
    oad2d::vision::TrackedFrame f;
    f.time_s = i / 30.0;
    f.frame_index = i;
    for (int j = 0; j < oad2d::vision::kPoseLandmarkCount; ++j)
      f.person.pose.world.emplace_back(base[3 * j] + 0.01f * std::sin(0.1f * i + 3 * j),
                                       base[3 * j + 1] + 0.01f * std::sin(0.1f * i + 3 * j + 1),
                                       base[3 * j + 2] + 0.01f * std::sin(0.1f * i + 3 * j + 2));
    f.person.confidence.assign(oad2d::vision::kPoseLandmarkCount, 0.9f);
    f.person.inferred.assign(oad2d::vision::kPoseLandmarkCount, 0);
    track.frames.push_back(std::move(f));
  }
  for (auto _ : state) benchmark::DoNotOptimize(oad2d::lift::lift_person(track, cv::Size()));
  rate(state, 1, 300);
}
BENCHMARK(BM_LiftPerson)->Unit(benchmark::kMillisecond);

}  // namespace
