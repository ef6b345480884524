// VQ-VAE training: data, loss (paper Eq. 7 + T2M-GPT's ric term + optional GAN), LR schedule,
// resumable loop (contract: vqvae_train.hpp; checkpoints: nn/checkpoint.hpp).
#include <chrono>
#include <cmath>
#include <filesystem>

#include <spdlog/spdlog.h>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/progress.hpp"
#include "oad2d/datasets/humanml3d_dataset.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/nn/checkpoint.hpp"
#include "oad2d/nn/data_parallel_torch.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/tokens/vqvae.hpp"
#include "oad2d/tokens/vqvae_net_torch.hpp"
#include "oad2d/train/distributed_training.hpp"
#include "oad2d/train/train_loop.hpp"
#include "oad2d/train/vqvae_data.hpp"
#include "oad2d/train/vqvae_train.hpp"

namespace oad2d::tokens {
namespace fs = std::filesystem;
using detail::VqVaeNet;
using detail::recon_loss;
using detail::ric_part;
using detail::scheduled_lr;

namespace {

// ---- optimisers and LR ---------------------------------------------------------------------------

std::unique_ptr<torch::optim::Optimizer> make_optimizer(const VqTrainConfig& t,
                                                        std::vector<torch::Tensor> params, double lr) {
  if (t.optimizer == "adam")
    return std::make_unique<torch::optim::Adam>(
        params, torch::optim::AdamOptions(lr).betas({t.beta1, t.beta2}).weight_decay(t.weight_decay));
  return std::make_unique<torch::optim::AdamW>(
      params, torch::optim::AdamWOptions(lr).betas({t.beta1, t.beta2}).weight_decay(t.weight_decay));
}

void set_lr(torch::optim::Optimizer& opt, double lr) {
  for (auto& g : opt.param_groups()) g.options().set_lr(lr);
}

// ---- batches ---------------------------------------------------------------------------------------

// Items [first, last) of the flat plan as a (B, window, D) tensor.
torch::Tensor make_batch(const ClipSet& clips, const std::vector<std::int64_t>& plan, std::int64_t first,
                         std::int64_t last, std::int64_t window, std::int64_t dim) {
  auto x = torch::empty({last - first, window, dim}, torch::kFloat32);
  float* dst = x.data_ptr<float>();
  for (std::int64_t i = first; i < last; ++i) {
    const auto& src = clips.data[static_cast<std::size_t>(plan[2 * i])];
    const std::int64_t start = plan[2 * i + 1];
    std::copy(src.begin() + start * dim, src.begin() + (start + window) * dim, dst + (i - first) * window * dim);
  }
  return x;
}

// ---- evaluation ------------------------------------------------------------------------------------

// Whole clips, one at a time (padded per vqvae.hpp's length policy), in eval mode.
nlohmann::json evaluate(VqVaeNet& net, const ClipSet& clips, const Normalizer& norm, std::int64_t max_clips) {
  torch::NoGradGuard no_grad;
  const bool was_training = net->is_training();
  net->eval();
  const auto dim = net->cfg.input_dim;
  MpjpeSums mpjpe;
  std::vector<std::vector<std::int32_t>> seqs;
  double l1_sum = 0;
  std::int64_t l1_count = 0;
  std::size_t n = clips.ids.size();
  if (max_clips > 0) n = std::min<std::size_t>(n, static_cast<std::size_t>(max_clips));
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t t = clips.frames[i];
    const auto x = detail::clip_tensor(clips.data[i], t, dim);
    const auto idx = net->encode(x);
    const auto y = net->decode(idx).narrow(1, 0, t).contiguous();
    l1_sum += (y - x).abs().sum().item<double>();
    l1_count += t * dim;
    const float* p = y.data_ptr<float>();
    mpjpe.add(norm.invert(clips.data[i], t), norm.invert(std::vector<float>(p, p + t * dim), t));
    const auto r = idx[0].to(torch::kInt32).contiguous();
    seqs.emplace_back(r.data_ptr<std::int32_t>(), r.data_ptr<std::int32_t>() + r.numel());
  }
  if (was_training) net->train();
  const CodebookStats cs = codebook_stats(seqs, net->cfg.codebook_size);
  return {{"clips", n},
          {"recon_l1", l1_count ? l1_sum / l1_count : 0.0},
          {"mpjpe_mm", mpjpe.global_mean()},
          {"mpjpe_root_relative_mm", mpjpe.root_relative_mean()},
          {"codebook_usage", cs.usage},
          {"codes_used", cs.used},
          {"perplexity", cs.perplexity},
          {"tokens", cs.tokens}};
}

// ---- the trainer -------------------------------------------------------------------------------

struct Trainer {
  const VqTrainOptions& o;
  const VqVaeConfig& mc;
  const VqTrainConfig& tc;
  Normalizer norm;
  ClipSet train, eval, test;
  VqVaeNet net{nullptr};
  detail::Discriminator disc{nullptr};
  std::unique_ptr<torch::optim::Optimizer> opt, disc_opt;
  nn::CheckpointParts parts;
  std::string ckpt_path;
  train::TrainingRanks ranks;  // one process unless started under torchrun's environment

  explicit Trainer(const VqTrainOptions& opts) : o(opts), mc(opts.model), tc(opts.train) {}

  bool gan_enabled() const { return tc.gan_start_epoch >= 0; }

  void load_data() {
    const datasets::HumanML3DDataset ds(o.data_dir);
    norm.mean = ds.mean();
    norm.std = ds.std();
    norm.validate(mc.input_dim, o.data_dir + "/Mean.npy, Std.npy");
    train = load_clip_set(ds, tc.train_split, norm, tc.max_clips, o.progress);
    const auto has_split = [&](const std::string& s) {
      return !s.empty() && fs::exists(fs::path(o.data_dir) / (s + ".txt"));
    };
    if (has_split(tc.eval_split)) eval = load_clip_set(ds, tc.eval_split, norm, tc.eval_clips, false);
    if (has_split("test")) test = load_clip_set(ds, "test", norm, 0, false);
    std::int64_t usable = 0;
    for (auto f : train.frames) usable += f >= tc.window ? 1 : 0;
    if (usable == 0)
      throw InputError(o.data_dir, "no clip of split '" + tc.train_split + "' has at least " +
                                       std::to_string(tc.window) + " frames (the training window)");
    spdlog::info("train-vqvae: {} train clips ({} frames, {} ≥ window), {} eval clips ({}), {} test clips",
                 train.ids.size(), train.total_frames(), usable, eval.ids.size(), tc.eval_split, test.ids.size());
  }

  // Everything that must match for a checkpoint to be resumed.
  nlohmann::json run_config() const {
    return {{"model", to_json(mc)},
            {"train", to_json(tc)},
            {"data", {{"train_clips", train.ids.size()}, {"train_frames", train.total_frames()}}}};
  }

  void build() {
    torch::manual_seed(tc.seed);
    net = VqVaeNet(mc);
    {
      torch::NoGradGuard g;
      net->norm_mean.copy_(torch::tensor(norm.mean));
      net->norm_std.copy_(torch::tensor(norm.std));
    }
    opt = make_optimizer(tc, net->parameters(), tc.lr);
    if (ranks.distributed()) {
      // Same seed, same weights; the broadcast only guards against a rank built differently.
      nn::broadcast_module(*ranks.group, *net);
      net->quantizer->ranks = tokens::detail::QuantizerRanks{};
      net->quantizer->ranks->sum = [this](torch::Tensor& t) { nn::allreduce_sum(*ranks.group, t); };
    }
    parts.modules = {{"vqvae", net.get()}};
    parts.optimizers = {{"vqvae", opt.get()}};
    if (gan_enabled()) {
      disc = detail::Discriminator(mc.input_dim, tc.disc_width);
      if (ranks.distributed()) nn::broadcast_module(*ranks.group, *disc);
      disc_opt = std::make_unique<torch::optim::Adam>(
          disc->parameters(), torch::optim::AdamOptions(tc.disc_lr).betas({0.5, 0.9}));
      parts.modules.emplace_back("disc", disc.get());
      parts.optimizers.emplace_back("disc", disc_opt.get());
    }
    net->train();
  }

  std::int64_t begin_epoch(nn::TrainingState& s) {
    s.data_order = plan_windows(train.frames, tc.window, s.rng);
    const std::int64_t items = static_cast<std::int64_t>(s.data_order.size() / 2);
    return std::max<std::int64_t>(1, items / tc.batch);  // drop_last, but never an empty epoch
  }

  nn::Metrics train_step(nn::TrainingState& s, std::int64_t b) {
    const std::int64_t items = static_cast<std::int64_t>(s.data_order.size() / 2);
    const std::int64_t first = b * tc.batch, last = std::min(items, first + tc.batch);
    // Every rank takes its part of the global batch; each item weighs the same in every loss.
    const nn::Shard mine = ranks.shard(first, last);
    const double weight = train::TrainingRanks::weight(mine.size(), last - first);
    const auto x = make_batch(train, s.data_order, mine.begin, mine.end, tc.window, mc.input_dim);
    if (net->quantizer->ranks) {  // the quantiser's rows of this shard: items × tokens per window
      const std::int64_t tokens = tc.window / mc.frames_per_token();
      net->quantizer->ranks->first_row = (mine.begin - first) * tokens;
      net->quantizer->ranks->global_rows = (last - first) * tokens;
    }
    const double lr = scheduled_lr(tc, s.step, s.epoch);
    set_lr(*opt, lr);

    const auto out = net->forward(x);
    const auto l_rec = recon_loss(tc.recon_loss, out.recon, x);
    const auto l_ric = recon_loss(tc.recon_loss, ric_part(out.recon), ric_part(x));
    const auto l_root = recon_loss(tc.recon_loss, detail::root_part(out.recon), detail::root_part(x));
    auto loss = l_rec + tc.ric_weight * l_ric + tc.root_weight * l_root +
                tc.commitment_beta * out.q.commit_loss + tc.codebook_weight * out.q.codebook_loss;
    const bool gan_on = gan_enabled() && s.epoch >= tc.gan_start_epoch;
    torch::Tensor l_adv;
    if (gan_on) {
      l_adv = detail::generator_adv_loss(tc.gan_loss, disc->forward(out.recon.permute({0, 2, 1})));
      loss = loss + tc.gan_weight * l_adv;
    }
    opt->zero_grad();
    loss.backward();
    if (ranks.distributed()) nn::allreduce_gradients(*ranks.group, net->parameters(), weight);
    double grad_norm = 0;
    if (tc.grad_clip > 0) grad_norm = torch::nn::utils::clip_grad_norm_(net->parameters(), tc.grad_clip);
    opt->step();

    nn::Metrics m = {{"loss", loss.item<double>()},
                     {"recon", l_rec.item<double>()},
                     {"ric", l_ric.item<double>()},
                     {"root", l_root.item<double>()},
                     {"commit", out.q.commit_loss.item<double>()},
                     {"perplexity", out.q.perplexity},
                     {"lr", lr}};
    if (mc.quantizer == "plain") m["codebook"] = out.q.codebook_loss.item<double>();
    if (tc.grad_clip > 0) m["grad_norm"] = grad_norm;
    if (gan_on) {
      disc_opt->zero_grad();  // also clears what the generator loss left in D
      const auto d_real = disc->forward(x.permute({0, 2, 1}));
      const auto d_fake = disc->forward(out.recon.detach().permute({0, 2, 1}));
      const auto l_d = detail::discriminator_loss(tc.gan_loss, d_real, d_fake);
      l_d.backward();
      if (ranks.distributed()) nn::allreduce_gradients(*ranks.group, disc->parameters(), weight);
      disc_opt->step();
      m["g_adv"] = l_adv.item<double>();
      m["d_loss"] = l_d.item<double>();
    }
    if (ranks.distributed()) {
      const double lr_now = m["lr"];
      m = nn::reduce_metrics(*ranks.group, m, weight);
      m["lr"] = lr_now;
    }
    return m;
  }

  nlohmann::json end_epoch(nn::TrainingState& s, std::int64_t e) {
    nlohmann::json rec = {{"lr", scheduled_lr(tc, s.step, e)}};
    if (!ranks.writes_files()) return rec;  // rank 0 evaluates; the others wait at the next step
    if (!eval.ids.empty()) rec["eval"] = evaluate(net, eval, norm, 0);
    if (rec.contains("eval"))
      spdlog::info("train-vqvae: epoch {}/{}: loss {:.4f}, {} MPJPE {:.1f} mm, usage {:.0f}%, perplexity {:.1f}",
                   e + 1, tc.epochs, s.epoch_sums["loss"] / std::max(1.0, s.epoch_sums["batches"]),
                   tc.eval_split, rec["eval"]["mpjpe_mm"].get<double>(),
                   100 * rec["eval"]["codebook_usage"].get<double>(), rec["eval"]["perplexity"].get<double>());
    return rec;
  }
};

nlohmann::json dataset_source(const std::string& dir) {
  nlohmann::json src = {{"dir", dir}};
  const auto meta = fs::path(dir) / "meta.json";
  if (fs::exists(meta)) {
    try {
      const auto j = nlohmann::json::parse(read_file(meta.string()));
      for (const char* k : {"generator", "version", "seed", "clips"})
        if (j.contains(k)) src[k] = j[k];
    } catch (const nlohmann::json::exception&) {
      // A dataset's own meta.json is informative only.
    }
  }
  return src;
}

// --resume on a folder whose training finished with this very config: nothing to do.
bool finished_with_config(const std::string& out_dir, const nlohmann::json& cfg, nlohmann::json& meta) {
  const auto p = fs::path(out_dir) / "meta.json";
  if (!fs::exists(p) || !fs::exists(fs::path(out_dir) / "model.pt")) return false;
  try {
    meta = nlohmann::json::parse(read_file(p.string()));
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  return meta.value("run_config", nlohmann::json()) == cfg;
}

std::string config_difference(const nlohmann::json& a, const nlohmann::json& b) {
  std::string out;
  for (const auto& d : nlohmann::json::diff(a, b)) {
    if (!out.empty()) out += ", ";
    out += d.value("path", "?");
  }
  return out;
}

}  // namespace

VqTrainResult train_vqvae(const VqTrainOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  o.model.validate();
  o.train.validate();
  if (o.train.window % o.model.frames_per_token() != 0)
    throw UsageError("train-vqvae: --window " + std::to_string(o.train.window) + " must be a multiple of " +
                     std::to_string(o.model.frames_per_token()) + " (frames per token)");
  if (o.out_dir.empty()) throw UsageError("train-vqvae: no output folder");
  if (fs::exists(o.out_dir) && !fs::is_directory(o.out_dir))
    throw Error(o.out_dir + ": exists and is not a folder");
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) throw Error(o.out_dir + ": cannot create folder: " + ec.message());

  Trainer tr(o);
  tr.load_data();
  const nlohmann::json cfg = tr.run_config();
  tr.ranks = train::join_training("train-vqvae", cfg, o.train.batch);
  VqTrainResult res;
  if (o.resume && !nn::checkpoint_exists((fs::path(o.out_dir) / "checkpoint.pt").string()) &&
      finished_with_config(o.out_dir, cfg, res.meta)) {
    res.already_done = true;
    spdlog::info("train-vqvae: {} already holds a finished model with this config; nothing to do", o.out_dir);
    return res;
  }

  tr.build();
  tr.ckpt_path = (fs::path(o.out_dir) / "checkpoint.pt").string();
  nn::TrainingState st;
  if (o.resume && nn::checkpoint_exists(tr.ckpt_path)) {
    const nn::TrainingState peek = nn::peek_checkpoint(tr.ckpt_path);
    if (peek.config != cfg)
      throw UsageError("train-vqvae: " + tr.ckpt_path + " was made with a different config or data (" +
                       config_difference(peek.config, cfg) + "); rerun without --resume to start over");
    st = nn::load_checkpoint(tr.ckpt_path, tr.parts);
    res.resumed = true;
    spdlog::info("train-vqvae: resuming from {} (epoch {}, batch {}/{}, step {})", tr.ckpt_path, st.epoch + 1,
                 st.batch_in_epoch, st.batches_in_epoch, st.step);
  } else {
    if (nn::checkpoint_exists(tr.ckpt_path))
      spdlog::warn("train-vqvae: starting over; the old {} will be replaced (use --resume to continue it)", tr.ckpt_path);
    st.rng.seed(o.train.seed);
    st.config = cfg;
  }
  tr.ranks.check_same_start(st, tr.ckpt_path);
  const bool writer = tr.ranks.writes_files();

  nn::TrainLoopOptions lo;
  lo.epochs = o.train.epochs;
  lo.label = "train-vqvae";
  lo.checkpoint_every_steps = o.checkpoint_every_steps;
  lo.checkpoint_every_seconds = o.checkpoint_every_seconds;
  if (writer) lo.log_path = (fs::path(o.out_dir) / "train_log.json").string();
  lo.progress = o.progress && writer;
  nn::TrainLoopHooks h;
  h.begin_epoch = [&](nn::TrainingState& s) { return tr.begin_epoch(s); };
  h.train_step = [&](nn::TrainingState& s, std::int64_t b) { return tr.train_step(s, b); };
  h.end_epoch = [&](nn::TrainingState& s, std::int64_t e) { return tr.end_epoch(s, e); };
  if (writer) h.save = [&](const nn::TrainingState& s) { nn::save_checkpoint(tr.ckpt_path, tr.parts, s); };
  nn::run_train_loop(lo, h, st);
  if (!writer) {  // rank 0 evaluates and writes the model folder
    res.meta = {{"rank", tr.ranks.rank}};
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }

  // Final metrics on the evaluation and held-out test clips, then the model folder.
  nlohmann::json metrics = nlohmann::json::object();
  if (!tr.eval.ids.empty()) metrics[o.train.eval_split] = evaluate(tr.net, tr.eval, tr.norm, 0);
  if (!tr.test.ids.empty()) metrics["test"] = evaluate(tr.net, tr.test, tr.norm, 0);
  tr.net->eval();
  std::int64_t params = 0;
  for (const auto& p : tr.net->parameters()) params += p.numel();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json meta = {
      {"format", "oad2d-vqvae"},
      {"version", 1},
      {"model", to_json(o.model)},
      {"train", to_json(o.train)},
      {"seed", o.train.seed},
      {"data", dataset_source(o.data_dir)},
      {"metrics", metrics},
      {"parameters", params},
      {"frames_per_token", o.model.frames_per_token()},
      {"training",
       {{"steps", st.step},
        {"epochs", st.epoch},
        {"threads", nn::torch_threads()},
        {"seconds_this_run", std::round(seconds * 10) / 10},
        {"resumed", res.resumed}}},
      // Every rank draws from the same seed: the codebook resets must be equal everywhere.
      {"distributed", tr.ranks.describe(std::vector<std::uint64_t>(static_cast<std::size_t>(tr.ranks.world), o.train.seed))},
      {"command_line", o.command_line},
      {"run_config", cfg}};
  meta["data"]["train_clips"] = tr.train.ids.size();
  meta["data"]["train_frames"] = tr.train.total_frames();
  meta["data"]["eval_clips"] = tr.eval.ids.size();
  meta["data"]["test_clips"] = tr.test.ids.size();
  res.meta = detail::save_model_dir(o.out_dir, tr.net, meta);
  if (!o.keep_checkpoint) fs::remove(tr.ckpt_path, ec);
  res.seconds = seconds;
  return res;
}

}  // namespace oad2d::tokens
