// Motion-to-text transformer benchmarks (CPU), each with its baseline in this binary:
//   Decode/{cached,uncached}   greedy decoding of one 4 s window (20 motion tokens) to exactly
//                              16 words (eos banned until then, so both do the same work);
//                              cached keeps each layer's keys/values, the baseline re-runs the
//                              whole prefix every step
//   DecoderLayerStep/{cached,recompute}
//                              one decoder layer producing position 17 from a 16-position prefix:
//                              one position with the cache vs all 17 positions
//   GreedyBatch/{1,32}         describe throughput in windows/s, one window at a time vs 32
//                              windows in one padded batch (natural lengths, default model when
//                              models/m2t/model.pt exists, else random weights)
//   DecodeTm2tSize/{1,0}       Decode at TM2T's own size (d_model 512, 4+4 layers, 4200 words),
//                              cached / uncached: against bench/reference/tm2t_describe.py
//   TrainStep                  one AdamW step on 64 captions (cpu preset)
//   Describe/{1,32}            end to end (Describer, describer.hpp): 32 windows of 4 s of
//                              raw features → VQ-VAE tokens → greedy text, one window per
//                              batch vs 32; the shipped models/m2t + models/vqvae (skipped
//                              when absent); features are the VQ-VAE's decoding of random
//                              tokens, so they look like motion to the tokenizer
// Models use the "cpu" preset (d_model 128, 2+2 layers, FFN 512) with K = 512 codes and a
// 300-word vocabulary; weights are random except where stated.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "oad2d/language/describer.hpp"
#include "oad2d/language/m2t_net_torch.hpp"
#include "oad2d/train/m2t_tasks.hpp"
#include "oad2d/train/m2t_train.hpp"
#include "bench_threads.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/tokens/vqvae.hpp"

namespace lang = oad2d::language;

namespace {

lang::Vocabulary bench_vocab(int words) {
  std::vector<std::string> w;
  for (int i = 0; i < words; ++i) w.push_back("w" + std::to_string(i));
  return lang::Vocabulary::build({lang::TaggedWords{w, {}}});
}

lang::M2TConfig cpu_config() {
  lang::M2TConfig m;
  lang::M2TTrainConfig t;
  lang::apply_m2t_preset("cpu", m, t);
  m.motion_codes = 512;
  return m;
}

const lang::M2TModel& random_model() {
  static const lang::M2TModel m(cpu_config(), bench_vocab(300), 1);
  return m;
}

// The shipped model when present (realistic sentence lengths), else the random one.
const lang::M2TModel& describe_model() {
  static const lang::M2TModel* m = []() -> const lang::M2TModel* {
    if (std::filesystem::exists("models/m2t/model.pt"))
      return new lang::M2TModel(lang::M2TModel::load("models/m2t/model.pt"));
    return &random_model();
  }();
  return *m;
}

std::vector<int> window_codes(int n, int k, std::uint64_t seed) {
  std::mt19937_64 r(seed);
  std::vector<int> c;
  for (int i = 0; i < n; ++i) c.push_back(static_cast<int>(r() % static_cast<std::uint64_t>(k)));
  return c;
}

lang::DecodeOptions fixed_length(const lang::M2TModel& m, int words) {
  auto o = m.default_decode_options();
  o.min_len = words - 1;  // eos allowed only as the last token
  o.max_len = words;
  return o;
}

// 16-word greedy decodes of a 20-frame window by `m`, with the KV cache or re-running the
// whole prefix every step.
void decode_loop(benchmark::State& state, const lang::M2TModel& m, bool cached) {
  oad2d::nn::configure_torch_threads(oad2d::bench::intra_op_threads());
  const auto codes = window_codes(20, m.config().motion_codes, 3);
  const auto o = fixed_length(m, 16);
  for (auto _ : state) {
    auto s = cached ? m.session(codes) : m.uncached_session(codes);
    benchmark::DoNotOptimize(lang::greedy_decode(*s, o));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Decode_Cached(benchmark::State& state) { decode_loop(state, random_model(), true); }
void BM_Decode_Uncached(benchmark::State& state) { decode_loop(state, random_model(), false); }

// TM2T's own size (its published model: d_model 512, 8 heads, 4+4 layers, FFN 2048, a
// 4200-word vocabulary, 1024 motion codes), random weights: the like-for-like comparison with
// bench/reference/tm2t_describe.py (TM2T's Python, which re-runs the whole prefix every step).
const lang::M2TModel& tm2t_size_model() {
  static const lang::M2TModel m = [] {
    lang::M2TConfig c;
    lang::M2TTrainConfig t;
    lang::apply_m2t_preset("paper", c, t);
    c.encoder_layers = 4;
    c.decoder_layers = 4;
    c.motion_codes = 1024;
    return lang::M2TModel(c, bench_vocab(4200), 1);
  }();
  return m;
}

void BM_DecodeTm2tSize(benchmark::State& state) {
  const bool cached = state.range(0) != 0;
  decode_loop(state, tm2t_size_model(), cached);
  state.SetLabel(cached ? "cached" : "uncached");
}

struct LayerFixture {
  lang::detail::DecoderLayer layer{nullptr};
  torch::Tensor memory, prefix, next;
  lang::detail::LayerCache cache;
  LayerFixture() {
    torch::manual_seed(0);
    const auto c = cpu_config();
    layer = lang::detail::DecoderLayer(c);
    layer->eval();
    memory = torch::randn({1, 22, c.d_model});
    prefix = torch::randn({1, 16, c.d_model});
    next = torch::randn({1, 1, c.d_model});
    torch::NoGradGuard g;
    cache.cross = layer->cross_attn->project_kv(memory);
    for (int t = 0; t < 16; ++t) layer->step(prefix.slice(1, t, t + 1), cache, {});
  }
};

void BM_DecoderLayerStep_Cached(benchmark::State& state) {
  oad2d::nn::configure_torch_threads(oad2d::bench::intra_op_threads());
  LayerFixture f;
  torch::NoGradGuard g;
  for (auto _ : state) {
    auto c = f.cache;  // shallow copy: the step appends a new tensor, the fixture's stays 16 long
    benchmark::DoNotOptimize(f.layer->step(f.next, c, {}));
  }
}

void BM_DecoderLayerStep_Recompute(benchmark::State& state) {
  oad2d::nn::configure_torch_threads(oad2d::bench::intra_op_threads());
  LayerFixture f;
  torch::NoGradGuard g;
  const auto all = torch::cat({f.prefix, f.next}, 1);
  const auto causal = lang::detail::causal_mask(17);
  for (auto _ : state) benchmark::DoNotOptimize(f.layer->forward(all, f.memory, causal, {}));
}

void BM_GreedyBatch(benchmark::State& state) {
  oad2d::nn::configure_torch_threads(oad2d::bench::intra_op_threads());
  const auto& m = describe_model();
  const auto batch = static_cast<int>(state.range(0));
  std::vector<std::vector<int>> windows;
  for (int i = 0; i < 32; ++i) windows.push_back(window_codes(20, m.config().motion_codes, 100 + i));
  const auto o = m.default_decode_options();
  for (auto _ : state) {
    for (std::size_t start = 0; start < windows.size(); start += static_cast<std::size_t>(batch)) {
      std::vector<std::vector<int>> part(windows.begin() + static_cast<std::ptrdiff_t>(start),
                                         windows.begin() + static_cast<std::ptrdiff_t>(start + batch));
      benchmark::DoNotOptimize(m.greedy_batch(part, o));
    }
  }
  state.SetItemsProcessed(state.iterations() * 32);  // windows described
}

void BM_TrainStep(benchmark::State& state) {
  oad2d::nn::configure_torch_threads(oad2d::bench::intra_op_threads());
  lang::M2TModel m(cpu_config(), bench_vocab(300), 2);
  std::mt19937_64 r(4);
  std::vector<lang::M2TSample> samples;
  for (int i = 0; i < 64; ++i) {
    lang::M2TSample s;
    s.codes = window_codes(20, 512, 200 + i);
    for (int w = 0; w < 12; ++w) s.words.push_back(4 + static_cast<int>(r() % 300));
    samples.push_back(s);
  }
  lang::M2TTrainConfig t;
  t.epochs = 1;
  t.batch = 64;
  t.lr = 1e-4;
  for (auto _ : state) benchmark::DoNotOptimize(lang::fit_m2t(m, samples, {}, t));
}

void BM_Describe(benchmark::State& state) {
  oad2d::nn::configure_torch_threads(oad2d::bench::intra_op_threads());
  if (!std::filesystem::exists("models/m2t/model.pt") || !std::filesystem::exists("models/vqvae/model.pt")) {
    state.SkipWithError("needs models/m2t and models/vqvae (run from the repository root)");
    return;
  }
  auto d = lang::Describer::load("models/m2t", "models/vqvae");
  d.set_batch_size(static_cast<int>(state.range(0)));
  // 32 windows of 80 rows (4 s) side by side: 2560 rows decoded from random tokens.
  std::mt19937_64 r(9);
  std::vector<std::int32_t> tok;
  for (int i = 0; i < 32 * 80 / d.frames_per_token(); ++i)
    tok.push_back(static_cast<std::int32_t>(r() % static_cast<std::uint64_t>(d.vqvae().codebook_size())));
  const auto features = d.vqvae().decode(tok);
  for (auto _ : state) benchmark::DoNotOptimize(d.describe(features, 4.0, 4.0));
  state.counters["clips/s"] = benchmark::Counter(32, benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_Decode_Cached)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Decode_Uncached)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeTm2tSize)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecoderLayerStep_Cached)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DecoderLayerStep_Recompute)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GreedyBatch)->Arg(1)->Arg(32)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrainStep)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Describe)->Arg(1)->Arg(32)->Unit(benchmark::kMillisecond);
