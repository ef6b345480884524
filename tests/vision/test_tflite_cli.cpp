// `oad2d tflite-run` on hand-built models: output files named after the output tensors made
// file-safe, atomic .npy outputs with the right values, and the exit codes for bad flags (2),
// bad models or inputs (3) and unsupported operators (1).
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/npy.hpp"
#include "oad2d/vision/tflite_model.hpp"
#include "support/test_support.hpp"
#include "vision/tflite_builder.hpp"

namespace vi = oad2d::vision;
using oad2d::test::run_cli;
using oad2d::test::TempDir;
using oad2d::test::TfliteBuilder;

namespace {

// Five RELU outputs whose names need sanitising (one of them twice over).
std::string named_outputs_model() {
  TfliteBuilder b;
  const int x = b.tensor("x", {1, 3});
  std::vector<std::int32_t> outs;
  for (const char* name : {"out/prob:0", ".hidden", "", "a/b", "a_b"}) {
    const int y = b.tensor(name, {1, 3});
    b.op(vi::tflite_op::RELU, {x}, {y});
    outs.push_back(y);
  }
  return b.finish({x}, outs);
}

}  // namespace

TEST(TfliteRunCli, WritesOneSanitisedFilePerOutput) {
  TempDir dir;
  oad2d::write_file_atomic(dir.file("m.tflite"), named_outputs_model());
  oad2d::npy::save(dir.file("x.npy"), oad2d::Array::from<float>({1, 3}, {-1.0f, 0.5f, 2.0f}));
  const auto r = run_cli({"tflite-run", "--model", dir.file("m.tflite"), "--input", dir.file("x.npy"), "--out-dir",
                          dir.file("out")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* file : {"out_prob_0", "_.hidden", "output_2", "a_b", "a_b_4"}) {
    const auto a = oad2d::npy::load(dir.file(std::string("out/") + file + ".npy"));
    EXPECT_EQ(a.to_vector<float>(), (std::vector<float>{0.0f, 0.5f, 2.0f})) << file;
  }
  EXPECT_NE(r.out.find("\"name\":\"out/prob:0\""), std::string::npos) << r.out;
}

TEST(TfliteRunCli, ExitCodes) {
  TempDir dir;
  oad2d::npy::save(dir.file("x.npy"), oad2d::Array::from<float>({1, 3}, {1, 2, 3}));
  const std::string model = named_outputs_model();
  oad2d::write_file_atomic(dir.file("m.tflite"), model);
  oad2d::write_file_atomic(dir.file("cut.tflite"), model.substr(0, model.size() / 2));
  auto run = [&](const std::string& m, const std::vector<std::string>& inputs) {
    std::vector<std::string> args{"tflite-run", "--model", m, "--out-dir", dir.file("o")};
    for (const auto& i : inputs) args.insert(args.end(), {"--input", i});
    return run_cli(args);
  };
  const auto cut = run(dir.file("cut.tflite"), {dir.file("x.npy")});
  EXPECT_EQ(cut.exit_code, 3);
  EXPECT_NE(cut.err.find("cut.tflite"), std::string::npos) << cut.err;
  EXPECT_EQ(run(dir.file("missing.tflite"), {dir.file("x.npy")}).exit_code, 3);
  EXPECT_EQ(run(dir.file("m.tflite"), {dir.file("x.npy"), dir.file("x.npy")}).exit_code, 2);
  oad2d::npy::save(dir.file("wrong.npy"), oad2d::Array::from<float>({3}, {1, 2, 3}));
  const auto wrong = run(dir.file("m.tflite"), {dir.file("wrong.npy")});
  EXPECT_EQ(wrong.exit_code, 3);
  EXPECT_NE(wrong.err.find("wrong.npy"), std::string::npos) << wrong.err;
  // An operator we do not run: exit 1, named.
  TfliteBuilder b;
  const int x = b.tensor("x", {1, 3}), y = b.tensor("y", {1, 3});
  b.op(25 /* SOFTMAX */, {x}, {y});
  oad2d::write_file_atomic(dir.file("softmax.tflite"), b.finish({x}, {y}));
  const auto unsupported = run(dir.file("softmax.tflite"), {dir.file("x.npy")});
  EXPECT_EQ(unsupported.exit_code, 1);
  EXPECT_NE(unsupported.err.find("SOFTMAX"), std::string::npos) << unsupported.err;
  EXPECT_EQ(run_cli({"tflite-run", "--help"}).exit_code, 0);
}
