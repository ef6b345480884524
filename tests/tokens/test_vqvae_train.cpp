// VQ-VAE end to end on a tiny made-up dataset: train → model folder → reload → tokens; resume
// after a real SIGKILL ends with bit-identical weights; the `tokenize` and `train-vqvae` CLIs
// and their errors (missing model folder, corrupt files → exit 3; unwritable output → 1).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/npy.hpp"
#include "oad2d/motion/humanml3d_io.hpp"
#include "oad2d/nn/checkpoint.hpp"
#include "oad2d/tokens/vqvae.hpp"
#include "oad2d/tokens/vqvae_net_torch.hpp"
#include "oad2d/train/vqvae_data.hpp"
#include "oad2d/train/vqvae_train.hpp"
#include "support/test_support.hpp"
#include "tokens_fixture.hpp"

extern char** environ;

using namespace oad2d;
using oad2d::test::TempDir;
namespace fs = std::filesystem;

namespace {

// A model small enough to train in well under a second.
void tiny(tokens::VqVaeConfig& m, tokens::VqTrainConfig& t) {
  m.width = 16;
  m.code_dim = 8;
  m.codebook_size = 16;
  m.depth = 1;
  t.epochs = 2;
  t.batch = 4;
  t.window = 16;
  t.lr = 2e-3;
  t.warmup_steps = 2;
  t.gan_start_epoch = -1;
  t.seed = 3;
}

const std::vector<std::string> kTinyFlags = {"--width", "16", "--code-dim", "8", "--codebook", "16",
                                             "--depth", "1", "--batch", "2", "--window", "16",
                                             "--lr", "2e-3", "--warmup", "2", "--seed", "3",
                                             "--threads", "1", "--gan-start-epoch", "1", "--gan-weight", "0.05"};

tokens::VqTrainResult train_tiny(const std::string& data, const std::string& out) {
  tokens::VqTrainOptions o;
  o.data_dir = data;
  o.out_dir = out;
  tiny(o.model, o.train);
  o.progress = false;
  return tokens::train_vqvae(o);
}

// Spawns argv without waiting; stdout/stderr go to /dev/null.
pid_t spawn(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

void expect_same_weights(const std::string& dir_a, const std::string& dir_b) {
  nlohmann::json ma, mb;
  auto a = tokens::detail::load_model_dir(dir_a, ma);
  auto b = tokens::detail::load_model_dir(dir_b, mb);
  std::size_t n = 0;
  for (const auto& p : a->named_parameters()) {
    EXPECT_TRUE(torch::equal(p.value(), b->named_parameters()[p.key()])) << p.key();
    ++n;
  }
  for (const auto& p : a->named_buffers()) EXPECT_TRUE(torch::equal(p.value(), b->named_buffers()[p.key()])) << p.key();
  EXPECT_GT(n, 10u);
}

nlohmann::json log_without_time(const std::string& path) {
  auto log = nlohmann::json::parse(read_file(path));
  for (auto& rec : log) {
    rec.erase("seconds");
    rec.erase("train_seconds");
  }
  return log;
}

}  // namespace

TEST(VqVaeTrain, TinyRunWritesAReloadableModelFolder) {
  TempDir dir;
  const std::string data = dir.file("data"), out = dir.file("model");
  test::make_tiny_dataset(data);
  const auto r = train_tiny(data, out);
  EXPECT_FALSE(r.resumed);
  for (const char* f : {"model.pt", "meta.json", "train_log.json"}) EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  EXPECT_FALSE(fs::exists(fs::path(out) / "checkpoint.pt"));
  const auto meta = nlohmann::json::parse(read_file(out + "/meta.json"));
  EXPECT_EQ(meta.at("format"), "oad2d-vqvae");
  EXPECT_EQ(meta.at("model").at("codebook_size"), 16);
  EXPECT_EQ(meta.at("seed"), 3);
  EXPECT_EQ(meta.at("data").at("train_clips"), 6);
  for (const char* split : {"val", "test"}) {
    const auto& m = meta.at("metrics").at(split);
    EXPECT_GT(m.at("mpjpe_mm").get<double>(), 0.0) << split;
    EXPECT_GT(m.at("codebook_usage").get<double>(), 0.0) << split;
    EXPECT_LE(m.at("codebook_usage").get<double>(), 1.0) << split;
    EXPECT_GE(m.at("perplexity").get<double>(), 1.0) << split;
  }
  EXPECT_EQ(nlohmann::json::parse(read_file(out + "/train_log.json")).size(), 2u);

  const auto vq = tokens::VqVaeModel::load(out);
  const datasets::HumanML3DDataset ds(data);
  const motion::Features f = ds.features("000000");
  const auto tok = vq.encode(f);
  EXPECT_EQ(static_cast<std::int64_t>(tok.size()), (f.frames + 3) / 4);
  for (auto t : tok) EXPECT_TRUE(t >= 0 && t < 16);
  const auto back = vq.decode(tok, f.frames);
  EXPECT_EQ(back.frames, f.frames);
  EXPECT_EQ(back.data.size(), f.data.size());
  // A second load decodes identically; a batch equals one-by-one.
  const auto vq2 = tokens::VqVaeModel::load(out);
  EXPECT_EQ(vq2.decode(tok, f.frames).data, back.data);
  const auto f2 = ds.features("000001");
  const auto batch = vq.encode_batch({f, f2, f});
  EXPECT_EQ(batch[0], tok);
  EXPECT_EQ(batch[2], tok);
  EXPECT_EQ(batch[1], vq.encode(f2));
  EXPECT_THROW(vq.decode({0, 99}), InputError);

  // --resume on the finished folder does nothing; a different config is refused.
  tokens::VqTrainOptions o;
  o.data_dir = data;
  o.out_dir = out;
  tiny(o.model, o.train);
  o.progress = false;
  o.resume = true;
  EXPECT_TRUE(tokens::train_vqvae(o).already_done);
}

TEST(VqVaeTrain, ResumeRefusesAnotherConfig) {
  TempDir dir;
  const std::string data = dir.file("data"), out = dir.file("model");
  test::make_tiny_dataset(data);
  tokens::VqTrainOptions o;
  o.data_dir = data;
  o.out_dir = out;
  tiny(o.model, o.train);
  o.progress = false;
  o.keep_checkpoint = true;
  tokens::train_vqvae(o);
  ASSERT_TRUE(fs::exists(out + "/checkpoint.pt"));
  o.resume = true;
  o.train.lr = 1e-2;
  try {
    tokens::train_vqvae(o);
    FAIL() << "expected UsageError";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("/train/lr"), std::string::npos) << e.what();
  }
}

TEST(VqVaeTrain, ResumeAfterSigkillGivesIdenticalWeights) {
  TempDir dir;
  const std::string data = dir.file("data");
  test::TinyDatasetSpec spec;
  spec.train = 8;
  test::make_tiny_dataset(data, spec);
  std::vector<std::string> base = {test::cli_path(), "train-vqvae", "--data", data, "--epochs", "5",
                                   "--checkpoint-steps", "3", "--resume", "--quiet"};
  base.insert(base.end(), kTinyFlags.begin(), kTinyFlags.end());
  auto with_out = [&](const std::string& out) {
    auto a = base;
    a.insert(a.begin() + 2, {"--out", out});
    return a;
  };
  // Uninterrupted reference run.
  const std::string ref = dir.file("ref"), cut = dir.file("cut");
  auto r = test::run_command(with_out(ref));
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // Same command, killed with SIGKILL as soon as its first checkpoint exists.
  const pid_t pid = spawn(with_out(cut));
  ASSERT_GT(pid, 0);
  const std::string ckpt = cut + "/checkpoint.pt";
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(ckpt) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  ASSERT_TRUE(fs::exists(ckpt)) << "no checkpoint appeared";
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the run ended before the kill";
  ASSERT_FALSE(fs::exists(cut + "/model.pt"));
  const auto at = nn::peek_checkpoint(ckpt);
  std::cout << "[ killed ] at epoch " << at.epoch + 1 << ", batch " << at.batch_in_epoch << "/"
            << at.batches_in_epoch << ", step " << at.step << "\n";
  EXPECT_GT(at.batch_in_epoch, 0) << "expected a mid-epoch checkpoint";

  // Rerun the same command: it resumes and ends where the reference did, bit for bit.
  r = test::run_command(with_out(cut));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out).at("resumed").get<bool>()) << r.out;
  expect_same_weights(ref, cut);
  EXPECT_EQ(log_without_time(ref + "/train_log.json"), log_without_time(cut + "/train_log.json"));
  const auto mr = nlohmann::json::parse(read_file(ref + "/meta.json"));
  const auto mc = nlohmann::json::parse(read_file(cut + "/meta.json"));
  EXPECT_EQ(mr.at("metrics"), mc.at("metrics"));
  EXPECT_EQ(mr.at("model_file"), mc.at("model_file"));  // same bytes, same CRC
}

TEST(VqVaeCli, TokenizeMotionFileAndDataset) {
  TempDir dir;
  const std::string data = dir.file("data"), model = dir.file("model");
  test::make_tiny_dataset(data);
  train_tiny(data, model);
  const Motion joints = test::walking_clip(45, 99);
  motion::save_joints_npy(dir.file("walk.npy"), joints);

  auto r = test::run_cli({"tokenize", "--model", model, "--in", dir.file("walk.npy"), "--out", dir.file("t.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(dir.file("t.json")));
  EXPECT_EQ(j.at("frames"), 44);  // 45 joint frames → 44 feature rows
  const auto tok = j.at("tokens").get<std::vector<std::int32_t>>();
  EXPECT_EQ(tok.size(), 11u);     // ceil(44 / 4)
  EXPECT_EQ(j.at("codebook_size"), 16);
  const auto vq = tokens::VqVaeModel::load(model);
  EXPECT_EQ(tok, vq.encode(motion::compute_features(joints)));

  r = test::run_cli({"tokenize", "--model", model, "--in", dir.file("walk.npy"), "--out", dir.file("t.npy")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Array a = npy::load(dir.file("t.npy"));
  EXPECT_EQ(a.shape(), (std::vector<std::int64_t>{11}));
  EXPECT_EQ(a.to_vector<std::int32_t>(), tok);

  // Features .npy in, and a whole folder in.
  motion::save_features_npy(dir.file("feats.npy"), motion::compute_features(joints));
  r = test::run_cli({"tokenize", "--model", model, "--in", dir.file("feats.npy"), "--out", dir.file("f.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(read_file(dir.file("f.json"))).at("tokens").get<std::vector<std::int32_t>>(), tok);
  r = test::run_cli({"tokenize", "--model", model, "--in", data, "--out", dir.file("all.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto all = nlohmann::json::parse(read_file(dir.file("all.json")));
  ASSERT_EQ(all.at("clips").size(), 10u);
  EXPECT_EQ(all["clips"][0]["id"], "000000");
  r = test::run_cli({"tokenize", "--model", model, "--in", data, "--split", "test", "--out", dir.file("test.npy")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(npy::load(dir.file("test.npy")).dim(0), 2);
}

TEST(VqVaeCli, BadInputsGiveClearErrors) {
  TempDir dir;
  const std::string data = dir.file("data"), model = dir.file("model");
  test::make_tiny_dataset(data);
  motion::save_joints_npy(dir.file("walk.npy"), test::walking_clip(30, 1));

  auto r = test::run_cli({"tokenize", "--model", dir.file("nope"), "--in", dir.file("walk.npy"), "--out", dir.file("t.json")});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("no such VQ-VAE model folder"), std::string::npos) << r.err;

  train_tiny(data, model);
  write_file_atomic(model + "/model.pt", "garbage");
  r = test::run_cli({"tokenize", "--model", model, "--in", dir.file("walk.npy"), "--out", dir.file("t.json")});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("model.pt"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("t.json")));

  train_tiny(data, model);
  r = test::run_cli({"tokenize", "--model", model, "--in", dir.file("missing.npy"), "--out", dir.file("t.json")});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("missing.npy"), std::string::npos) << r.err;
  r = test::run_cli({"tokenize", "--model", model, "--in", dir.file("walk.npy"), "--out", dir.file("t.txt")});
  EXPECT_EQ(r.exit_code, 2);

  // A corrupt checkpoint on --resume.
  write_file_atomic(model + "/checkpoint.pt", "OAD2DCKP but then nothing useful");
  std::vector<std::string> args = {"train-vqvae", "--data", data, "--out", model, "--resume", "--epochs", "1"};
  args.insert(args.end(), kTinyFlags.begin(), kTinyFlags.end());
  r = test::run_cli(args);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("corrupt checkpoint"), std::string::npos) << r.err;

  // Data folder missing → 3; output that cannot be a folder → 1; bad flag value → 2.
  args[2] = dir.file("no-data");
  r = test::run_cli(args);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  args[2] = data;
  args[4] = dir.file("walk.npy");
  r = test::run_cli(args);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  args[4] = dir.file("m2");
  args.push_back("--quantizer");
  args.push_back("fancy");
  r = test::run_cli(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(VqVaeData, WindowPlanAndMetrics) {
  std::mt19937_64 a(5), b(5);
  const std::vector<std::int64_t> frames = {10, 40, 64, 33};
  const auto p = tokens::plan_windows(frames, 32, a);
  EXPECT_EQ(p, tokens::plan_windows(frames, 32, b));
  // Clip 0 is too short; 40 → 1 window, 64 → 2, 33 → 1.
  ASSERT_EQ(p.size(), 8u);
  std::vector<int> per_clip(4, 0);
  for (std::size_t i = 0; i < p.size(); i += 2) {
    ++per_clip[p[i]];
    EXPECT_GE(p[i + 1], 0);
    EXPECT_LE(p[i + 1] + 32, frames[p[i]]);
  }
  EXPECT_EQ(per_clip, (std::vector<int>{0, 1, 2, 1}));

  const auto cs = tokens::codebook_stats({{0, 1, 2, 3}, {0, 1, 2, 3}}, 8);
  EXPECT_EQ(cs.used, 4);
  EXPECT_DOUBLE_EQ(cs.usage, 0.5);
  EXPECT_NEAR(cs.perplexity, 4.0, 1e-12);

  const auto f = motion::compute_features(test::walking_clip(30, 2));
  tokens::MpjpeSums s;
  s.add(f, f);
  EXPECT_EQ(s.global_mean(), 0.0);
  motion::Features g = f;
  // Everything 1 cm higher: root_y and the heights in ric_data (absolute, not root-relative).
  for (std::int64_t t = 0; t < g.frames; ++t) {
    g.data[t * 263 + 3] += 0.01f;
    for (int j = 0; j < 21; ++j) g.data[t * 263 + 4 + 3 * j + 1] += 0.01f;
  }
  tokens::MpjpeSums s2;
  s2.add(f, g);
  EXPECT_NEAR(s2.global_mean(), 10.0, 1e-3);
  EXPECT_NEAR(s2.root_relative_mean(), 0.0, 1e-3);

  tokens::Normalizer n{std::vector<float>(263, 1.0f), std::vector<float>(263, 2.0f)};
  n.std[5] = 0.0f;  // a constant feature: divided by 1, not 0
  const auto x = n.apply(f);
  const auto back = n.invert(x, f.frames);
  for (std::size_t i = 0; i < f.data.size(); ++i) ASSERT_NEAR(back.data[i], f.data[i], 1e-5);
  EXPECT_FLOAT_EQ(x[5], f.data[5] - 1.0f);
}
