// VQ-VAE quantiser and network: nearest-code choice, straight-through gradient, EMA update and
// dead-code reset on hand-made numbers, shapes / down-sampling / the pad-crop policy, loss
// terms, the LR schedule, and a tiny model overfitting a tiny batch.
#include <gtest/gtest.h>

#include <cmath>

#include "oad2d/tokens/vqvae_net_torch.hpp"

using namespace oad2d::tokens;
using namespace oad2d::tokens::detail;

namespace {

VqVaeConfig tiny_config() {
  VqVaeConfig c;
  c.input_dim = 263;
  c.width = 16;
  c.code_dim = 8;
  c.codebook_size = 16;
  c.depth = 2;
  return c;
}

}  // namespace

TEST(Quantizer, NearestCodeOnHandCase) {
  const auto codebook = torch::tensor({0.f, 0.f, 10.f, 0.f, 0.f, 10.f, -5.f, -5.f}).view({4, 2});
  const auto x = torch::tensor({1.f, 1.f, 9.f, 2.f, -1.f, 8.f, -4.f, -6.f, 4.9f, 5.1f}).view({5, 2});
  const auto idx = nearest_code(x, codebook);
  // (4.9, 5.1): distance² 50.02 to (0,0), 50.42 to (10,0), 49.62 to (0,10) → code 2.
  const std::vector<std::int64_t> want = {0, 1, 2, 3, 2};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(idx[i].item<std::int64_t>(), want[i]) << "row " << i;
}

TEST(Quantizer, NearestCodeMatchesBruteForce) {
  torch::manual_seed(3);
  const auto codebook = torch::randn({32, 6});
  const auto x = torch::randn({200, 6});
  const auto idx = nearest_code(x, codebook);
  const auto brute = std::get<1>((x.unsqueeze(1) - codebook.unsqueeze(0)).pow(2).sum(2).min(1));
  EXPECT_TRUE(torch::equal(idx, brute));
}

TEST(Quantizer, StraightThroughGradient) {
  VqVaeConfig c = tiny_config();
  c.codebook_size = 3;
  c.code_dim = 2;
  Quantizer q(c);
  q->eval();
  {
    torch::NoGradGuard g;
    q->codebook.copy_(torch::tensor({0.f, 0.f, 1.f, 1.f, -1.f, 2.f}).view({3, 2}));
  }
  // z (B=1, d=2, L=3): columns (0.1, -0.1), (0.9, 1.2), (-0.8, 1.9) → codes 0, 1, 2.
  auto z = torch::tensor({0.1f, 0.9f, -0.8f, -0.1f, 1.2f, 1.9f}).view({1, 2, 3}).requires_grad_(true);
  const auto out = q->forward(z);
  EXPECT_EQ(out.indices[0][0].item<std::int64_t>(), 0);
  EXPECT_EQ(out.indices[0][1].item<std::int64_t>(), 1);
  EXPECT_EQ(out.indices[0][2].item<std::int64_t>(), 2);
  // Forward value: the codes.
  EXPECT_TRUE(torch::allclose(out.quantized[0].t(), q->codebook));
  // Backward: identity to z.
  const auto w = torch::arange(6, torch::kFloat32).view({1, 2, 3});
  (out.quantized * w).sum().backward();
  EXPECT_TRUE(torch::equal(z.grad(), w));
  // Commitment: mean squared distance to the chosen codes.
  const double want = (0.01 + 0.01 + 0.01 + 0.04 + 0.04 + 0.01) / 6.0;
  EXPECT_NEAR(out.commit_loss.item<double>(), want, 1e-6);
}

TEST(Quantizer, EmaUpdateOnHandCase) {
  auto codebook = torch::tensor({0.f, 0.f, 10.f, 10.f}).view({2, 2});
  auto code_sum = torch::tensor({0.f, 0.f, 10.f, 10.f}).view({2, 2});
  auto code_count = torch::tensor({1.f, 1.f});
  const auto x = torch::tensor({2.f, 0.f, 0.f, 2.f, 12.f, 10.f}).view({3, 2});
  const auto idx = torch::tensor({0, 0, 1}, torch::kLong);
  const auto rows = torch::full({2, 2}, 99.f);
  const auto counts = ema_update(codebook, code_sum, code_count, x, idx, 0.5, true, 1.0, rows);
  EXPECT_TRUE(torch::equal(counts, torch::tensor({2.f, 1.f})));
  // sum: 0.5·(0,0) + 0.5·(2,2) = (1,1); count 0.5·1 + 0.5·2 = 1.5 → code 0 = (2/3, 2/3).
  // code 1: sum 0.5·(10,10) + 0.5·(12,10) = (11,10); count 1 → (11, 10).
  EXPECT_TRUE(torch::allclose(code_sum, torch::tensor({1.f, 1.f, 11.f, 10.f}).view({2, 2})));
  EXPECT_TRUE(torch::allclose(code_count, torch::tensor({1.5f, 1.f})));
  EXPECT_TRUE(torch::allclose(codebook, torch::tensor({2.f / 3, 2.f / 3, 11.f, 10.f}).view({2, 2})));
}

TEST(Quantizer, DeadCodeIsResetToARandomRow) {
  auto codebook = torch::tensor({0.f, 0.f, 10.f, 10.f, 50.f, 50.f}).view({3, 2});
  auto code_sum = codebook.clone();
  auto code_count = torch::ones({3});
  const auto x = torch::tensor({1.f, 1.f, 9.f, 9.f}).view({2, 2});
  const auto idx = torch::tensor({0, 1}, torch::kLong);
  const auto rows = torch::tensor({7.f, 7.f, 8.f, 8.f, 9.f, 9.f}).view({3, 2});
  ema_update(codebook, code_sum, code_count, x, idx, 0.9, true, 0.95, rows);
  // Codes 0 and 1 got one point each: count 0.9 + 0.1 = 1 ≥ 0.95, alive. Code 2: 0.9, dead.
  EXPECT_TRUE(torch::allclose(codebook[0], torch::tensor({0.1f, 0.1f})));
  EXPECT_TRUE(torch::allclose(codebook[1], torch::tensor({9.9f, 9.9f})));
  EXPECT_TRUE(torch::equal(codebook[2], torch::tensor({9.f, 9.f})));
  // Without reset the dead code keeps its EMA value.
  auto cb2 = torch::tensor({0.f, 0.f, 10.f, 10.f, 50.f, 50.f}).view({3, 2});
  auto sum2 = cb2.clone();
  auto count2 = torch::ones({3});
  ema_update(cb2, sum2, count2, x, idx, 0.9, false, 0.95, rows);
  EXPECT_TRUE(torch::allclose(cb2[2], torch::tensor({50.f, 50.f})));
}

TEST(Quantizer, PerplexityOfCounts) {
  EXPECT_NEAR(perplexity_of_counts(torch::tensor({5.f, 5.f, 5.f, 5.f})), 4.0, 1e-6);
  EXPECT_NEAR(perplexity_of_counts(torch::tensor({9.f, 0.f, 0.f})), 1.0, 1e-6);
  EXPECT_EQ(perplexity_of_counts(torch::zeros({3})), 0.0);
}

TEST(Quantizer, RandomRowsTilesSmallBatches) {
  torch::manual_seed(1);
  const auto x = torch::tensor({1.f, 2.f, 3.f, 4.f}).view({2, 2});
  const auto r = random_rows(x, 5);
  ASSERT_EQ(r.sizes(), (std::vector<std::int64_t>{5, 2}));
  // Every row is one of x's rows plus noise of σ = 0.01/√2.
  for (int i = 0; i < 5; ++i) {
    const double d0 = (r[i] - x[0]).abs().max().item<double>(), d1 = (r[i] - x[1]).abs().max().item<double>();
    EXPECT_LT(std::min(d0, d1), 0.05);
  }
}

TEST(Quantizer, TrainingInitialisesCodebookFromData) {
  VqVaeConfig c = tiny_config();
  torch::manual_seed(2);
  Quantizer q(c);
  q->train();
  const auto z = torch::randn({4, c.code_dim, 8}) + 3.0;
  q->forward(z);
  EXPECT_EQ(q->initialized.item<std::uint8_t>(), 1);
  EXPECT_GT(q->codebook.mean().item<double>(), 2.0);  // drawn from z, not the zero init
}

TEST(VqVaeNet, ShapesForWindow32) {
  torch::manual_seed(0);
  VqVaeNet net(tiny_config());
  const auto x = torch::randn({3, 32, 263});
  const auto out = net->forward(x);
  EXPECT_EQ(out.recon.sizes(), x.sizes());
  EXPECT_EQ(out.q.indices.sizes(), (std::vector<std::int64_t>{3, 8}));  // 32 / 4
  EXPECT_EQ(out.q.quantized.sizes(), (std::vector<std::int64_t>{3, 8, 8}));
  EXPECT_EQ(net->cfg.frames_per_token(), 4);
}

TEST(VqVaeNet, DownsamplingFactorFollowsDownT) {
  VqVaeConfig c = tiny_config();
  c.down_t = 3;
  torch::manual_seed(0);
  VqVaeNet net(c);
  net->eval();
  EXPECT_EQ(net->encode(torch::randn({1, 64, 263})).size(1), 8);
  EXPECT_EQ(net->decode(torch::zeros({1, 8}, torch::kLong)).size(1), 64);
}

TEST(VqVaeNet, OddLengthsArePaddedByRepeatingTheLastFrame) {
  torch::manual_seed(0);
  VqVaeNet net(tiny_config());
  net->eval();
  for (std::int64_t t : {1, 3, 4, 5, 31, 33, 34}) {
    const auto idx = net->encode(torch::randn({2, t, 263}));
    EXPECT_EQ(idx.size(1), (t + 3) / 4) << "T = " << t;
    EXPECT_EQ(net->decode(idx).size(1), (t + 3) / 4 * 4) << "T = " << t;
  }
  const auto x = torch::arange(3 * 2, torch::kFloat32).view({1, 3, 2});
  const auto p = pad_to_multiple(x, 4);
  ASSERT_EQ(p.size(1), 4);
  EXPECT_TRUE(torch::equal(p[0][3], x[0][2]));
  EXPECT_TRUE(torch::equal(p.narrow(1, 0, 3), x));
  // Encoding the padded clip equals encoding the unpadded one.
  const auto y = torch::randn({1, 33, 263});
  EXPECT_TRUE(torch::equal(net->encode(y), net->encode(pad_to_multiple(y, 4))));
}

TEST(VqVaeLosses, ReconstructionAndAdversarialTerms) {
  const auto a = torch::tensor({0.f, 0.f, 0.f, 0.f}), b = torch::tensor({0.5f, -2.f, 1.f, 0.f});
  EXPECT_NEAR(recon_loss("l1", a, b).item<double>(), (0.5 + 2 + 1) / 4, 1e-6);
  // smooth-L1 (β = 1): 0.5·0.25, 2 − 0.5, 1 − 0.5, 0.
  EXPECT_NEAR(recon_loss("smooth_l1", a, b).item<double>(), (0.125 + 1.5 + 0.5) / 4, 1e-6);
  const auto x = torch::zeros({1, 2, 263});
  x.narrow(2, 4, 63).fill_(1.0);
  EXPECT_EQ(ric_part(x).sizes(), (std::vector<std::int64_t>{1, 2, 63}));
  EXPECT_EQ(ric_part(x).min().item<float>(), 1.0f);
  const auto real = torch::tensor({2.f, 0.5f}), fake = torch::tensor({-2.f, 0.f});
  EXPECT_NEAR(discriminator_loss("hinge", real, fake).item<double>(), (0 + 0.5) / 2 + (0 + 1) / 2.0, 1e-6);
  EXPECT_NEAR(generator_adv_loss("hinge", fake).item<double>(), 1.0, 1e-6);
  EXPECT_NEAR(discriminator_loss("lsgan", real, fake).item<double>(), (1 + 0.25) / 2 + (4 + 0) / 2.0, 1e-6);
  EXPECT_NEAR(generator_adv_loss("lsgan", fake).item<double>(), (9 + 1) / 2.0, 1e-6);
}

TEST(VqVaeLosses, LearningRateSchedule) {
  VqTrainConfig t;
  t.lr = 1e-3;
  t.epochs = 10;
  t.warmup_steps = 9;
  t.lr_decay_at = {0.5, 0.8};
  t.lr_gamma = 0.1;
  EXPECT_NEAR(scheduled_lr(t, 0, 0), 1e-4, 1e-12);  // (0+1)/(9+1)
  EXPECT_NEAR(scheduled_lr(t, 9, 0), 1e-3, 1e-12);
  EXPECT_NEAR(scheduled_lr(t, 100, 4), 1e-3, 1e-12);
  EXPECT_NEAR(scheduled_lr(t, 100, 5), 1e-4, 1e-12);
  EXPECT_NEAR(scheduled_lr(t, 100, 8), 1e-5, 1e-12);
}

TEST(VqVaeNet, TinyModelOverfitsTinyBatch) {
  torch::manual_seed(5);
  VqVaeConfig c = tiny_config();
  c.width = 32;
  c.code_dim = 16;
  c.codebook_size = 32;
  c.dead_code_threshold = 0.1;
  VqVaeNet net(c);
  net->train();
  // Four smooth windows: low-frequency sinusoids with random amplitudes per dimension.
  const auto t = torch::arange(32, torch::kFloat32).view({1, 32, 1});
  const auto x = torch::sin(t * 0.2 + torch::rand({4, 1, 263}) * 6) * torch::rand({4, 1, 263});
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(3e-3));
  double first = 0, last = 0;
  for (int step = 0; step < 500; ++step) {
    const auto out = net->forward(x);
    const auto rec = recon_loss("l1", out.recon, x);
    const auto loss = rec + 0.02 * out.q.commit_loss;
    opt.zero_grad();
    loss.backward();
    opt.step();
    if (step == 0) first = rec.item<double>();
    last = rec.item<double>();
  }
  std::cout << "[ overfit ] recon L1 " << first << " -> " << last << "\n";
  EXPECT_LT(last, first / 10.0);
}
