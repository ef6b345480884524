#pragma once
// Windows of features → VQ-VAE tokens → M2T sentences (the detector's describer): a thin layer
// over language::Describer, the one `oad2d describe` and the analyze pipeline use, so the
// descriptions the classifiers are trained on are the ones they judge at run time. Greedy
// decoding, all windows of a clip in one batch. Torch-free header. Errors as Describer::load
// (a missing / mismatching model file → InputError naming it).
//
//   auto d = oad2d::detect::WindowDescriber::load("models/m2t", "models/vqvae");
//   auto out = d.describe(features, {{0, 80}, {40, 120}});   // out[i].text, out[i].tokens
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/motion/humanml3d_features.hpp"

namespace oad2d::detect {

struct WindowText {
  std::string text;
  std::vector<int> tokens;  // motion codes
  std::vector<std::string> excluded_words;  // kept out by the describer's direction guard
};

class WindowDescriber {
 public:
  // InputError naming the missing / mismatching file.
  static WindowDescriber load(const std::string& m2t_dir, const std::string& vqvae_dir);
  WindowDescriber(WindowDescriber&&) noexcept;
  WindowDescriber& operator=(WindowDescriber&&) noexcept;
  ~WindowDescriber();

  // Rows [begin, end) of `features` per window; greedy decoding, all windows in one batch.
  std::vector<WindowText> describe(const motion::Features& features,
                                   const std::vector<std::pair<std::int64_t, std::int64_t>>& windows) const;
  // Many clips' windows, in order (consecutive windows of one clip decoded together;
  // `batch` = the Describer's batch size, 0 keeps its default).
  struct Request {
    const motion::Features* features;
    std::int64_t begin, end;
  };
  std::vector<WindowText> describe_many(const std::vector<Request>& requests, std::size_t batch = 64) const;
  // The same, but windows of different clips share batches too (several people judged at
  // once by the analyze back end); the Describer's batch size. Item k equals the window
  // described with its own clip's windows, to float round-off.
  std::vector<WindowText> describe_together(const std::vector<Request>& requests) const;

  nlohmann::ordered_json info() const;  // {"m2t": {"dir","bytes","crc32"}, "vqvae": {...}}

 private:
  struct Impl;
  explicit WindowDescriber(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace oad2d::detect
