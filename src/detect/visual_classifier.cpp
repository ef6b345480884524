// Temporal-CNN visual baseline (contract in visual_classifier.hpp).
#include "oad2d/detect/visual_classifier.hpp"

#include <torch/torch.h>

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

namespace F = torch::nn::functional;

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
  const std::int64_t need = std::min<std::int64_t>(20, (end - begin + 1) / 2);
  int best_abn = -1;
  for (std::size_t c = 0; c < count.size(); ++c)
    if (abnormal[c] && count[c] >= need && (best_abn < 0 || count[c] > count[best_abn])) best_abn = static_cast<int>(c);
  if (best_abn >= 0) return best_abn;
  return static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
}

namespace {

struct ResBlockImpl : torch::nn::Module {
  torch::nn::Conv1d conv{nullptr};
  ResBlockImpl(int width, int kernel, int dilation) {
    conv = register_module("conv", torch::nn::Conv1d(torch::nn::Conv1dOptions(width, width, kernel)
                                                          .padding(kernel / 2 * dilation)
                                                          .dilation(dilation)));
  }
  torch::Tensor forward(const torch::Tensor& x) { return x + torch::relu(conv->forward(x)); }
};
TORCH_MODULE(ResBlock);

struct NetImpl : torch::nn::Module {
  torch::Tensor mean, std, keep;
  torch::nn::Conv1d input{nullptr};
  torch::nn::ModuleList blocks;
  torch::nn::Dropout drop{nullptr};
  torch::nn::Linear head{nullptr};
  NetImpl(const VisualClassifierConfig& c, int classes) {
    mean = register_buffer("mean", torch::zeros({motion::kFeatureDim}));
    std = register_buffer("std", torch::ones({motion::kFeatureDim}));
    // 1 for the feature columns the network sees (rot_data is dropped unless use_rotations).
    keep = register_buffer("keep", torch::ones({motion::kFeatureDim}));
    if (!c.use_rotations) keep.narrow(0, motion::feature_layout::kRot, 126).zero_();
    input = register_module("input", torch::nn::Conv1d(torch::nn::Conv1dOptions(motion::kFeatureDim, c.width, c.kernel)
                                                            .padding(c.kernel / 2)));
    blocks = register_module("blocks", torch::nn::ModuleList());
    for (int i = 1; i < c.layers; ++i) blocks->push_back(ResBlock(c.width, c.kernel, 1 << i));
    drop = register_module("drop", torch::nn::Dropout(c.dropout));
    head = register_module("head", torch::nn::Linear(2 * c.width, classes));
  }
  // x: (B, L, 263) raw features, mask: (B, L) 1 for valid rows.
  torch::Tensor forward(const torch::Tensor& x_raw, const torch::Tensor& mask) {
    auto x = ((x_raw - mean) / std * keep).transpose(1, 2);  // (B, 263, L)
    const auto m = mask.unsqueeze(1);                // (B, 1, L)
    x = torch::relu(input->forward(x * m)) * m;
    for (auto& b : *blocks) x = b->as<ResBlock>()->forward(x) * m;
    const auto n = m.sum(2).clamp_min(1);
    const auto avg = x.sum(2) / n;
    const auto mx = (x + (m - 1) * 1e4).amax(2);
    return head->forward(drop->forward(torch::cat({avg, mx}, 1)));
  }
};
TORCH_MODULE(Net);

// Pads windows to the longest: (B, L, 263) and mask (B, L).
std::pair<torch::Tensor, torch::Tensor> batch_of(const std::vector<torch::Tensor>& windows) {
  std::int64_t L = 0;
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

// Resamples (L, 263) to `n` rows by linear interpolation over time; the per-row velocity
// features (root rotation / linear velocity, local joint velocities) scale by L / n so that the
// result is the same motion played faster or slower.
torch::Tensor stretch(const torch::Tensor& w, std::int64_t n) {
  if (n == w.size(0)) return w;
  auto x = w.transpose(0, 1).unsqueeze(0);  // (1, 263, L)
  x = F::interpolate(x, F::InterpolateFuncOptions().size(std::vector<std::int64_t>{n}).mode(torch::kLinear).align_corners(true));
  x = x.squeeze(0).transpose(0, 1).contiguous();
  const double k = static_cast<double>(w.size(0)) / static_cast<double>(n);
  namespace L = motion::feature_layout;
  x.narrow(1, L::kRootRotVelocity, 3).mul_(k);
  x.narrow(1, L::kLocalVelocity, 66).mul_(k);
  return x;
}

}  // namespace

struct VisualClassifier::Impl {
  VisualClassifierConfig config;
  std::vector<std::string> classes;
  double temperature = 1.0;
  Net net{nullptr};
};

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

namespace {

// Fixed evaluation windows of a clip: consecutive window_rows pieces (the whole clip if
// shorter), the label by window_class.
void eval_windows(const std::vector<LabelledClip>& clips, int window_rows, const std::vector<bool>& abnormal,
                  std::vector<torch::Tensor>& xs, std::vector<std::int64_t>& ys) {
  for (const auto& c : clips) {
    const auto t = to_tensor(c.features);
    for (std::int64_t b = 0; b < c.features.frames; b += window_rows) {
      std::int64_t e = std::min<std::int64_t>(c.features.frames, b + window_rows);
      if (e - b < window_rows / 2 && b > 0) break;  // tail pieces are covered by the previous window
      xs.push_back(t.narrow(0, b, e - b));
      ys.push_back(window_class(c.row_class, b, e, abnormal));
    }
  }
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

}  // namespace

VisualClassifier VisualClassifier::train(const std::vector<LabelledClip>& train_clips,
                                         const std::vector<LabelledClip>& val_clips,
                                         const std::vector<std::string>& classes, const std::vector<bool>& abnormal,
                                         const std::vector<float>& mean, const std::vector<float>& std,
                                         const VisualClassifierConfig& c, bool progress, nlohmann::json* log) {
  if (train_clips.empty()) throw UsageError("visual classifier: no training clips");
  if (classes.size() != abnormal.size() || classes.empty()) throw UsageError("visual classifier: bad class list");
  if (mean.size() != motion::kFeatureDim || std.size() != motion::kFeatureDim)
    throw UsageError("visual classifier: mean/std must have 263 entries");
  if (c.width < 1 || c.layers < 1 || c.kernel < 1 || c.kernel % 2 == 0 || c.epochs < 1 || c.batch < 1 ||
      c.window_rows < 4 || !(c.lr > 0))
    throw UsageError("visual classifier: bad config " + c.to_json().dump());
  nn::ensure_torch_threads();
  torch::manual_seed(c.seed);
  std::mt19937_64 rng(c.seed);

  VisualClassifier out;
  out.impl_->config = c;
  out.impl_->classes = classes;
  out.impl_->net = Net(c, static_cast<int>(classes.size()));
  auto& net = out.impl_->net;
  {
    torch::NoGradGuard ng;
    net->mean.copy_(torch::tensor(mean));
    // A feature that never varies (std 0) would divide by zero; treat it as unit scale.
    auto s = torch::tensor(std);
    net->std.copy_(torch::where(s > 1e-8, s, torch::ones_like(s)));
  }
  std::vector<torch::Tensor> clip_t;
  for (const auto& cl : train_clips) {
    if (cl.row_class.size() != static_cast<std::size_t>(cl.features.frames))
      throw UsageError("visual classifier: clip " + cl.id + " has row labels of the wrong length");
    clip_t.push_back(to_tensor(cl.features));
  }
  std::vector<torch::Tensor> val_x;
  std::vector<std::int64_t> val_y;
  eval_windows(val_clips, c.window_rows, abnormal, val_x, val_y);

  torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(c.lr).weight_decay(c.weight_decay));
  const std::size_t n = train_clips.size();
  const std::int64_t steps_per_epoch = static_cast<std::int64_t>((n + c.batch - 1) / c.batch);
  const std::int64_t total_steps = steps_per_epoch * c.epochs;
  std::int64_t step = 0;
  std::optional<ProgressBar> bar;
  if (progress) bar.emplace("train visual", total_steps, "steps");
  nlohmann::json epochs = nlohmann::json::array();
  std::uniform_real_distribution<double> u01(0, 1);
  for (int epoch = 0; epoch < c.epochs; ++epoch) {
    net->train();
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    double loss_sum = 0;
    std::int64_t correct = 0, seen = 0;
    for (std::size_t s = 0; s < n; s += static_cast<std::size_t>(c.batch)) {
      std::vector<torch::Tensor> xs;
      std::vector<std::int64_t> ys;
      for (std::size_t k = s; k < std::min(n, s + static_cast<std::size_t>(c.batch)); ++k) {
        const auto& cl = train_clips[order[k]];
        const std::int64_t T = cl.features.frames;
        // Draw the window before the stretch so that its label is the label of real rows.
        const double sc = 1.0 + c.time_stretch * (2 * u01(rng) - 1);
        const int lo = std::min(c.min_window_rows, c.window_rows);
        const double want = lo + u01(rng) * (c.window_rows - lo);
        const std::int64_t src_len = std::min<std::int64_t>(T, std::max<std::int64_t>(4, std::llround(want * sc)));
        const std::int64_t b = T > src_len ? static_cast<std::int64_t>(u01(rng) * static_cast<double>(T - src_len + 1)) : 0;
        const std::int64_t e = std::min(T, b + src_len);
        auto w = clip_t[order[k]].narrow(0, b, e - b);
        const std::int64_t out_len = std::max<std::int64_t>(4, std::llround((e - b) / sc));
        w = stretch(w, std::min<std::int64_t>(out_len, 2 * c.window_rows));
        xs.push_back(w);
        ys.push_back(window_class(cl.row_class, b, e, abnormal));
      }
      auto [x, m] = batch_of(xs);
      if (c.noise > 0) x = x + torch::randn_like(x) * (c.noise * net->std) * m.unsqueeze(2);
      if (c.pose_jitter > 0) {
        // One offset per window over ric_data and rot_data (4:193).
        auto off = torch::zeros({x.size(0), 1, motion::kFeatureDim});
        off.narrow(2, motion::feature_layout::kRic, 189).copy_(torch::randn({x.size(0), 1, 189}));
        x = x + off * (c.pose_jitter * net->std) * m.unsqueeze(2);
      }
      const auto y = torch::tensor(ys, torch::kLong);
      // Cosine learning-rate decay: a short schedule without a tuned step size.
      const double lr = c.lr * 0.5 * (1 + std::cos(M_PI * static_cast<double>(step) / total_steps));
      for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
      opt.zero_grad();
      const auto logits = net->forward(x, m);
      const auto loss = F::cross_entropy(logits, y);
      loss.backward();
      opt.step();
      loss_sum += loss.item<double>() * static_cast<double>(ys.size());
      correct += (logits.argmax(1) == y).sum().item<std::int64_t>();
      seen += static_cast<std::int64_t>(ys.size());
      ++step;
      if (bar) bar->set(step);
    }
    nlohmann::json e = {{"epoch", epoch + 1}, {"train_loss", loss_sum / seen},
                        {"train_accuracy", static_cast<double>(correct) / seen}};
    if (!val_x.empty() && (epoch + 1 == c.epochs || (epoch + 1) % 5 == 0)) {
      net->eval();
      const auto lg = logits_of(net, val_x);
      const auto y = torch::tensor(val_y, torch::kLong);
      e["val_loss"] = F::cross_entropy(lg, y).item<double>();
      e["val_accuracy"] = (lg.argmax(1) == y).to(torch::kDouble).mean().item<double>();
      spdlog::info("visual classifier epoch {}: train loss {:.3f}, val accuracy {:.3f}", epoch + 1,
                   e["train_loss"].get<double>(), e["val_accuracy"].get<double>());
    }
    epochs.push_back(e);
  }
  if (bar) bar->finish();
  net->eval();
  if (!val_x.empty()) {
    // Temperature scaling on the validation windows (golden section over ln T in [−3, 3]).
    const auto lg = logits_of(net, val_x);
    const auto y = torch::tensor(val_y, torch::kLong);
    auto nll = [&](double t) { return F::cross_entropy(lg / t, y).item<double>(); };
    double lo = -3, hi = 3;
    const double g = (std::sqrt(5.0) - 1) / 2;
    for (int it = 0; it < 60; ++it) {
      const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
      if (nll(std::exp(a)) < nll(std::exp(b)))
        hi = b;
      else
        lo = a;
    }
    out.impl_->temperature = std::exp((lo + hi) / 2);
  }
  if (log) *log = epochs;
  return out;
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
