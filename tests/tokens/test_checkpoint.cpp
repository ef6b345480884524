// nn/checkpoint: model files reload bit-for-bit and reject other configurations; checkpoints
// restore modules, optimizer state and both RNGs so that training continues identically;
// damaged files (truncated, flipped byte, wrong magic, garbage) give clear InputErrors.
#include <gtest/gtest.h>

#include <fstream>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/nn/checkpoint.hpp"
#include "oad2d/tokens/vqvae_net_torch.hpp"
#include "support/test_support.hpp"

using namespace oad2d;
using oad2d::test::TempDir;

namespace {

tokens::VqVaeConfig small_config() {
  tokens::VqVaeConfig c;
  c.width = 16;
  c.code_dim = 8;
  c.codebook_size = 16;
  c.depth = 2;
  return c;
}

void expect_same_state(torch::nn::Module& a, torch::nn::Module& b) {
  const auto pa = a.named_parameters(), pb = b.named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
  const auto ba = a.named_buffers(), bb = b.named_buffers();
  ASSERT_EQ(ba.size(), bb.size());
  for (const auto& p : ba) EXPECT_TRUE(torch::equal(p.value(), bb[p.key()])) << p.key();
}

// One training step of `net` on fixed data with `opt`; returns the loss.
double step(tokens::detail::VqVaeNet& net, torch::optim::Optimizer& opt, const torch::Tensor& x) {
  const auto out = net->forward(x);
  const auto loss = (out.recon - x).abs().mean() + 0.02 * out.q.commit_loss;
  opt.zero_grad();
  loss.backward();
  opt.step();
  return loss.item<double>();
}

std::string corrupt_message(const std::string& path) {
  try {
    nn::peek_checkpoint(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ModelFile, SaveLoadIsBitForBit) {
  TempDir dir;
  torch::manual_seed(11);
  tokens::detail::VqVaeNet a(small_config());
  a->train();
  a->forward(torch::randn({2, 32, 263}));  // initialise the codebook, move the EMA buffers
  const auto info = nn::save_module_file(dir.file("model.pt"), *a, {{"hello", 1}});
  EXPECT_GT(info.bytes, 0u);
  torch::manual_seed(999);  // a different random init, overwritten by the load
  tokens::detail::VqVaeNet b(small_config());
  const auto back = nn::load_module_file(dir.file("model.pt"), *b, &info);
  EXPECT_EQ(back.at("hello"), 1);
  expect_same_state(*a, *b);
  a->eval();
  b->eval();
  const auto x = torch::randn({1, 40, 263});
  EXPECT_TRUE(torch::equal(a->encode(x), b->encode(x)));
  EXPECT_TRUE(torch::equal(a->decode(a->encode(x)), b->decode(b->encode(x))));
}

TEST(ModelFile, RejectsOtherConfigurationsAndDamage) {
  TempDir dir;
  tokens::detail::VqVaeNet a(small_config());
  const auto info = nn::save_module_file(dir.file("model.pt"), *a, {});
  auto other = small_config();
  other.codebook_size = 32;
  tokens::detail::VqVaeNet b(other);
  try {
    nn::load_module_file(dir.file("model.pt"), *b);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("quantizer.codebook"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("model.pt"), std::string::npos) << e.what();
  }
  auto deeper = small_config();
  deeper.depth = 3;
  tokens::detail::VqVaeNet c(deeper);
  EXPECT_THROW(nn::load_module_file(dir.file("model.pt"), *c), InputError);
  // A flipped byte is caught by the recorded CRC; garbage by the zip reader.
  std::string bytes = read_file(dir.file("model.pt"));
  bytes[bytes.size() / 2] ^= 0x5a;
  write_file_atomic(dir.file("model.pt"), bytes);
  EXPECT_THROW(nn::load_module_file(dir.file("model.pt"), *a, &info), InputError);
  write_file_atomic(dir.file("garbage.pt"), "this is not a torch archive");
  EXPECT_THROW(nn::load_module_file(dir.file("garbage.pt"), *a), InputError);
  EXPECT_THROW(nn::load_module_file(dir.file("absent.pt"), *a), InputError);
}

TEST(Checkpoint, TrainingStateJsonRoundTrip) {
  nn::TrainingState s;
  s.epoch = 3;
  s.step = 77;
  s.batch_in_epoch = 2;
  s.batches_in_epoch = 9;
  s.rng.seed(5);
  s.rng();
  s.data_order = {4, 1, 0, 7};
  s.epoch_sums = {{"loss", 0.1 + 0.2}, {"batches", 2}};
  s.log = nlohmann::json::array({{{"epoch", 1}}});
  s.config = {{"a", 1}};
  s.extra = {{"b", "x"}};
  const auto back = nn::training_state_from_json(
      nlohmann::json::parse(nn::training_state_to_json(s).dump()), "test");
  EXPECT_EQ(back.epoch, 3);
  EXPECT_EQ(back.step, 77);
  EXPECT_EQ(back.batch_in_epoch, 2);
  EXPECT_EQ(back.batches_in_epoch, 9);
  EXPECT_EQ(back.data_order, s.data_order);
  EXPECT_EQ(back.epoch_sums.at("loss"), 0.1 + 0.2);  // doubles survive JSON exactly
  EXPECT_EQ(back.log, s.log);
  EXPECT_EQ(back.config, s.config);
  EXPECT_EQ(back.extra, s.extra);
  auto r1 = s.rng, r2 = back.rng;
  EXPECT_EQ(r1(), r2());
}

TEST(Checkpoint, ResumedTrainingIsIdentical) {
  TempDir dir;
  const auto x = [] {
    torch::manual_seed(42);
    return torch::randn({4, 32, 263});
  }();
  // Uninterrupted: 6 steps.
  torch::manual_seed(1);
  tokens::detail::VqVaeNet a(small_config());
  a->train();
  torch::optim::Adam opt_a(a->parameters(), torch::optim::AdamOptions(1e-3));
  for (int i = 0; i < 6; ++i) step(a, opt_a, x);
  const auto after_a = torch::randn({3});  // the generator's position after training

  // Interrupted after 3 steps: checkpoint, then continue in fresh objects.
  torch::manual_seed(1);
  tokens::detail::VqVaeNet b(small_config());
  b->train();
  torch::optim::Adam opt_b(b->parameters(), torch::optim::AdamOptions(1e-3));
  for (int i = 0; i < 3; ++i) step(b, opt_b, x);
  nn::TrainingState st;
  st.step = 3;
  st.rng.seed(9);
  st.config = {{"k", "v"}};
  nn::save_checkpoint(dir.file("ckpt.pt"), {{{"net", b.get()}}, {{"opt", &opt_b}}}, st);
  torch::manual_seed(12345);  // disturb the generator; the checkpoint must restore it
  torch::randn({100});

  tokens::detail::VqVaeNet c(small_config());
  c->train();
  torch::optim::Adam opt_c(c->parameters(), torch::optim::AdamOptions(1e-3));
  const auto loaded = nn::load_checkpoint(dir.file("ckpt.pt"), {{{"net", c.get()}}, {{"opt", &opt_c}}});
  EXPECT_EQ(loaded.step, 3);
  EXPECT_EQ(loaded.config, st.config);
  for (int i = 0; i < 3; ++i) step(c, opt_c, x);
  expect_same_state(*a, *c);
  EXPECT_TRUE(torch::equal(after_a, torch::randn({3})));
}

TEST(Checkpoint, DamagedFilesGiveClearErrors) {
  TempDir dir;
  tokens::detail::VqVaeNet a(small_config());
  torch::optim::Adam opt(a->parameters());
  nn::TrainingState st;
  const std::string path = dir.file("ckpt.pt");
  nn::save_checkpoint(path, {{{"net", a.get()}}, {{"opt", &opt}}}, st);
  EXPECT_NO_THROW(nn::peek_checkpoint(path));
  const std::string good = read_file(path);

  write_file_atomic(path, good.substr(0, good.size() - 100));
  EXPECT_NE(corrupt_message(path).find("truncated"), std::string::npos) << corrupt_message(path);
  std::string flipped = good;
  flipped[good.size() - 200] ^= 1;
  write_file_atomic(path, flipped);
  EXPECT_NE(corrupt_message(path).find("CRC-32"), std::string::npos) << corrupt_message(path);
  write_file_atomic(path, "PK\x03\x04 something else entirely, long enough for a header");
  EXPECT_NE(corrupt_message(path).find("bad magic"), std::string::npos) << corrupt_message(path);
  EXPECT_NE(corrupt_message(path).find(path), std::string::npos);
  // A module the checkpoint does not hold.
  write_file_atomic(path, good);
  tokens::detail::VqVaeNet other(small_config());
  EXPECT_THROW(nn::load_checkpoint(path, {{{"missing", other.get()}}, {}}), InputError);
  EXPECT_THROW(nn::peek_checkpoint(dir.file("absent.pt")), InputError);
}

TEST(Checkpoint, TorchRngStateRoundTrip) {
  torch::manual_seed(3);
  const auto state = nn::torch_rng_state();
  const auto a = torch::rand({5});
  nn::set_torch_rng_state(state);
  EXPECT_TRUE(torch::equal(a, torch::rand({5})));
}
