// Data-parallel communication: one gradient allreduce (nn/data_parallel_torch.hpp) between 2
// ranks on loopback (the second rank is a thread of this process with its own store client
// and Gloo context), for gradient sets the size of the shipped models' parameters; the
// baseline is what one process does with the same bytes instead (adding two buffers).
// Counters: bytes/s of gradient (the figure docs/distributed.md turns into step overheads).
// Freed memory is kept for reuse, as in the training commands.
//
//   build/bench/bench_distributed
#include <future>
#include <thread>

#include <benchmark/benchmark.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "oad2d/core/memory_policy.hpp"
#include "oad2d/nn/data_parallel_torch.hpp"
#include "oad2d/nn/distributed.hpp"

namespace {

using oad2d::nn::DistEnv;
using oad2d::nn::ProcessGroup;

// Parameters of the shipped models (models/*/meta.json): VQ-VAE, M2T, trajectory CVAE, visual detector.
constexpr std::int64_t kVqVae = 1369607, kM2T = 1045841, kTrajectory = 353899, kVisual = 224285;

int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

DistEnv env_of(int rank, int port) {
  DistEnv e;
  e.rank = rank;
  e.world = 2;
  e.master_port = port;
  e.connect_timeout_s = 30;
  return e;
}

// Gradients of `params` floats in tensors of ~64 k (a model's many layers).
std::vector<torch::Tensor> gradients(std::int64_t params) {
  std::vector<torch::Tensor> out;
  for (std::int64_t left = params; left > 0; left -= 65536) {
    auto p = torch::zeros({std::min<std::int64_t>(left, 65536)}, torch::requires_grad());
    p.mutable_grad() = torch::randn_like(p);
    out.push_back(p);
  }
  return out;
}

void BM_GradientAllreduceTwoRanks(benchmark::State& state) {
  oad2d::keep_freed_memory();  // as the training commands do (core/memory_policy.hpp)
  const std::int64_t params = state.range(0);
  const int port = free_port();
  const auto iterations = static_cast<std::int64_t>(state.max_iterations);
  auto peer = std::async(std::launch::async, [=] {
    auto g = ProcessGroup::connect(env_of(1, port), "bench", {});
    const auto grads = gradients(params);
    for (std::int64_t i = 0; i < iterations; ++i) oad2d::nn::allreduce_gradients(*g, grads, 0.5);
  });
  auto g = ProcessGroup::connect(env_of(0, port), "bench", {});
  const auto grads = gradients(params);
  for (auto _ : state) oad2d::nn::allreduce_gradients(*g, grads, 0.5);
  peer.get();
  state.counters["bytes/s"] = benchmark::Counter(static_cast<double>(params * 4), benchmark::Counter::kIsIterationInvariantRate);
}

// Baseline: the same gradient bytes added into a second buffer in one process.
void BM_LocalGradientSum(benchmark::State& state) {
  oad2d::keep_freed_memory();
  const std::int64_t params = state.range(0);
  const auto a = gradients(params), b = gradients(params);
  torch::NoGradGuard ng;
  for (auto _ : state)
    for (std::size_t i = 0; i < a.size(); ++i) a[i].grad().add_(b[i].grad(), 0.5);
  state.counters["bytes/s"] = benchmark::Counter(static_cast<double>(params * 4), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_LocalGradientSum)->Arg(kVqVae)->Arg(kM2T)->Arg(kTrajectory)->Arg(kVisual)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GradientAllreduceTwoRanks)
    ->Arg(kVqVae)->Arg(kM2T)->Arg(kTrajectory)->Arg(kVisual)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
