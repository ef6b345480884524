// VQ-VAE tokenizer throughput: encode+quantise and decode of 200-frame clips (20 fps, i.e.
// 10 s of motion) at batch 1 and 32 (and encoding at the paper preset's size, T2M-GPT's), one training step (batch 128, window 32), and as a
// baseline in the same binary one Conv1d(263 → width, k3) over the same clip — the encoder's
// first layer alone. The network is the shipped default configuration ("cpu" preset) with
// random weights (speed does not depend on the values). Counters: clips/s, frames/s.
//
//   build-vq/bench/bench_vqvae --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include "bench_threads.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/tokens/vqvae_net_torch.hpp"

namespace {

using namespace oad2d::tokens;
namespace vq = oad2d::tokens::detail;

constexpr std::int64_t kFrames = 200;

vq::VqVaeNet default_net(const char* preset = "cpu") {
  oad2d::nn::configure_torch_threads(oad2d::bench::intra_op_threads());
  VqVaeConfig m;
  VqTrainConfig t;
  apply_preset(preset, m, t);
  torch::manual_seed(0);
  vq::VqVaeNet net(m);
  torch::NoGradGuard g;
  net->quantizer->codebook.normal_();
  net->eval();
  return net;
}

void rate(benchmark::State& state, std::int64_t clips) {
  state.counters["clips/s"] = benchmark::Counter(static_cast<double>(clips), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(clips * kFrames), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_VqEncode(benchmark::State& state) {
  auto net = default_net();
  const auto x = torch::randn({state.range(0), kFrames, 263});
  torch::NoGradGuard g;
  for (auto _ : state) benchmark::DoNotOptimize(net->encode(x));
  rate(state, state.range(0));
}
BENCHMARK(BM_VqEncode)->Arg(1)->Arg(32)->Unit(benchmark::kMillisecond);

// The "paper" preset (width 512, K = 1024, T2M-GPT's encoder size): the like-for-like
// comparison with bench/reference/t2mgpt_tokenize.py at batch 1.
void BM_VqEncodePaper(benchmark::State& state) {
  auto net = default_net("paper");
  const auto x = torch::randn({state.range(0), kFrames, 263});
  torch::NoGradGuard g;
  for (auto _ : state) benchmark::DoNotOptimize(net->encode(x));
  rate(state, state.range(0));
}
BENCHMARK(BM_VqEncodePaper)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_VqDecode(benchmark::State& state) {
  auto net = default_net();
  const auto idx = torch::randint(0, net->cfg.codebook_size, {state.range(0), kFrames / 4}, torch::kLong);
  torch::NoGradGuard g;
  for (auto _ : state) benchmark::DoNotOptimize(net->decode(idx));
  rate(state, state.range(0));
}
BENCHMARK(BM_VqDecode)->Arg(1)->Arg(32)->Unit(benchmark::kMillisecond);

void BM_Conv1dBaseline(benchmark::State& state) {
  auto net = default_net();
  torch::nn::Conv1d conv(torch::nn::Conv1dOptions(263, net->cfg.width, 3).padding(1));
  const auto x = torch::randn({state.range(0), 263, kFrames});
  torch::NoGradGuard g;
  for (auto _ : state) benchmark::DoNotOptimize(conv(x));
  rate(state, state.range(0));
}
BENCHMARK(BM_Conv1dBaseline)->Arg(1)->Arg(32)->Unit(benchmark::kMillisecond);

// One optimizer step as train-vqvae does it (EMA quantiser, L1 + ric + commitment, AdamW).
void BM_VqTrainStep(benchmark::State& state) {
  auto net = default_net();
  net->train();
  torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(1e-4));
  const auto x = torch::randn({state.range(0), 32, 263});
  for (auto _ : state) {
    const auto out = net->forward(x);
    const auto loss = vq::recon_loss("l1", out.recon, x) +
                      0.5 * vq::recon_loss("l1", vq::ric_part(out.recon), vq::ric_part(x)) +
                      0.02 * out.q.commit_loss;
    opt.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(net->parameters(), 1.0);
    opt.step();
  }
  state.counters["windows/s"] =
      benchmark::Counter(static_cast<double>(state.range(0)), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_VqTrainStep)->Arg(128)->Unit(benchmark::kMillisecond);

}  // namespace
