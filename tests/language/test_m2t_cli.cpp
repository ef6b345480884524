// The real CLI on a tiny synthetic corpus: train-m2t (files, kill -9 + --resume equivalence),
// describe (windows and time stamps), eval-m2t (metrics, eval-text files) and bad inputs.
// One fixture builds the corpus, a tiny VQ-VAE and a tiny M2T model once for the suite.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/npy.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
using oad2d::test::run_cli;

namespace {

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(oad2d::read_file(path)); }

// A tiny model, fast on two cores; 3 epochs of ~6 batches, checkpoints every 2 steps.
std::vector<std::string> tiny_train_args(const std::string& data, const std::string& vq, const std::string& out) {
  return {"-q",          "train-m2t",        "--data",     data,   "--vqvae",          vq,     "--out",
          out,           "--preset",         "cpu",        "--d-model", "32",           "--heads", "2",
          "--encoder-layers", "1",           "--decoder-layers", "1", "--ffn",          "64",   "--epochs",
          "3",           "--batch",          "8",          "--lr", "3e-3",             "--warmup", "2",
          "--token-drop", "0.2",             "--seed",     "7",    "--checkpoint-steps", "2", "--threads", "1"};
}

class M2TCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new oad2d::test::TempDir();
    data_ = dir_->file("synth");
    vq_ = dir_->file("vq");
    model_ = dir_->file("m2t");
    auto r = oad2d::test::make_tiny_corpus_and_vqvae(data_, vq_, 16, 4);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_cli(tiny_train_args(data_, vq_, model_));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    train_stdout_ = r.out;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static oad2d::test::TempDir* dir_;
  static std::string data_, vq_, model_, train_stdout_;
};

oad2d::test::TempDir* M2TCli::dir_ = nullptr;
std::string M2TCli::data_, M2TCli::vq_, M2TCli::model_, M2TCli::train_stdout_;

}  // namespace

TEST_F(M2TCli, TrainWritesTheModelFolder) {
  if (HasFatalFailure() || !dir_) GTEST_SKIP();
  for (const char* f : {"model.pt", "meta.json", "vocab.json", "train_log.json", "motion_tokens.json"})
    EXPECT_TRUE(fs::exists(fs::path(model_) / f)) << f;
  EXPECT_FALSE(fs::exists(fs::path(model_) / "checkpoint.pt"));  // removed after the last epoch
  const auto meta = read_json(model_ + "/meta.json");
  EXPECT_EQ(meta["format"], "oad2d-m2t");
  EXPECT_EQ(meta["config"]["d_model"], 32);
  EXPECT_EQ(meta["config"]["motion_codes"], 32);  // from the VQ-VAE
  EXPECT_EQ(meta["seed"], 7);
  EXPECT_EQ(meta["training"]["epochs"], 3);
  for (const char* k : {"bleu1", "bleu4", "rouge_l", "cider"}) EXPECT_TRUE(meta["metrics"]["test"].contains(k)) << k;
  EXPECT_TRUE(meta["metrics"]["test"]["lemmas"].contains("bleu4"));
  EXPECT_GT(meta["metrics"]["test"]["samples"].get<int>(), 0);
  EXPECT_EQ(meta["model_file"]["bytes"].get<std::uint64_t>(), fs::file_size(model_ + "/model.pt"));
  const auto log = read_json(model_ + "/train_log.json");
  ASSERT_EQ(log.size(), 3u);
  EXPECT_TRUE(log[0].contains("val_loss"));
  const auto out = nlohmann::json::parse(train_stdout_);
  EXPECT_EQ(out["resumed"], false);
}

TEST_F(M2TCli, KilledRunResumesToIdenticalWeights) {
  if (!dir_) GTEST_SKIP();
  // Checkpoints every 2 steps and at epoch ends; SIGKILL in the middle of epoch 2 (after the
  // step, before its checkpoint) leaves an earlier mid-epoch checkpoint; --resume continues.
  const auto n = read_json(model_ + "/meta.json")["data"]["train_samples"].get<std::int64_t>();
  const std::int64_t per_epoch = (n + 7) / 8;
  ASSERT_GE(per_epoch, 4);
  const std::int64_t kill_step = per_epoch + per_epoch / 2 + 1;
  const std::string out = dir_->file("killed");
  auto args = tiny_train_args(data_, vq_, out);
  auto kill_args = args;
  kill_args.insert(kill_args.end(), {"--debug-kill-after-step", std::to_string(kill_step)});
  auto r = run_cli(kill_args);
  EXPECT_EQ(r.exit_code, 128 + 9) << r.err;  // SIGKILL
  ASSERT_TRUE(fs::exists(out + "/checkpoint.pt"));
  EXPECT_FALSE(fs::exists(out + "/model.pt"));

  // Resuming with another config is refused.
  auto other = args;
  *(std::find(other.begin(), other.end(), "--lr") + 1) = "1e-3";
  other.push_back("--resume");
  r = run_cli(other);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("checkpoint"), std::string::npos) << r.err;

  args.push_back("--resume");
  r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["resumed"], true);
  EXPECT_EQ(oad2d::read_file(out + "/model.pt"), oad2d::read_file(model_ + "/model.pt"));
  const auto a = read_json(out + "/train_log.json"), b = read_json(model_ + "/train_log.json");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i]["train_loss"], b[i]["train_loss"]) << i;
    EXPECT_EQ(a[i]["val_loss"], b[i]["val_loss"]) << i;
  }
  EXPECT_EQ(read_json(out + "/meta.json")["metrics"], read_json(model_ + "/meta.json")["metrics"]);
  // Once finished, the same command with --resume does nothing.
  r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["already_done"], true);
  EXPECT_EQ(oad2d::read_file(out + "/model.pt"), oad2d::read_file(model_ + "/model.pt"));

  // A corrupt checkpoint is invalid input.
  const std::string bad = dir_->file("corrupt");
  fs::create_directories(bad);
  oad2d::write_file_atomic(bad + "/checkpoint.pt", "OAD2DCKP\x01\x00\x00\x00 truncated");
  auto bad_args = tiny_train_args(data_, vq_, bad);
  bad_args.push_back("--resume");
  r = run_cli(bad_args);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("corrupt checkpoint"), std::string::npos) << r.err;
}

TEST_F(M2TCli, DescribeGivesWindowsWithTimeStamps) {
  if (!dir_) GTEST_SKIP();
  const std::string motion = data_ + "/new_joints/000000.npy";
  const auto frames = oad2d::npy::load(motion).shape()[0];
  const std::int64_t rows = static_cast<std::int64_t>(frames) - 1;  // features of joints
  ASSERT_GT(rows, 60);
  auto r = run_cli({"-q", "describe", "--in", motion, "--out", dir_->file("d.json"), "--window", "2", "--stride",
                    "1", "--model", model_, "--vqvae", vq_});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto d = read_json(dir_->file("d.json"));
  EXPECT_EQ(d["kind"], "joints");
  EXPECT_EQ(d["rows"], rows);
  EXPECT_DOUBLE_EQ(d["duration_s"].get<double>(), rows / 20.0);
  EXPECT_EQ(d["seed"], 7);
  EXPECT_EQ(d["model"]["m2t"], model_);
  const auto& w = d["windows"];
  ASSERT_GE(w.size(), 2u);
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double start = w[i]["start_s"], end = w[i]["end_s"];
    EXPECT_DOUBLE_EQ(start, static_cast<double>(i));  // stride 1 s
    if (i + 1 < w.size()) EXPECT_DOUBLE_EQ(end, start + 2.0);
    EXPECT_FALSE(w[i]["text"].get<std::string>().empty()) << i;
    const auto n_rows = static_cast<std::int64_t>(std::llround((end - start) * 20));
    EXPECT_EQ(w[i]["tokens"].size(), static_cast<std::size_t>((n_rows + 3) / 4)) << i;  // 4 rows per token
  }
  EXPECT_DOUBLE_EQ(w.back()["end_s"].get<double>(), rows / 20.0);  // the last window reaches the end
  EXPECT_LT(w[w.size() - 2]["end_s"].get<double>(), rows / 20.0);  // and only the last

  // Features input: rows = frames; a window longer than the motion → one window.
  const std::string feats = data_ + "/new_joint_vecs/000001.npy";
  const auto frows = static_cast<std::int64_t>(oad2d::npy::load(feats).shape()[0]);
  r = run_cli({"-q", "describe", "--in", feats, "--out", dir_->file("f.json"), "--window", "1000", "--model",
               model_, "--vqvae", vq_, "--beam", "3", "--length-penalty", "0.6"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto f = read_json(dir_->file("f.json"));
  EXPECT_EQ(f["kind"], "features");
  ASSERT_EQ(f["windows"].size(), 1u);
  EXPECT_DOUBLE_EQ(f["windows"][0]["end_s"].get<double>(), frows / 20.0);
  EXPECT_EQ(f["model"]["beam"], 3);
  // The direction guard's course and exclusions are reported; --no-direction-guard turns it off.
  EXPECT_TRUE(f["model"]["direction_guard"].get<bool>());
  for (const auto& win : w) {
    EXPECT_GE(win["pelvis_drop_m"].get<double>(), 0.0);
    EXPECT_GE(win["pelvis_rise_m"].get<double>(), 0.0);
    EXPECT_TRUE(win["excluded_words"].is_array());
  }
  r = run_cli({"-q", "describe", "--in", feats, "--out", dir_->file("g.json"), "--window", "0", "--model", model_,
               "--vqvae", vq_, "--no-direction-guard"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto g = read_json(dir_->file("g.json"));
  EXPECT_FALSE(g["model"]["direction_guard"].get<bool>());
  EXPECT_TRUE(g["windows"][0]["excluded_words"].empty());
}

TEST_F(M2TCli, EvalM2TScoresASplitLikeEvalText) {
  if (!dir_) GTEST_SKIP();
  auto r = run_cli({"-q", "eval-m2t", "--data", data_, "--split", "test", "--model", model_, "--vqvae", vq_,
                    "--hyp-out", dir_->file("h.txt"), "--refs-out", dir_->file("r.jsonl")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["split"], "test");
  EXPECT_GT(j["samples"].get<int>(), 0);
  // Same numbers as meta.json (greedy on the same split) and as eval-text on the written files.
  const auto meta = read_json(model_ + "/meta.json");
  EXPECT_EQ(j["bleu4"], meta["metrics"]["test"]["bleu4"]);
  r = run_cli({"eval-text", "--hyp", dir_->file("h.txt"), "--refs", dir_->file("r.jsonl")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto t = nlohmann::json::parse(r.out);
  for (const char* k : {"bleu1", "bleu4", "rouge_l", "cider"}) EXPECT_EQ(t[k], j[k]) << k;
}

TEST_F(M2TCli, BadInputsGiveClearErrors) {
  if (!dir_) GTEST_SKIP();
  const std::string out = dir_->file("x.json");
  auto r = run_cli({"describe", "--in", dir_->file("missing.npy"), "--out", out, "--model", model_, "--vqvae", vq_});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("missing.npy"), std::string::npos) << r.err;
  oad2d::npy::save(dir_->file("bad.npy"), oad2d::Array(oad2d::DType::Float32, {5, 7}));
  r = run_cli({"describe", "--in", dir_->file("bad.npy"), "--out", out, "--model", model_, "--vqvae", vq_});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  r = run_cli({"describe", "--in", data_ + "/new_joints/000000.npy", "--out", out, "--model", dir_->file("nomodel"),
               "--vqvae", vq_});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("nomodel"), std::string::npos) << r.err;
  r = run_cli({"describe", "--in", data_ + "/new_joints/000000.npy", "--out", out, "--model", model_, "--vqvae",
               vq_, "--beam", "0"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_cli({"describe", "--in", data_ + "/new_joints/000000.npy", "--out", out, "--model", vq_, "--vqvae", vq_});
  EXPECT_EQ(r.exit_code, 3) << r.err;  // a VQ-VAE folder is not an M2T model
  EXPECT_FALSE(fs::exists(out));      // no partial output
  r = run_cli({"eval-m2t", "--data", data_, "--split", "nosuchsplit", "--model", model_, "--vqvae", vq_});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  r = run_cli({"train-m2t", "--data", dir_->file("nodata"), "--vqvae", vq_, "--out", dir_->file("o")});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  r = run_cli({"train-m2t", "--data", data_, "--vqvae", vq_, "--out", dir_->file("o"), "--preset", "huge"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_cli({"train-m2t", "--data", data_, "--vqvae", vq_, "--out", dir_->file("o"), "--word-vectors",
               dir_->file("noglove.txt")});
  EXPECT_EQ(r.exit_code, 3) << r.err;
}
