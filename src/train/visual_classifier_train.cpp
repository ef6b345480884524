// VisualClassifier::train (detect/visual_classifier.hpp): the offline half of the visual
// baseline, in the train layer so that the runtime detector does not carry it.
#include "oad2d/detect/visual_classifier.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <csignal>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <random>

#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"
#include "oad2d/core/progress.hpp"
#include "oad2d/detect/visual_classifier_net_torch.hpp"
#include "oad2d/nn/checkpoint.hpp"
#include "oad2d/nn/data_parallel_torch.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/train/train_loop.hpp"
#include "oad2d/train/distributed_training.hpp"

namespace oad2d::detect {

namespace {

using namespace visual_net;
namespace F = torch::nn::functional;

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

}  // namespace

VisualClassifier VisualClassifier::train(const std::vector<LabelledClip>& train_clips,
                                         const std::vector<LabelledClip>& val_clips,
                                         const std::vector<std::string>& classes, const std::vector<bool>& abnormal,
                                         const std::vector<float>& mean, const std::vector<float>& std,
                                         const VisualClassifierConfig& c, bool progress, nlohmann::json* log,
                                         const VisualTrainCheckpoint& checkpoint) {
  if (train_clips.empty()) throw UsageError("visual classifier: no training clips");
  if (classes.size() != abnormal.size() || classes.empty()) throw UsageError("visual classifier: bad class list");
  if (mean.size() != motion::kFeatureDim || std.size() != motion::kFeatureDim)
    throw UsageError("visual classifier: mean/std must have 263 entries");
  if (c.width < 1 || c.layers < 1 || c.kernel < 1 || c.kernel % 2 == 0 || c.epochs < 1 || c.batch < 1 ||
      c.window_rows < 4 || !(c.lr > 0))
    throw UsageError("visual classifier: bad config " + c.to_json().dump());
  nn::ensure_torch_threads();
  torch::manual_seed(c.seed);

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

  const train::TrainingRanks ranks = train::join_training(
      "train-detector", {{"config", c.to_json()}, {"classes", classes}, {"train_clips", train_clips.size()}}, c.batch);
  if (ranks.distributed()) nn::broadcast_module(*ranks.group, *net);
  torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(c.lr).weight_decay(c.weight_decay));
  const std::size_t n = train_clips.size();
  const std::int64_t steps_per_epoch = static_cast<std::int64_t>((n + c.batch - 1) / c.batch);
  const std::int64_t total_steps = steps_per_epoch * c.epochs;

  // The run's state, resumable from checkpoint.path (nn/checkpoint.hpp) when one is given.
  nn::CheckpointParts parts{{{"net", net.get()}}, {{"opt", &opt}}};
  const nlohmann::json run_key = {{"config", c.to_json()}, {"classes", classes},
                                  {"train_clips", n},      {"val_clips", val_clips.size()}};
  nn::TrainingState st;
  if (checkpoint.resume && !checkpoint.path.empty() && nn::checkpoint_exists(checkpoint.path)) {
    if (nn::peek_checkpoint(checkpoint.path).config != run_key)
      throw UsageError(checkpoint.path + ": the checkpoint was made with another configuration or other data; "
                                         "remove it or rerun with the same flags");
    st = nn::load_checkpoint(checkpoint.path, parts);
    spdlog::info("visual classifier: resuming from {} (epoch {}, step {})", checkpoint.path, st.epoch + 1, st.step);
  } else {
    st.rng.seed(c.seed);
    st.config = run_key;
  }
  ranks.check_same_start(st, checkpoint.path);
  // With dropout each rank draws its own masks; without, every rank keeps the one generator
  // state so that the noise of the global batch is drawn once and shared out exactly.
  if (ranks.distributed() && c.dropout > 0 && ranks.rank > 0)
    torch::manual_seed(c.seed + 1000003ULL * static_cast<std::uint64_t>(ranks.rank) + static_cast<std::uint64_t>(st.step));

  std::uniform_real_distribution<double> u01(0, 1);
  nn::TrainLoopHooks hooks;
  hooks.begin_epoch = [&](nn::TrainingState& s) {
    s.data_order.resize(n);
    std::iota(s.data_order.begin(), s.data_order.end(), 0);
    std::shuffle(s.data_order.begin(), s.data_order.end(), s.rng);
    return steps_per_epoch;
  };
  hooks.train_step = [&](nn::TrainingState& s, std::int64_t batch) {
    net->train();
    const std::size_t first = static_cast<std::size_t>(batch * c.batch);
    std::vector<torch::Tensor> xs;
    std::vector<std::int64_t> ys;
    // Every rank draws the whole global batch's windows (one std::mt19937_64 everywhere) and
    // cuts out and stretches only its shard's.
    const std::size_t batch_end = std::min(n, first + static_cast<std::size_t>(c.batch));
    const std::int64_t global_n = static_cast<std::int64_t>(batch_end - first);
    const nn::Shard mine = ranks.shard(0, global_n);
    std::int64_t global_len = 0;
    for (std::size_t k = first; k < batch_end; ++k) {
      const std::size_t clip_index = static_cast<std::size_t>(s.data_order[k]);
      const auto& cl = train_clips[clip_index];
      const std::int64_t T = cl.features.frames;
      // Draw the window before the stretch so that its label is the label of real rows.
      const double sc = 1.0 + c.time_stretch * (2 * u01(s.rng) - 1);
      const int lo = std::min(c.min_window_rows, c.window_rows);
      const double want = lo + u01(s.rng) * (c.window_rows - lo);
      const std::int64_t src_len = std::min<std::int64_t>(T, std::max<std::int64_t>(4, std::llround(want * sc)));
      const std::int64_t b = T > src_len ? static_cast<std::int64_t>(u01(s.rng) * static_cast<double>(T - src_len + 1)) : 0;
      const std::int64_t e = std::min(T, b + src_len);
      const std::int64_t out_len = std::min<std::int64_t>(std::max<std::int64_t>(4, std::llround((e - b) / sc)), 2 * c.window_rows);
      global_len = std::max(global_len, out_len);
      const auto item = static_cast<std::int64_t>(k - first);
      if (item < mine.begin || item >= mine.end) continue;
      xs.push_back(stretch(clip_t[clip_index].narrow(0, b, e - b), out_len));
      ys.push_back(window_class(cl.row_class, b, e, abnormal));
    }
    // The shard is padded as the whole batch would be; the noise is drawn for the whole
    // batch and each rank takes its rows.
    const auto my_rows = [&](const torch::Tensor& whole) { return whole.narrow(0, mine.begin, mine.size()); };
    auto [x, m] = batch_of(xs, global_len);
    if (c.noise > 0)
      x = x + my_rows(torch::randn({global_n, global_len, motion::kFeatureDim})) * (c.noise * net->std) * m.unsqueeze(2);
    if (c.pose_jitter > 0) {
      // One offset per window over ric_data and rot_data (4:193).
      auto off = torch::zeros({x.size(0), 1, motion::kFeatureDim});
      off.narrow(2, motion::feature_layout::kRic, 189).copy_(my_rows(torch::randn({global_n, 1, 189})));
      x = x + off * (c.pose_jitter * net->std) * m.unsqueeze(2);
    }
    const auto y = torch::tensor(ys, torch::kLong);
    // Cosine learning-rate decay: a short schedule without a tuned step size.
    const double lr = c.lr * 0.5 * (1 + std::cos(M_PI * static_cast<double>(s.step) / total_steps));
    for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
    opt.zero_grad();
    std::vector<double> sums = {0, 0, 0};
    if (mine.size() > 0) {  // an epoch's last batch may hold fewer items than there are ranks
      const auto logits = net->forward(x, m);
      const auto loss = F::cross_entropy(logits, y);
      loss.backward();
      sums = {loss.item<double>() * static_cast<double>(ys.size()),
              static_cast<double>((logits.argmax(1) == y).sum().item<std::int64_t>()),
              static_cast<double>(ys.size())};
    }
    if (ranks.distributed()) {
      nn::allreduce_gradients(*ranks.group, net->parameters(), train::TrainingRanks::weight(mine.size(), global_n));
      ranks.group->allreduce_sum(sums, "summing the step's loss");
    }
    opt.step();
    if (checkpoint.kill_after_step >= 0 && s.step + 1 == checkpoint.kill_after_step) std::raise(SIGKILL);
    return nn::Metrics{{"loss_sum", sums[0]}, {"correct", sums[1]}, {"windows", sums[2]}};
  };
  hooks.end_epoch = [&](nn::TrainingState& s, std::int64_t epoch) {
    const double seen = std::max(1.0, s.epoch_sums["windows"]);
    nlohmann::json e = {{"train_loss", s.epoch_sums["loss_sum"] / seen}, {"train_accuracy", s.epoch_sums["correct"] / seen}};
    if (ranks.writes_files() && !val_x.empty() && (epoch + 1 == c.epochs || (epoch + 1) % 5 == 0)) {
      net->eval();
      const auto lg = logits_of(net, val_x);
      const auto y = torch::tensor(val_y, torch::kLong);
      e["val_loss"] = F::cross_entropy(lg, y).item<double>();
      e["val_accuracy"] = (lg.argmax(1) == y).to(torch::kDouble).mean().item<double>();
      spdlog::info("visual classifier epoch {}: train loss {:.3f}, val accuracy {:.3f}", epoch + 1,
                   e["train_loss"].get<double>(), e["val_accuracy"].get<double>());
    }
    return e;
  };
  if (!checkpoint.path.empty() && ranks.writes_files())
    hooks.save = [&](const nn::TrainingState& s) { nn::save_checkpoint(checkpoint.path, parts, s); };
  nn::TrainLoopOptions lo;
  lo.epochs = c.epochs;
  lo.label = "train visual";
  lo.checkpoint_every_seconds = checkpoint.every_seconds;
  lo.progress = progress && ranks.writes_files();
  nn::run_train_loop(lo, hooks, st);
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
  if (log) *log = st.log;
  return out;
}

}  // namespace oad2d::detect
