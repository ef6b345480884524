// The CLI on several ranks, started by scripts/launch.sh (or by hand, where a test kills one):
// each data-parallel trainer on 2 ranks writes the weights one process writes with the same
// global batch; a killed rank stops the other with a message, leaves a good checkpoint, and
// the run resumes on another world size to the same weights; eval-videos on 2 ranks writes
// the table of 1, also when a rank dies mid-clip; the launcher stops the ranks when one fails.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "oad2d/nn/checkpoint.hpp"
#include "support/loopback.hpp"
#include "support/test_support.hpp"

namespace oad2d::test {
namespace {

namespace fs = std::filesystem;
using Tensors = std::map<std::string, torch::Tensor>;

// Every tensor of a model.pt (nested module archives flattened to a.b.c names).
void collect(torch::serialize::InputArchive& a, const std::string& prefix, Tensors& out) {
  for (const auto& k : a.keys()) {
    torch::Tensor t;
    if (a.try_read(k, t)) {
      out[prefix + k] = t;
      continue;
    }
    torch::serialize::InputArchive sub;
    if (a.try_read(k, sub)) collect(sub, prefix + k + ".", out);
  }
}

Tensors tensors_of(const std::string& path) {
  torch::serialize::InputArchive a;
  a.load_from(path);
  Tensors out;
  collect(a, "", out);
  return out;
}

struct Difference {
  double max = INFINITY, mean = INFINITY;  // of |a − b| over every element of every tensor
};

// +inf when the names or shapes differ.
Difference difference(const Tensors& a, const Tensors& b) {
  Difference d;
  if (a.size() != b.size() || a.empty()) return d;
  double worst = 0, sum = 0;
  std::int64_t n = 0;
  for (const auto& [k, t] : a) {
    const auto it = b.find(k);
    if (it == b.end() || !t.sizes().equals(it->second.sizes())) return d;
    if (t.numel() == 0) continue;
    const auto diff = (t.to(torch::kDouble) - it->second.to(torch::kDouble)).abs();
    worst = std::max(worst, diff.max().item<double>());
    sum += diff.sum().item<double>();
    n += t.numel();
  }
  return {worst, sum / static_cast<double>(n)};
}

std::ostream& operator<<(std::ostream& os, const Difference& d) {
  return os << "max " << d.max << ", mean " << d.mean;
}

std::string launcher() { return source_dir() + "/scripts/launch.sh"; }

// `oad2d -q ARGS` on `n` ranks through the launcher, one thread each, on a free port.
CommandResult launch(int n, const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
  std::vector<std::string> argv = {"env", "OAD2D_THREADS=1", "MASTER_PORT=" + std::to_string(free_port())};
  argv.insert(argv.end(), env.begin(), env.end());
  argv.insert(argv.end(), {launcher(), std::to_string(n), cli_path(), "-q"});
  argv.insert(argv.end(), args.begin(), args.end());
  return run_command(argv);
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& more) {
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(read_text(path)); }

// Float sums run in another order on 2 ranks (per-rank partial sums, then the allreduce), so
// the gradients differ in their last bits. Adam divides a gradient by its own running size:
// where a gradient is float noise around zero, that noise becomes a whole step (≈ lr), more so
// with the M2T's eps of 1e-9. So the largest difference is bounded by a few steps' lr
// (≤ 3e-3 for these runs' lr ≤ 3e-3), while the typical one stays at float noise (mean ≤ 1e-5).
constexpr double kMaxWeightDifference = 3e-3;
constexpr double kMeanWeightDifference = 1e-5;

void expect_same_weights(const std::string& a, const std::string& b) {
  const Difference d = difference(tensors_of(a), tensors_of(b));
  EXPECT_LT(d.max, kMaxWeightDifference) << a << " vs " << b << ": " << d;
  EXPECT_LT(d.mean, kMeanWeightDifference) << a << " vs " << b << ": " << d;
  std::cout << a << " vs " << b << ": " << d << "\n";
}

class DistributedCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    auto r = make_tiny_corpus_and_vqvae(dir_->file("motion"), dir_->file("vq"), 40, 4);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_cli({"-q", "synth-motion", "--out", dir_->file("traj"), "--clips", "48", "--seed", "11", "--classes",
                 "walk,falling_down,sit_down,turn_around,jog,staggering", "--threads", "1"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string file(const std::string& name) { return dir_->file(name); }

  // `args` once in one process and once on 2 ranks; the two model files must hold the same weights.
  static void expect_two_ranks_equal_one(const std::vector<std::string>& args, const std::string& one_out,
                                         const std::string& two_out, const std::string& model_file,
                                         const std::string& out_flag = "--out") {
    const auto one = run_cli(with({"-q", "--threads", "1"}, with(args, {out_flag, one_out})));
    ASSERT_EQ(one.exit_code, 0) << one.err;
    const auto two = launch(2, with(args, {out_flag, two_out}));
    ASSERT_EQ(two.exit_code, 0) << two.err;
    EXPECT_NO_THROW(nlohmann::json::parse(two.out)) << "rank 0's stdout is the command's JSON: " << two.out;
    expect_same_weights(one_out + "/" + model_file, two_out + "/" + model_file);
  }

  static TempDir* dir_;
};
TempDir* DistributedCli::dir_ = nullptr;

std::vector<std::string> m2t_args(const std::string& data, const std::string& vq, const std::string& epochs) {
  return {"train-m2t", "--data", data, "--vqvae", vq, "--preset", "cpu", "--d-model", "32", "--heads", "2",
          "--encoder-layers", "1", "--decoder-layers", "1", "--ffn", "64", "--epochs", epochs, "--batch", "8",
          "--seed", "7", "--dropout", "0", "--token-drop", "0.2", "--checkpoint-steps", "2"};
}

TEST_F(DistributedCli, VqVaeOnTwoRanksLearnsWhatOneProcessLearns) {
  // EMA codebook with dead-code resets, and the discriminator from the second epoch on.
  const std::vector<std::string> args = {"train-vqvae", "--data", file("motion"), "--preset", "cpu", "--epochs", "2",
                                         "--width", "16", "--code-dim", "16", "--codebook", "32", "--depth", "1",
                                         "--batch", "8", "--warmup", "1", "--gan-start-epoch", "1"};
  expect_two_ranks_equal_one(args, file("vq1"), file("vq2"), "model.pt");
  const auto meta = read_json(file("vq2") + "/meta.json");
  EXPECT_EQ(meta["distributed"]["world_size"], 2);
  EXPECT_EQ(meta["distributed"]["rank_seeds"].size(), 2u);
  const auto l1 = read_json(file("vq1") + "/train_log.json"), l2 = read_json(file("vq2") + "/train_log.json");
  ASSERT_EQ(l1.size(), l2.size());
  for (std::size_t e = 0; e < l1.size(); ++e)
    EXPECT_NEAR(l1[e]["train"]["loss"].get<double>(), l2[e]["train"]["loss"].get<double>(), 1e-5);
}

TEST_F(DistributedCli, M2TOnTwoRanksLearnsWhatOneProcessLearns) {
  expect_two_ranks_equal_one(m2t_args(file("motion"), file("vq"), "2"), file("m2t1"), file("m2t2"), "model.pt");
}

TEST_F(DistributedCli, TrajectoryOnTwoRanksLearnsWhatOneProcessLearns) {
  // With its input noise and the CVAE's sampling: both drawn once for the global batch.
  expect_two_ranks_equal_one({"train-trajectory", "--data", file("traj"), "--epochs", "2", "--batch", "8",
                              "--window", "32", "--hidden", "24", "--latent", "4"},
                             file("traj1"), file("traj2"), "model.pt");
}

TEST_F(DistributedCli, VisualDetectorOnTwoRanksLearnsWhatOneProcessLearns) {
  auto r = run_cli(with({"-q", "--threads", "1"}, with(m2t_args(file("motion"), file("vq"), "1"), {"--out", file("m2t")})));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Noise and posture jitter on, dropout off (each rank draws its own dropout masks).
  const std::vector<std::string> args = {"train-detector", "--data", file("motion"), "--m2t", file("m2t"),
                                         "--vqvae", file("vq"), "--epochs", "2", "--width", "8", "--seed", "3",
                                         "--visual-dropout", "0"};
  expect_two_ranks_equal_one(args, file("vis1"), file("vis2"), "visual_model.pt", "--visual-out");
}

TEST_F(DistributedCli, AKilledRankStopsTheOtherAndTheRunResumesOnOneRank) {
  const std::string out = file("m2t-killed");
  const int port = free_port();
  const auto rank = [&](int r, const std::vector<std::string>& extra) {
    std::vector<std::string> argv = {"env", "WORLD_SIZE=2", "RANK=" + std::to_string(r), "MASTER_ADDR=127.0.0.1",
                                     "MASTER_PORT=" + std::to_string(port), cli_path(), "-q", "--threads", "1"};
    argv = with(with(argv, m2t_args(file("motion"), file("vq"), "4")), with({"--out", out, "--keep-checkpoint"}, extra));
    return argv;
  };
  ChildProcess r0(rank(0, {}), file("rank0.log"));
  ChildProcess r1(rank(1, {"--debug-kill-after-step", "7"}), file("rank1.log"));  // SIGKILL after step 7
  const auto t0 = std::chrono::steady_clock::now();
  const int rc1 = r1.wait();
  const int rc0 = r0.wait();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc1, 128 + SIGKILL);
  EXPECT_EQ(rc0, 1) << read_text(file("rank0.log"));
  const std::string log0 = read_text(file("rank0.log"));
  EXPECT_NE(log0.find("distributed rank 0 of 2"), std::string::npos) << log0;
  EXPECT_NE(log0.find("another rank has probably stopped"), std::string::npos) << log0;
  EXPECT_LT(seconds, 60.0);
  // Rank 0's checkpoint (every 2 steps: step 6) is whole; no model was written.
  const auto st = oad2d::nn::peek_checkpoint(out + "/checkpoint.pt");
  EXPECT_EQ(st.step, 6);
  EXPECT_FALSE(fs::exists(out + "/model.pt"));

  // One process resumes it, and ends where an uninterrupted one-process run ends.
  const auto resumed = run_cli(with({"-q", "--threads", "1"}, with(m2t_args(file("motion"), file("vq"), "4"),
                                                                    {"--out", out, "--resume"})));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_TRUE(nlohmann::json::parse(resumed.out)["resumed"].get<bool>());
  const auto whole = run_cli(with({"-q", "--threads", "1"}, with(m2t_args(file("motion"), file("vq"), "4"),
                                                                  {"--out", file("m2t-whole")})));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  expect_same_weights(out + "/model.pt", file("m2t-whole") + "/model.pt");
}

// ---- eval-videos ---------------------------------------------------------------------------------

// Four real clips (the first 20, 30, 40, 50 frames of Debian's vtest.avi) and a manifest of
// them plus a row whose file is missing; "" when vtest.avi is not installed.
std::string make_clip_manifest(const TempDir& dir) {
  std::string vtest = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  if (!fs::exists(vtest)) {
    if (!fs::exists(vtest + ".gz")) return "";
    if (run_command({"sh", "-c", "gzip -dc " + vtest + ".gz > " + dir.file("vtest.avi")}).exit_code != 0) return "";
    vtest = dir.file("vtest.avi");
  }
  std::string tsv = "id\tpath\tlabel\tevent_start_s\tevent_end_s\tsplit\n";
  for (const char* n : {"20", "30", "40", "50"}) {
    const auto r = run_command({"ffmpeg", "-loglevel", "error", "-y", "-i", vtest, "-frames:v", n, "-c:v", "mjpeg",
                                "-q:v", "3", dir.file(std::string("c") + n + ".avi")});
    if (r.exit_code != 0) return "";
    // c30 a fall (labelled so, whatever vtest shows), c40 unlabelled footage, the others normal.
    const std::string cells = std::string(n) == "30" ? "fall\t1\t2" : std::string(n) == "40" ? "\t\t" : "normal\t\t";
    tsv += std::string("c") + n + "\tc" + n + ".avi\t" + cells + "\ttest\n";
  }
  tsv += "gone\tgone.avi\tnormal\t\t\ttest\n";
  write_text(dir.file("m.tsv"), tsv);
  return dir.file("m.tsv");
}

// The table's content: every clip's row and every group's scores, without wall times.
nlohmann::json table_of(const std::string& results) {
  auto j = read_json(results);
  for (auto& c : j["clips"]) {
    c.erase("seconds");
    c.erase("resumed");
  }
  return {{"clips", j["clips"]}, {"groups", j["groups"]}, {"paper_tables", j["paper_tables"]}, {"problems", j["problems"]}};
}

TEST(DistributedEvalVideos, TwoRanksWriteTheTableOfOneAlsoWhenARankDiesMidClip) {
  TempDir dir;
  const std::string manifest = make_clip_manifest(dir);
  if (manifest.empty()) GTEST_SKIP() << "vtest.avi (Debian's opencv-doc) or ffmpeg not present";
  const auto one = run_cli({"-q", "--threads", "1", "eval-videos", "--manifest", manifest, "--out", dir.file("one")});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = launch(2, {"eval-videos", "--manifest", manifest, "--out", dir.file("two")});
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_NE(two.out.find("4 clips ("), std::string::npos) << two.out;
  EXPECT_NE(two.err.find("[rank 1] rank 1: "), std::string::npos) << two.err;
  const auto table = table_of(dir.file("one/results.json"));
  ASSERT_EQ(table["clips"].size(), 4u);
  EXPECT_EQ(table_of(dir.file("two/results.json")), table);
  EXPECT_NE(read_text(dir.file("two/results.md")).find("## Unlabelled clips\n"), std::string::npos);

  // Rank 1 is killed while it analyses a clip: rank 0 sees its heartbeat stop and analyses it.
  const int port = free_port();
  const auto rank = [&](int r) {
    return std::vector<std::string>{"env", "WORLD_SIZE=2", "RANK=" + std::to_string(r), "MASTER_ADDR=127.0.0.1",
                                    "MASTER_PORT=" + std::to_string(port), "OAD2D_DIST_LOST_AFTER=2", cli_path(),
                                    "--threads", "1", "eval-videos", "--manifest", manifest, "--out", dir.file("killed")};
  };
  ChildProcess r0(rank(0), dir.file("rank0.log"));
  ChildProcess r1(rank(1), dir.file("rank1.log"));
  const std::string mark = ".partial." + std::to_string(r1.pid()) + "@";
  const bool started = wait_for([&] {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir.file("killed/clips"), ec))
      if (e.path().filename().string().find(mark) != std::string::npos) return true;
    return false;
  }, 60);
  ASSERT_TRUE(started) << read_text(dir.file("rank1.log"));
  r1.signal(SIGKILL);
  EXPECT_TRUE(r0.wait_exit(120));
  EXPECT_EQ(r0.exit_code(), 0) << read_text(dir.file("rank0.log"));
  EXPECT_NE(read_text(dir.file("rank0.log")).find("stopped; rank 0 analyses it"), std::string::npos)
      << read_text(dir.file("rank0.log"));
  EXPECT_EQ(table_of(dir.file("killed/results.json")), table);
}

TEST_F(DistributedCli, AKilledVisualDetectorRankStopsTheOtherAndTheRunResumesOnOneRank) {
  auto r = run_cli(with({"-q", "--threads", "1"}, with(m2t_args(file("motion"), file("vq"), "1"), {"--out", file("m2t-v")})));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> args = {"train-detector", "--data", file("motion"), "--m2t", file("m2t-v"),
                                         "--vqvae", file("vq"), "--epochs", "3", "--width", "8", "--seed", "3",
                                         "--visual-dropout", "0"};
  const auto whole = run_cli(with({"-q", "--threads", "1"}, with(args, {"--visual-out", file("vis-whole")})));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const auto log = read_json(file("vis-whole") + "/meta.json")["train_log"];
  ASSERT_EQ(log.size(), 3u);
  const int per_epoch = log[0]["step"].get<int>();
  EXPECT_FALSE(fs::exists(file("vis-whole") + "/checkpoint.pt")) << "removed once the model is written";

  // Rank 1 dies one step into the second epoch; rank 0 holds the first epoch's checkpoint.
  const std::string out = file("vis-killed");
  const int port = free_port();
  const auto rank = [&](int k, const std::vector<std::string>& extra) {
    std::vector<std::string> argv = {"env", "WORLD_SIZE=2", "RANK=" + std::to_string(k), "MASTER_ADDR=127.0.0.1",
                                     "MASTER_PORT=" + std::to_string(port), cli_path(), "-q", "--threads", "1"};
    return with(with(argv, args), with({"--visual-out", out}, extra));
  };
  ChildProcess r0(rank(0, {}), file("vrank0.log"));
  ChildProcess r1(rank(1, {"--debug-kill-after-step", std::to_string(per_epoch + 1)}), file("vrank1.log"));
  EXPECT_EQ(r1.wait(), 128 + SIGKILL);
  EXPECT_EQ(r0.wait(), 1) << read_text(file("vrank0.log"));
  EXPECT_NE(read_text(file("vrank0.log")).find("another rank has probably stopped"), std::string::npos);
  const auto st = oad2d::nn::peek_checkpoint(out + "/checkpoint.pt");
  EXPECT_EQ(st.epoch, 1);
  EXPECT_EQ(st.step, per_epoch);
  EXPECT_FALSE(fs::exists(out + "/visual_model.pt"));

  const auto resumed = run_cli(with({"-q", "--threads", "1"}, with(args, {"--visual-out", out, "--resume"})));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  expect_same_weights(out + "/visual_model.pt", file("vis-whole") + "/visual_model.pt");
}

TEST(Launcher, AFailingRankStopsTheOthersAndGivesItsStatus) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_command({launcher(), "2", "bash", "-c", "if [ \"$RANK\" = 1 ]; then exit 7; fi; sleep 60"});
  EXPECT_EQ(r.exit_code, 7) << r.err;
  EXPECT_NE(r.err.find("a rank exited with status 7"), std::string::npos) << r.err;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
}

TEST(Launcher, GivesEachRankTorchrunsEnvironment) {
  const auto r = run_command({"env", "MASTER_PORT=29999", launcher(), "3", "bash", "-c",
                              "echo \"$RANK/$LOCAL_RANK/$WORLD_SIZE/$MASTER_ADDR:$MASTER_PORT/$OAD2D_THREADS\""});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("0/0/3/127.0.0.1:29999/"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("[rank 1] 1/1/3/127.0.0.1:29999/"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[rank 2] 2/2/3/127.0.0.1:29999/"), std::string::npos) << r.err;
}

TEST(Launcher, NumbersTheRanksOfEachHost) {
  const auto r = run_command({"env", "NNODES=2", "NODE_RANK=1", "MASTER_ADDR=127.0.0.1", "MASTER_PORT=29998", launcher(),
                              "2", "bash", "-c", "echo \"$RANK/$LOCAL_RANK/$WORLD_SIZE\""});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("[rank 2] 2/0/4"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[rank 3] 3/1/4"), std::string::npos) << r.err;
  EXPECT_EQ(run_command({"env", "NNODES=2", "NODE_RANK=0", launcher(), "2", "true"}).exit_code, 2);
}

}  // namespace
}  // namespace oad2d::test
