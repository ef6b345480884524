// Our TFLite executor against Google's runtime: tests/data/tflite/<model>_<pattern>.npz hold
// the outputs of LiteRT.js (wasm CPU, XNNPack; tools/goldens/run.sh, docs/tflite.md) for the
// MediaPipe pose models on the synthetic inputs of tflite_test_inputs.hpp. Tolerance per
// output tensor: max |ours − golden| ≤ 1e-4 · max(1, max |golden|), i.e. 1e-4 absolute for
// outputs within ±1 and 1e-4 of the tensor's magnitude for large ones (pixel coordinates,
// logits). The heavy model (not required to match; deeper, so float32 rounding grows) gets
// 5e-4: on the "figure" input LiteRT's own presence score is 2.1e-4 away from a float64
// evaluation of the same graph while ours is 3e-7 away (docs/tflite.md; `oad2d tflite-run
// --precision float64` reproduces it). LiteAgreesWithFloat64 checks our own rounding.
// Skips when the models are not installed.
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/npy.hpp"
#include "oad2d/vision/model_paths.hpp"
#include "oad2d/vision/tflite_executor.hpp"
#include "support/test_support.hpp"
#include "vision/tflite_test_inputs.hpp"

namespace vi = oad2d::vision;

namespace {

constexpr double kTolerance = 1e-4, kHeavyTolerance = 5e-4;

std::string golden_dir() { return oad2d::test::source_dir() + "/tests/data/tflite"; }

struct Comparison {
  double max_abs = 0, scale = 1;
  bool ok(double tolerance = kTolerance) const { return max_abs <= tolerance * scale; }
};

Comparison compare(const oad2d::Array& ours, const oad2d::Array& golden) {
  Comparison c;
  EXPECT_EQ(ours.shape(), golden.shape());
  if (ours.shape() != golden.shape()) return {1e9, 1};
  const auto a = ours.to_vector<double>(), g = golden.to_vector<double>();
  double peak = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    c.max_abs = std::max(c.max_abs, std::abs(a[i] - g[i]));
    peak = std::max(peak, std::abs(g[i]));
  }
  c.scale = std::max(1.0, peak);
  return c;
}

vi::TfliteModel load(const std::string& model) {
  return model == "pose_detection"       ? vi::load_pose_detector_model()
         : model == "pose_landmark_lite" ? vi::load_pose_landmark_model(0)
         : model == "pose_landmark_full" ? vi::load_pose_landmark_model(1)
                                         : vi::load_pose_landmark_model(2);
}

// Runs `model` (key of goldens.json) on every pattern that has a golden and compares.
void check_model(const std::string& model, double tolerance = kTolerance) {
  const std::string meta_path = golden_dir() + "/goldens.json";
  const auto meta = nlohmann::json::parse(oad2d::read_file(meta_path));
  std::unique_ptr<vi::TfliteExecutor> exec;
  try {
    exec = std::make_unique<vi::TfliteExecutor>(load(model));
  } catch (const oad2d::Error& e) {
    if (std::string(e.what()).find("not found") != std::string::npos) GTEST_SKIP() << e.what();
    throw;
  }
  int checked = 0;
  for (const auto& job : meta["jobs"]) {
    const std::string key = job["key"];
    if (key.rfind(model + "_", 0) != 0) continue;
    const int side = int(exec->inputs()[0].shape[1]);
    const auto input = oad2d::test::synthetic_image(job["pattern"], side, job["range"] == "signed");
    const auto out = exec->run({input});
    const auto golden = oad2d::npz::load(golden_dir() + "/" + key + ".npz");
    for (const auto& [name, g] : golden) {
      std::size_t j = 0;
      while (j < exec->outputs().size() && exec->outputs()[j].name != name) ++j;
      ASSERT_LT(j, exec->outputs().size()) << key << ": golden " << name << " is not a model output";
      const Comparison c = compare(out[j], g);
      EXPECT_TRUE(c.ok(tolerance)) << key << " " << name << ": max abs error " << c.max_abs << " > " << tolerance << " × "
                                   << c.scale;
      std::printf("  %-28s %-10s max abs %.3g  (%.3g of max(1, |golden|) = %.4g)\n", key.c_str(), name.c_str(), c.max_abs,
                  c.max_abs / c.scale, c.scale);
      ++checked;
    }
  }
  EXPECT_GT(checked, 0) << "no goldens for " << model << " in " << meta_path;
}

}  // namespace

TEST(TfliteGolden, LandmarkLiteMatchesLiteRt) { check_model("pose_landmark_lite"); }
TEST(TfliteGolden, LandmarkFullMatchesLiteRt) { check_model("pose_landmark_full"); }
TEST(TfliteGolden, LandmarkHeavyMatchesLiteRt) { check_model("pose_landmark_heavy", kHeavyTolerance); }

// Our float32 run against our float64 run of the same graph (TfliteExecutorOptions): the
// rounding of our kernels alone, where the comparison with LiteRT mixes in LiteRT's.
TEST(TfliteGolden, LiteAgreesWithFloat64) {
  vi::TfliteModel m;
  try {
    m = load("pose_landmark_lite");
  } catch (const oad2d::Error& e) {
    GTEST_SKIP() << e.what();
  }
  vi::TfliteExecutor f32(m);
  vi::TfliteExecutor f64(m, {vi::TfliteExecutorOptions::Precision::Float64});
  const auto input = oad2d::test::synthetic_image("figure", 256, false);
  const auto a = f32.run({input}), b = f64.run({input});
  for (std::size_t j : {0, 1, 3, 4}) {  // landmarks, presence, heatmaps, world landmarks
    const Comparison c = compare(a[j], b[j]);
    EXPECT_TRUE(c.ok()) << f32.outputs()[j].name << ": " << c.max_abs << " of " << c.scale;
    std::printf("  lite f32 vs f64 %-10s max abs %.3g (%.3g of scale)\n", f32.outputs()[j].name.c_str(), c.max_abs,
                c.max_abs / c.scale);
  }
}
TEST(TfliteGolden, DetectorMatchesLiteRt) { check_model("pose_detection"); }

// TfliteExecutorOptions::outputs: dropping the segmentation output (what PoseLandmarkModel
// does) skips its decoder and leaves the other outputs as they were.
TEST(TfliteGolden, LitePrunedToPoseOutputsMatches) {
  vi::TfliteModel m;
  try {
    m = load("pose_landmark_lite");
  } catch (const oad2d::Error& e) {
    GTEST_SKIP() << e.what();
  }
  int seg = -1;
  for (std::size_t j = 0; j < m.outputs().size(); ++j)
    if (m.outputs()[j].shape == std::vector<std::int64_t>{1, 256, 256, 1}) seg = int(j);
  ASSERT_GE(seg, 0) << "no segmentation output";
  vi::TfliteExecutorOptions o;
  for (int j = 0; j < int(m.outputs().size()); ++j)
    if (j != seg) o.outputs.push_back(j);
  vi::TfliteExecutor all(m), pruned(m, o);
  EXPECT_EQ(all.num_pruned(), 0u);
  EXPECT_GT(pruned.num_pruned(), 0u);
  EXPECT_EQ(pruned.num_steps() + pruned.num_pruned(), all.num_steps());
  std::printf("  lite: %zu steps, %zu without the segmentation\n", all.num_steps(), pruned.num_steps());
  const auto input = oad2d::test::synthetic_image("rings", 256, false);
  const auto a = all.run({input}), b = pruned.run({input});
  ASSERT_EQ(b.size(), a.size());
  EXPECT_EQ(b[std::size_t(seg)].shape(), std::vector<std::int64_t>{0});
  for (int j : o.outputs) {
    const Comparison c = compare(b[std::size_t(j)], a[std::size_t(j)]);
    EXPECT_LE(c.max_abs, 1e-6 * c.scale) << all.outputs()[std::size_t(j)].name;
  }
  // The profile lists the steps that ran, in order, with their calls.
  o.profile = true;
  vi::TfliteExecutor profiled(m, o);
  profiled.run({input});
  profiled.run({input});
  const auto prof = profiled.profile();
  ASSERT_EQ(prof.size(), profiled.num_steps());
  double total = 0;
  for (const auto& p : prof) {
    EXPECT_EQ(p.calls, 2);
    EXPECT_NE(p.label.find(p.op), std::string::npos) << p.label;
    EXPECT_GE(p.seconds, 0.0);
    total += p.seconds;
  }
  EXPECT_GT(total, 0.0);
  EXPECT_TRUE(pruned.profile().empty()) << "profiling is opt-in";
  vi::TfliteExecutorOptions bad;
  bad.outputs = {int(m.outputs().size())};
  EXPECT_THROW(vi::TfliteExecutor(m, bad), oad2d::UsageError);
}

// The CLI end to end on the packed-assets file: writes D/<output name>.npy that match too.
TEST(TfliteGolden, CliRunsDetectorFromPackedAssets) {
  std::string data;
  try {
    data = vi::pose_detector_model_path();
  } catch (const oad2d::Error& e) {
    GTEST_SKIP() << e.what();
  }
  oad2d::test::TempDir dir;
  oad2d::npy::save(dir.file("in.npy"), oad2d::test::synthetic_image("rings", 224, true));
  const auto r = oad2d::test::run_cli({"tflite-run", "--model", data, "--input", dir.file("in.npy"), "--out-dir",
                                       dir.file("out")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"name\":\"Identity_1\""), std::string::npos) << r.out;
  const auto golden = oad2d::npz::load(golden_dir() + "/pose_detection_rings.npz");
  for (const auto& [name, g] : golden) {
    const Comparison c = compare(oad2d::npy::load(dir.file("out/" + name + ".npy")), g);
    EXPECT_TRUE(c.ok()) << name << ": " << c.max_abs;
  }
  // A wrong input shape names the input file and exits 3.
  oad2d::npy::save(dir.file("bad.npy"), oad2d::test::synthetic_image("rings", 256, true));
  const auto bad = oad2d::test::run_cli({"tflite-run", "--model", data, "--input", dir.file("bad.npy"), "--out-dir",
                                         dir.file("out2")});
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_NE(bad.err.find("bad.npy"), std::string::npos) << bad.err;
}
