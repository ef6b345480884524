// Training of the trajectory CVAE (`oad2d train-trajectory`). Data: trajectory_data.hpp; loop and
// checkpoints: train_loop.hpp, nn/checkpoint.hpp.
//
// Per batch: `batch` windows of `window` frames drawn per epoch (every clip with ≥ window frames
// gives max(1, T / window) windows at random starts, shuffled; shorter clips are skipped).
// Loss = w_translation·MSE(dx, dz) + w_height·MSE(height) + w_orientation·MSE(6D) +
//        w_heading·MSE(cos, sin Δheading)      (all on normalised targets)
//      + w_global·mean ‖P̂_t − P_t‖ (metres; the window's steps rotated by the true headings and
//        summed from the window's first frame: what drifts when integrated)
//      + kl_weight·KL(q(z | y, c) ‖ p(z | c)).
// Learning rate: `lr`, × 0.3 after 70 % of the steps. Gradient norm clipped at 1.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"
#include "oad2d/core/progress.hpp"
#include "oad2d/nn/checkpoint.hpp"
#include "oad2d/nn/data_parallel_torch.hpp"
#include "oad2d/train/distributed_training.hpp"
#include "oad2d/train/train_loop.hpp"
#include "oad2d/train/trajectory_data.hpp"
#include "oad2d/train/trajectory_train.hpp"
#include "oad2d/trajectory/trajectory.hpp"
#include "oad2d/trajectory/trajectory_net_torch.hpp"

namespace fs = std::filesystem;

namespace oad2d::trajectory {

namespace {

std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  // Rejection sampling: unbiased and the same on every standard library.
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t v;
  do v = rng(); while (v >= limit);
  return v % n;
}

nlohmann::json train_config_json(const TrajectoryTrainOptions& o) {
  return {{"model", o.model.to_json()}, {"epochs", o.epochs}, {"batch", o.batch}, {"window", o.window},
          {"lr", o.lr}, {"kl_weight", o.kl_weight}, {"w_translation", o.w_translation},
          {"w_height", o.w_height}, {"w_orientation", o.w_orientation}, {"w_heading", o.w_heading},
          {"w_global", o.w_global}, {"pose_noise_m", o.pose_noise_m}, {"seed", o.seed},
          {"max_clips", o.max_clips}, {"data", fs::absolute(o.data_dir).lexically_normal().string()}};
}

struct Stats {
  std::vector<float> mean, std;
};

Stats column_stats(const std::vector<const std::vector<float>*>& rows, int dim, float floor) {
  std::vector<double> s(dim, 0.0), s2(dim, 0.0);
  double n = 0;
  for (const auto* r : rows) {
    const std::size_t T = r->size() / dim;
    for (std::size_t t = 0; t < T; ++t)
      for (int k = 0; k < dim; ++k) {
        const double v = (*r)[t * dim + k];
        s[k] += v;
        s2[k] += v * v;
      }
    n += static_cast<double>(T);
  }
  Stats st;
  st.mean.resize(dim);
  st.std.resize(dim);
  for (int k = 0; k < dim; ++k) {
    const double m = n > 0 ? s[k] / n : 0.0;
    const double var = n > 0 ? std::max(0.0, s2[k] / n - m * m) : 1.0;
    st.mean[k] = static_cast<float>(m);
    st.std[k] = std::max(floor, static_cast<float>(std::sqrt(var)));
  }
  return st;
}

torch::Tensor to_tensor(const std::vector<float>& v) {
  return torch::from_blob(const_cast<float*>(v.data()), {static_cast<std::int64_t>(v.size())}, torch::kFloat32).clone();
}

}  // namespace

struct TrajectoryTrainer {
  static TrajectoryModel wrap(detail::TrajectoryNet net, nlohmann::json meta) {
    auto impl = std::make_unique<TrajectoryModel::Impl>();
    impl->net = std::move(net);
    impl->meta = std::move(meta);
    return TrajectoryModel(std::move(impl));
  }
};

TrajectoryTrainResult train_trajectory(const TrajectoryTrainOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  if (o.data_dir.empty() || o.out_dir.empty()) throw UsageError("train-trajectory: --data and --out are required");
  if (o.epochs < 1 || o.batch < 1 || o.window < 4 || !(o.lr > 0))
    throw UsageError("train-trajectory: epochs ≥ 1, batch ≥ 1, window ≥ 4 and lr > 0 are required");
  if (!fs::is_directory(o.data_dir)) throw InputError(o.data_dir, "no such data folder");
  const TrajectoryConfig cfg = TrajectoryConfig::from_json(o.model.to_json());
  const nlohmann::json config = train_config_json(o);
  const std::string ckpt = (fs::path(o.out_dir) / "checkpoint.pt").string();
  const std::string log_path = (fs::path(o.out_dir) / "train_log.json").string();

  // ---- data ----
  const auto classes = read_clip_classes(o.data_dir);
  auto load_split = [&](const std::string& split, std::int64_t max_clips) {
    std::vector<TrajectoryClip> clips;
    std::vector<std::string> ids = read_split_ids(o.data_dir, split);
    if (max_clips > 0 && static_cast<std::int64_t>(ids.size()) > max_clips) ids.resize(max_clips);
    ProgressBar bar("load " + split, static_cast<std::int64_t>(ids.size()), "clips");
    for (const auto& id : ids) {
      const auto it = classes.find(id);
      clips.push_back(load_trajectory_clip(o.data_dir, id, it == classes.end() ? "" : it->second));
      bar.advance();
    }
    bar.finish();
    return clips;
  };
  std::vector<TrajectoryClip> train = load_split("train", o.max_clips);
  std::vector<std::int64_t> train_frames;
  std::int64_t usable = 0, total_frames = 0;
  for (const auto& c : train) {
    train_frames.push_back(c.global.frames());
    total_frames += c.global.frames();
    if (c.global.frames() >= o.window) ++usable;
  }
  if (usable == 0)
    throw InputError(o.data_dir, "no training clip has at least " + std::to_string(o.window) + " frames");

  // The output folder only once the data is known to be good (no partial outputs on bad input).
  fs::create_directories(o.out_dir);

  const train::TrainingRanks ranks = train::join_training(
      "train-trajectory", {{"config", config}, {"train_clips", train.size()}, {"train_frames", total_frames}}, o.batch);
  const bool writer = ranks.writes_files();

  // ---- network ----
  torch::manual_seed(o.seed);
  detail::TrajectoryNet net(cfg);
  {
    std::vector<const std::vector<float>*> f, y;
    for (const auto& c : train) {
      f.push_back(&c.features);
      y.push_back(&c.targets);
    }
    const Stats fs_ = column_stats(f, kInputDims, 1e-4f), ys = column_stats(y, kEgoDims, 1e-3f);
    torch::NoGradGuard ng;
    net->in_mean.copy_(to_tensor(fs_.mean));
    net->in_std.copy_(to_tensor(fs_.std));
    net->out_mean.copy_(to_tensor(ys.mean));
    net->out_std.copy_(to_tensor(ys.std));
  }
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.lr));
  nn::CheckpointParts parts{{{"net", net.get()}}, {{"opt", &opt}}};
  nn::TrainingState st;
  TrajectoryTrainResult result;
  if (o.resume && nn::checkpoint_exists(ckpt)) {
    if (nn::peek_checkpoint(ckpt).config != config)
      throw UsageError(ckpt + ": the checkpoint was made with another configuration; remove it or rerun with the same flags");
    st = nn::load_checkpoint(ckpt, parts);
    result.resumed = true;
    if (st.finished) result.already_done = true;
  } else {
    st.rng.seed(o.seed);
    st.config = config;
  }
  ranks.check_same_start(st, ckpt);
  if (ranks.distributed()) nn::broadcast_module(*ranks.group, *net);

  const std::int64_t W = o.window, B = o.batch;
  std::int64_t planned_batches = 0;
  {
    std::int64_t n = 0;
    for (auto T : train_frames)
      if (T >= W) n += std::max<std::int64_t>(1, T / W);
    planned_batches = (n + B - 1) / B;
  }
  const std::int64_t total_steps = planned_batches * o.epochs;

  // Noise on the input joints, in normalised units: positions σ, frame differences σ√2.
  torch::Tensor noise_scale;
  {
    torch::NoGradGuard ng;
    noise_scale = torch::cat({torch::full({63}, o.pose_noise_m), torch::full({63}, o.pose_noise_m * std::sqrt(2.0))}) /
                  net->in_std;
  }

  nn::TrainLoopHooks hooks;
  hooks.begin_epoch = [&](nn::TrainingState& s) {
    std::vector<std::pair<std::int64_t, std::int64_t>> items;
    for (std::size_t c = 0; c < train_frames.size(); ++c) {
      const std::int64_t T = train_frames[c];
      if (T < W) continue;
      for (std::int64_t k = 0; k < std::max<std::int64_t>(1, T / W); ++k)
        items.emplace_back(static_cast<std::int64_t>(c), static_cast<std::int64_t>(uniform_below(s.rng, T - W + 1)));
    }
    for (std::size_t i = items.size(); i > 1; --i) std::swap(items[i - 1], items[uniform_below(s.rng, i)]);
    s.data_order.clear();
    for (const auto& [c, st0] : items) {
      s.data_order.push_back(c);
      s.data_order.push_back(st0);
    }
    return static_cast<std::int64_t>((items.size() + B - 1) / B);
  };
  // The CVAE's losses on one (shard of a) batch, back-propagated; returns their values.
  const auto losses_backward = [&](const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& h,
                                   const torch::Tensor& eps) {
    const auto yn = (y - net->out_mean) / net->out_std;
    const detail::CvaeOutput out = net->forward(x, yn, eps);
    const auto mse = [&](int from, int n) {
      return (out.y.narrow(2, from, n) - yn.narrow(2, from, n)).pow(2).mean();
    };
    const auto l_trans = mse(0, 2), l_height = mse(2, 1), l_orient = mse(3, 6), l_head = mse(9, 2);
    // Integrated positions relative to the window's first frame.
    const auto step_pred = out.y.narrow(2, 0, 2) * net->out_std.narrow(0, 0, 2) + net->out_mean.narrow(0, 0, 2);
    const auto step_true = y.narrow(2, 0, 2);
    const auto c = torch::cos(h), sn = torch::sin(h);
    auto integrate = [&](const torch::Tensor& d) {
      const auto dx = d.select(2, 0), dz = d.select(2, 1);
      auto wx = (c * dx + sn * dz).narrow(1, 1, W - 1);
      auto wz = (-sn * dx + c * dz).narrow(1, 1, W - 1);
      return torch::stack({wx.cumsum(1), wz.cumsum(1)}, 2);
    };
    const auto l_global = ((integrate(step_pred) - integrate(step_true)).pow(2).sum(2) + 1e-8).sqrt().mean();
    const auto kl = detail::kl_divergence(out.q, out.p);
    const auto loss = o.w_translation * l_trans + o.w_height * l_height + o.w_orientation * l_orient +
                      o.w_heading * l_head + o.w_global * l_global + o.kl_weight * kl;
    loss.backward();
    return nn::Metrics{{"loss", loss.item<double>()},       {"translation", l_trans.item<double>()},
                       {"height", l_height.item<double>()}, {"orientation", l_orient.item<double>()},
                       {"heading", l_head.item<double>()},  {"global_m", l_global.item<double>()},
                       {"kl", kl.item<double>()}};
  };
  hooks.train_step = [&](nn::TrainingState& s, std::int64_t b) {
    net->train();
    const std::int64_t n_items = static_cast<std::int64_t>(s.data_order.size() / 2);
    const std::int64_t g0 = b * B, g1 = std::min(n_items, g0 + B);
    // This rank's part of the global batch [g0, g1); the random draws are made for the whole
    // batch on every rank (one generator state everywhere) and each keeps its rows.
    const nn::Shard mine = ranks.shard(g0, g1);
    const std::int64_t i0 = mine.begin, nb = mine.size();
    const auto my_rows = [&](const torch::Tensor& whole) { return whole.narrow(0, i0 - g0, nb); };
    std::vector<float> xs(nb * W * kInputDims), ys(nb * W * kEgoDims), hs(nb * W);
    for (std::int64_t i = 0; i < nb; ++i) {
      const auto& c = train[s.data_order[2 * (i0 + i)]];
      const std::int64_t s0 = s.data_order[2 * (i0 + i) + 1];
      std::copy_n(c.features.data() + s0 * kInputDims, W * kInputDims, xs.data() + i * W * kInputDims);
      std::copy_n(c.targets.data() + s0 * kEgoDims, W * kEgoDims, ys.data() + i * W * kEgoDims);
      for (std::int64_t t = 0; t < W; ++t) hs[i * W + t] = static_cast<float>(c.heading[s0 + t] - c.heading[s0]);
    }
    auto x = torch::from_blob(xs.data(), {nb, W, kInputDims}, torch::kFloat32).clone();
    auto y = torch::from_blob(ys.data(), {nb, W, kEgoDims}, torch::kFloat32).clone();
    auto h = torch::from_blob(hs.data(), {nb, W}, torch::kFloat32).clone();
    x = (x - net->in_mean) / net->in_std;
    if (o.pose_noise_m > 0) x = x + my_rows(torch::randn({g1 - g0, W, kInputDims})) * noise_scale;
    const auto eps = my_rows(torch::randn({g1 - g0, cfg.latent}));
    const double lr = s.step >= static_cast<std::int64_t>(0.7 * total_steps) ? o.lr * 0.3 : o.lr;
    for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
    opt.zero_grad();
    // An epoch's last batch may hold fewer windows than there are ranks: an empty shard adds nothing.
    nn::Metrics m;
    if (nb > 0) m = losses_backward(x, y, h, eps);
    const double weight = train::TrainingRanks::weight(nb, g1 - g0);
    if (ranks.distributed()) {
      nn::allreduce_gradients(*ranks.group, net->parameters(), weight);
      if (nb == 0)
        for (const char* k : {"loss", "translation", "height", "orientation", "heading", "global_m", "kl"}) m[k] = 0;
      m = nn::reduce_metrics(*ranks.group, m, weight);
    }
    torch::nn::utils::clip_grad_norm_(net->parameters(), 1.0);
    opt.step();
    m["lr"] = lr;
    return m;
  };
  TrajectoryModel model = TrajectoryTrainer::wrap(net, {{"format", "oad2d-trajectory"}, {"version", 1},
                                                        {"model", cfg.to_json()}, {"seed", o.seed}});
  hooks.end_epoch = [&](nn::TrainingState&, std::int64_t) {
    if (!writer) return nlohmann::json::object();  // rank 0 evaluates; the others wait at the next step
    net->eval();
    TrajectoryEvalOptions eo;
    eo.split = "val";
    eo.progress = false;
    nlohmann::json v = evaluate_trajectory(model, o.data_dir, eo);
    net->train();
    return nlohmann::json{{"val", v}};
  };
  if (writer) hooks.save = [&](const nn::TrainingState& s) { nn::save_checkpoint(ckpt, parts, s); };
  nn::TrainLoopOptions lo;
  lo.epochs = o.epochs;
  lo.label = "train-trajectory";
  lo.checkpoint_every_seconds = o.checkpoint_every_seconds;
  if (writer) lo.log_path = log_path;
  lo.progress = o.progress && writer;
  if (!st.finished) nn::run_train_loop(lo, hooks, st);
  if (!writer) {  // rank 0 evaluates and writes the model folder
    result.meta = {{"rank", ranks.rank}};
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    return result;
  }

  // ---- final model ----
  net->eval();
  TrajectoryEvalOptions eo;
  eo.progress = o.progress;
  nlohmann::json metrics;
  metrics["test"] = evaluate_trajectory(model, o.data_dir, eo);
  metrics["test_pose_noise_2cm"] = [&] {
    TrajectoryEvalOptions n = eo;
    n.pose_noise_m = 0.02;
    return evaluate_trajectory(model, o.data_dir, n);
  }();
  if (!st.log.empty()) metrics["val"] = st.log.back().value("val", nlohmann::json::object());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  nlohmann::json meta = {
      {"train", config},
      {"seed", o.seed},
      {"data", {{"dir", fs::absolute(o.data_dir).lexically_normal().string()},
                {"train_clips", train.size()}, {"train_clips_used", usable}, {"train_frames", total_frames}}},
      {"metrics", metrics},
      {"training", {{"epochs", st.epoch}, {"steps", st.step}, {"last_run_seconds", seconds},
                    {"distributed", ranks.distributed() ? ranks.describe(std::vector<std::uint64_t>(
                                                              static_cast<std::size_t>(ranks.world), o.seed))
                                                        : nlohmann::json()},
                    {"final_train", st.log.empty() ? nlohmann::json() : st.log.back().value("train", nlohmann::json())}}},
      {"command_line", o.command_line}};
  {
    std::ifstream f((fs::path(o.data_dir) / "meta.json").string());
    if (f) {
      try {
        const auto dm = nlohmann::json::parse(f);
        meta["data"]["generator"] = dm.value("generator", "");
        meta["data"]["seed"] = dm.value("seed", nlohmann::json());
        meta["data"]["clips"] = dm.value("clips", nlohmann::json());
      } catch (const nlohmann::json::exception&) {
        // Not our corpus' meta.json (e.g. real HumanML3D has none): nothing to record.
      }
    }
  }
  model.save(o.out_dir, meta);
  if (!o.keep_checkpoint) fs::remove(ckpt);
  result.meta = model.meta();
  result.seconds = seconds;
  return result;
}

}  // namespace oad2d::trajectory
