// Temporal-CNN visual baseline (contract in visual_classifier.hpp).
#include "oad2d/detect/visual_classifier.hpp"

#include <torch/torch.h>

#include "oad2d/detect/visual_classifier_net_torch.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <random>

#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"
#include "oad2d/core/progress.hpp"
#include "oad2d/nn/checkpoint.hpp"
#include "oad2d/nn/runtime.hpp"

namespace oad2d::detect {


nlohmann::json VisualClassifierConfig::to_json() const {
  return {{"width", width},   {"layers", layers},     {"kernel", kernel},
          {"dropout", dropout}, {"epochs", epochs},   {"batch", batch},
          {"lr", lr},         {"weight_decay", weight_decay}, {"noise", noise},
          {"time_stretch", time_stretch}, {"window_rows", window_rows}, {"seed", seed},
          {"pose_jitter", pose_jitter}, {"use_rotations", use_rotations}, {"min_window_rows", min_window_rows}};
}

VisualClassifierConfig VisualClassifierConfig::from_json(const nlohmann::json& j) {
  VisualClassifierConfig c;
  c.width = j.value("width", c.width);
  c.layers = j.value("layers", c.layers);
  c.kernel = j.value("kernel", c.kernel);
  c.dropout = j.value("dropout", c.dropout);
  c.epochs = j.value("epochs", c.epochs);
  c.batch = j.value("batch", c.batch);
  c.lr = j.value("lr", c.lr);
  c.weight_decay = j.value("weight_decay", c.weight_decay);
  c.noise = j.value("noise", c.noise);
  c.time_stretch = j.value("time_stretch", c.time_stretch);
  c.window_rows = j.value("window_rows", c.window_rows);
  c.seed = j.value("seed", c.seed);
  c.pose_jitter = j.value("pose_jitter", c.pose_jitter);
  c.use_rotations = j.value("use_rotations", c.use_rotations);
  c.min_window_rows = j.value("min_window_rows", c.min_window_rows);
  return c;
}

int window_class(const std::vector<int>& row_class, std::int64_t begin, std::int64_t end,
                 const std::vector<bool>& abnormal) {
  if (end <= begin) throw UsageError("window_class: empty window");
  std::vector<std::int64_t> count(abnormal.size(), 0);
  for (std::int64_t r = begin; r < end; ++r) ++count.at(static_cast<std::size_t>(row_class.at(r)));
  // An abnormal class labels the window when it covers 1 s of it (or half of a shorter window).
  const std::int64_t need = std::min<std::int64_t>(std::llround(motion::kMotionFps), (end - begin + 1) / 2);
  int best_abn = -1;
  for (std::size_t c = 0; c < count.size(); ++c)
    if (abnormal[c] && count[c] >= need && (best_abn < 0 || count[c] > count[best_abn])) best_abn = static_cast<int>(c);
  if (best_abn >= 0) return best_abn;
  return static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
}

namespace visual_net {

// Pads windows to the longest: (B, L, 263) and mask (B, L).
std::pair<torch::Tensor, torch::Tensor> batch_of(const std::vector<torch::Tensor>& windows, std::int64_t min_length) {
  std::int64_t L = min_length;
  for (const auto& w : windows) L = std::max(L, w.size(0));
  auto x = torch::zeros({static_cast<std::int64_t>(windows.size()), L, motion::kFeatureDim});
  auto m = torch::zeros({static_cast<std::int64_t>(windows.size()), L});
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const auto n = windows[i].size(0);
    x[static_cast<std::int64_t>(i)].narrow(0, 0, n).copy_(windows[i]);
    m[static_cast<std::int64_t>(i)].narrow(0, 0, n).fill_(1);
  }
  return {x, m};
}

torch::Tensor to_tensor(const motion::Features& f) {
  if (f.frames < 1 || f.data.size() != static_cast<std::size_t>(f.frames * motion::kFeatureDim))
    throw InputError("visual classifier: features must be (T>=1, 263)");
  return torch::from_blob(const_cast<float*>(f.data.data()), {f.frames, motion::kFeatureDim}, torch::kFloat32)
      .clone();
}

torch::Tensor logits_of(Net& net, const std::vector<torch::Tensor>& xs) {
  torch::NoGradGuard ng;
  std::vector<torch::Tensor> out;
  for (std::size_t i = 0; i < xs.size(); i += 64) {
    std::vector<torch::Tensor> part(xs.begin() + static_cast<std::ptrdiff_t>(i),
                                    xs.begin() + static_cast<std::ptrdiff_t>(std::min(xs.size(), i + 64)));
    auto [x, m] = batch_of(part);
    out.push_back(net->forward(x, m));
  }
  return torch::cat(out, 0);
}

}  // namespace visual_net

using namespace visual_net;

VisualClassifier::VisualClassifier() : impl_(std::make_unique<Impl>()) {}
VisualClassifier::~VisualClassifier() = default;
VisualClassifier::VisualClassifier(VisualClassifier&&) noexcept = default;
VisualClassifier& VisualClassifier::operator=(VisualClassifier&&) noexcept = default;

const std::vector<std::string>& VisualClassifier::classes() const { return impl_->classes; }
const VisualClassifierConfig& VisualClassifier::config() const { return impl_->config; }
double VisualClassifier::temperature() const { return impl_->temperature; }
std::int64_t VisualClassifier::parameter_count() const {
  std::int64_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}

std::vector<std::vector<double>> VisualClassifier::predict_proba(const std::vector<motion::Features>& windows) const {
  if (!impl_->net) throw Error("visual classifier: not trained");
  nn::ensure_torch_threads();
  std::vector<torch::Tensor> xs;
  for (const auto& w : windows) xs.push_back(to_tensor(w));
  std::vector<std::vector<double>> out;
  if (xs.empty()) return out;
  impl_->net->eval();
  const auto p = torch::softmax(logits_of(impl_->net, xs) / impl_->temperature, 1).to(torch::kDouble).contiguous();
  for (std::int64_t i = 0; i < p.size(0); ++i) {
    const double* d = p[i].data_ptr<double>();
    out.emplace_back(d, d + p.size(1));
  }
  return out;
}

void VisualClassifier::save(const std::string& path, const nlohmann::json& extra) const {
  nlohmann::json info = extra;
  info["format"] = "oad2d-visual-classifier";
  info["version"] = 1;
  info["config"] = impl_->config.to_json();
  info["classes"] = impl_->classes;
  info["temperature"] = impl_->temperature;
  nn::save_module_file(path, *impl_->net, info);
}

VisualClassifier VisualClassifier::load(const std::string& path) {
  // Read the info first to rebuild the network with the right shape.
  VisualClassifier out;
  nn::ensure_torch_threads();
  torch::serialize::InputArchive ar;
  try {
    ar.load_from(path);
  } catch (const c10::Error&) {
    throw InputError(path, "not a LibTorch archive (visual classifier model file)");
  }
  torch::IValue v;
  if (!ar.try_read("oad2d_info", v) || !v.isString()) throw InputError(path, "no oad2d_info entry");
  nlohmann::json info;
  try {
    info = nlohmann::json::parse(v.toStringRef());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("bad oad2d_info: ") + e.what());
  }
  if (info.value("format", "") != "oad2d-visual-classifier" || info.value("version", 0) != 1)
    throw InputError(path, "not an oad2d visual classifier (format/version)");
  out.impl_->config = VisualClassifierConfig::from_json(info.at("config"));
  out.impl_->classes = info.at("classes").get<std::vector<std::string>>();
  out.impl_->temperature = info.at("temperature").get<double>();
  out.impl_->net = Net(out.impl_->config, static_cast<int>(out.impl_->classes.size()));
  nn::load_module_file(path, *out.impl_->net);
  out.impl_->net->eval();
  return out;
}

}  // namespace oad2d::detect
