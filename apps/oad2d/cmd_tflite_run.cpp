// oad2d tflite-run --model M.tflite --input IN.npy [--input IN2.npy ...] --out-dir D [--asset NAME]
//                  [--precision float32|float64]
//
// Runs a TFLite model with our own reader and LibTorch executor (vision/tflite_executor.hpp).
// Inputs: one .npy per model input, in the model's input order, with the declared shape (NHWC)
// and dtype (float32; float64 is converted). Outputs: D/<output tensor name>.npy, one per model
// output, written atomically; D is created if needed. Names are made file-safe: every character
// outside [A-Za-z0-9._-] becomes '_', a leading '.' gets a '_' prefix, an empty name becomes
// "output_<i>", and a name that collides with an earlier one gets "_<i>" appended (i = the
// output's position). stdout gets one JSON line per output: {"name","file","shape"}.
// --model may also be a packed-assets .data file (e.g. the @mediapipe/pose
// pose_solution_packed_assets.data); --asset names the model inside (default: the only .tflite).
// --precision float64 computes in double precision (slow; a reference for float32 rounding);
// the outputs are still written in their declared types.
// Exit codes: 2 bad flags, 3 invalid model or inputs (the message names the file), 1 otherwise.
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/npy.hpp"
#include "oad2d/vision/model_paths.hpp"
#include "oad2d/vision/tflite_executor.hpp"

namespace {

struct TfliteRunOptions {
  std::string model, asset, out_dir, precision = "float32";
  std::vector<std::string> inputs;
};

std::string safe_file_name(const std::string& name, std::size_t index, std::set<std::string>& taken) {
  std::string s;
  for (char ch : name) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                    ch == '.' || ch == '_' || ch == '-';
    s += ok ? ch : '_';
  }
  if (s.empty()) s = "output_" + std::to_string(index);
  if (s[0] == '.') s = "_" + s;
  if (taken.count(s)) s += "_" + std::to_string(index);
  taken.insert(s);
  return s;
}

void run_tflite(const TfliteRunOptions& o) {
  namespace vi = oad2d::vision;
  const vi::TfliteModel model = vi::load_tflite_file(o.model, o.asset);
  vi::TfliteExecutorOptions options;
  if (o.precision == "float64") options.precision = vi::TfliteExecutorOptions::Precision::Float64;
  vi::TfliteExecutor exec(model, options);
  if (o.inputs.size() != exec.inputs().size())
    throw oad2d::UsageError(std::to_string(o.inputs.size()) + " --input given; " + o.model + " takes " +
                            std::to_string(exec.inputs().size()));
  std::vector<oad2d::Array> in;
  for (std::size_t j = 0; j < o.inputs.size(); ++j) {
    in.push_back(oad2d::npy::load(o.inputs[j]));
    const auto& want = exec.inputs()[j].shape;
    if (in.back().shape() != want) {
      std::string s = "(";
      for (std::size_t d = 0; d < want.size(); ++d) s += (d ? ", " : "") + std::to_string(want[d]);
      throw oad2d::InputError(o.inputs[j], "shape " + in.back().shape_string() + ", but model input '" +
                                               exec.inputs()[j].name + "' is " + s + ")");
    }
  }
  std::vector<oad2d::Array> out;
  try {
    out = exec.run(in);
  } catch (const oad2d::InputError& e) {
    throw oad2d::InputError(o.inputs.size() == 1 ? o.inputs[0] : o.model, e.what());  // e.g. a dtype
  }
  std::filesystem::create_directories(o.out_dir);
  std::set<std::string> taken;
  for (std::size_t j = 0; j < out.size(); ++j) {
    const std::string file = (std::filesystem::path(o.out_dir) / (safe_file_name(exec.outputs()[j].name, j, taken) + ".npy")).string();
    oad2d::npy::save(file, out[j]);
    std::cout << nlohmann::json{{"name", exec.outputs()[j].name}, {"file", file}, {"shape", out[j].shape()}}.dump() << "\n";
  }
  spdlog::info("tflite-run: {} operators: {} folded at load, {} PADs fused, {} run; {} outputs in {}",
               model.operators().size(), exec.num_folded(), exec.num_fused(), exec.num_steps(), out.size(), o.out_dir);
}

void add_tflite_run(CLI::App& app) {
  auto opts = std::make_shared<TfliteRunOptions>();
  auto* cmd = app.add_subcommand("tflite-run", "Run a TFLite model on .npy inputs → <out-dir>/<output name>.npy");
  cmd->add_option("--model", opts->model, "TFLite model (.tflite), or a packed-assets .data file")->required();
  cmd->add_option("--input", opts->inputs, "Input .npy, once per model input in order (NHWC float32)")->required();
  cmd->add_option("--out-dir", opts->out_dir, "Folder for the outputs, one <tensor name>.npy each")->required();
  cmd->add_option("--asset", opts->asset, "Model inside a packed-assets .data file (default: the only .tflite)");
  cmd->add_option("--precision", opts->precision, "float32 (default) or float64 (slow reference)")
      ->check(CLI::IsMember({"float32", "float64"}));
  cmd->callback([opts] { run_tflite(*opts); });
}

}  // namespace

OAD2D_REGISTER_COMMAND(tflite_run, add_tflite_run)
