// Teacher-forced training of the motion-to-text transformer with resumable checkpoints
// (contract in m2t_train.hpp).
#include "oad2d/train/m2t_train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>

#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"
#include "oad2d/core/progress.hpp"
#include "oad2d/language/m2t_net_torch.hpp"
#include "oad2d/nn/data_parallel_torch.hpp"
#include "oad2d/train/distributed_training.hpp"

namespace oad2d::language {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// [0, n) without modulo bias and independent of the standard library's distributions.
std::uint64_t below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
  std::uint64_t x;
  do x = rng();
  while (x >= limit);
  return x % n;
}

double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

struct Batch {
  torch::Tensor motion, text_in, target;
  std::int64_t tokens = 0;
};

// Words of a caption that fit the position table (max_text_len − 1; <sos>/<eos> take the last).
std::size_t kept_words(const M2TModel& model, const std::vector<int>& words) {
  return std::min(words.size(), static_cast<std::size_t>(model.config().max_text_len - 1));
}

// Target tokens of a caption in the loss: its kept words and <eos>.
std::int64_t target_tokens(const M2TModel& model, const std::vector<int>& words) {
  return static_cast<std::int64_t>(kept_words(model, words)) + 1;
}

// Decoder input <sos> w… and target w… <eos>, both padded with <pad>; words beyond
// max_text_len - 1 are cut so that input and target fit the position table.
Batch make_batch(const M2TModel& model, const std::vector<std::vector<int>>& codes,
                 const std::vector<const std::vector<int>*>& words) {
  Batch b;
  b.motion = detail::motion_batch(model, codes);
  std::size_t longest = 0;
  for (const auto* w : words) longest = std::max(longest, kept_words(model, *w));
  const auto n = static_cast<int64_t>(words.size()), l = static_cast<int64_t>(longest + 1);
  b.text_in = torch::full({n, l}, Vocabulary::kPad, torch::kInt64);
  b.target = torch::full({n, l}, Vocabulary::kPad, torch::kInt64);
  auto in = b.text_in.accessor<int64_t, 2>();
  auto tg = b.target.accessor<int64_t, 2>();
  for (int64_t r = 0; r < n; ++r) {
    const auto& w = *words[static_cast<std::size_t>(r)];
    const std::size_t m = kept_words(model, w);
    in[r][0] = Vocabulary::kSos;
    for (std::size_t i = 0; i < m; ++i) {
      in[r][static_cast<int64_t>(i) + 1] = w[i];
      tg[r][static_cast<int64_t>(i)] = w[i];
    }
    tg[r][static_cast<int64_t>(m)] = Vocabulary::kEos;
    b.tokens += target_tokens(model, w);
  }
  return b;
}

double scheduled_lr(const M2TTrainConfig& c, std::int64_t step, std::int64_t total_steps) {
  double lr = c.lr;
  if (c.warmup_steps > 0 && step < c.warmup_steps)
    return lr * static_cast<double>(step + 1) / static_cast<double>(c.warmup_steps);
  if (c.lr_schedule == "cosine" && total_steps > c.warmup_steps) {
    const double t = static_cast<double>(step - c.warmup_steps) /
                     static_cast<double>(std::max<std::int64_t>(1, total_steps - c.warmup_steps));
    const double floor = c.lr * c.min_lr_ratio;
    lr = floor + (c.lr - floor) * 0.5 * (1.0 + std::cos(3.14159265358979323846 * std::min(1.0, t)));
  }
  return lr;
}

void set_lr(torch::optim::Optimizer& opt, double lr) {
  for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
}

void check_samples(const M2TModel& model, const std::vector<M2TSample>& samples, const char* which) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    for (int w : samples[i].words)
      if (w < 0 || w >= model.config().vocab_size)
        throw UsageError(std::string("M2T training: ") + which + " sample " + std::to_string(i) +
                         " has word id " + std::to_string(w) + " outside the vocabulary");
    model.motion_input(samples[i].codes);  // range check of the codes
  }
}

}  // namespace

// ---- config ---------------------------------------------------------------------------------

nlohmann::json M2TTrainConfig::to_json() const {
  return {{"epochs", epochs},
          {"batch", batch},
          {"lr", lr},
          {"min_lr_ratio", min_lr_ratio},
          {"lr_schedule", lr_schedule},
          {"warmup_steps", warmup_steps},
          {"weight_decay", weight_decay},
          {"label_smoothing", label_smoothing},
          {"token_drop", token_drop},
          {"grad_clip", grad_clip},
          {"seed", seed}};
}

M2TTrainConfig M2TTrainConfig::from_json(const nlohmann::json& j, const std::string& name) {
  M2TTrainConfig c;
  if (!j.is_object()) throw InputError(name, "M2T training config is not a JSON object");
  try {
    auto get = [&](const char* key, auto& field) {
      if (j.contains(key)) field = j.at(key).get<std::decay_t<decltype(field)>>();
    };
    get("epochs", c.epochs);
    get("batch", c.batch);
    get("lr", c.lr);
    get("min_lr_ratio", c.min_lr_ratio);
    get("lr_schedule", c.lr_schedule);
    get("warmup_steps", c.warmup_steps);
    get("weight_decay", c.weight_decay);
    get("label_smoothing", c.label_smoothing);
    get("token_drop", c.token_drop);
    get("grad_clip", c.grad_clip);
    get("seed", c.seed);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(name, std::string("M2T training config: ") + e.what());
  }
  return c;
}

void M2TTrainConfig::validate() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw UsageError("M2T training: " + what);
  };
  need(epochs >= 1, "epochs must be >= 1");
  need(batch >= 1, "batch must be >= 1");
  need(lr > 0 && std::isfinite(lr), "lr must be > 0");
  need(min_lr_ratio >= 0 && min_lr_ratio <= 1, "min_lr_ratio must be in [0, 1]");
  need(lr_schedule == "cosine" || lr_schedule == "constant", "lr_schedule must be cosine or constant");
  need(warmup_steps >= 0, "warmup_steps must be >= 0");
  need(weight_decay >= 0, "weight_decay must be >= 0");
  need(label_smoothing >= 0 && label_smoothing < 1, "label_smoothing must be in [0, 1)");
  need(token_drop >= 0 && token_drop < 1, "token_drop must be in [0, 1)");
  need(grad_clip >= 0, "grad_clip must be >= 0");
}

// ---- augmentation ---------------------------------------------------------------------------

std::vector<int> drop_tokens(const std::vector<int>& codes, double p, int codebook_size,
                             std::mt19937_64& rng) {
  if (p <= 0 || codes.empty()) return codes;
  std::vector<int> out;
  out.reserve(codes.size());
  for (int c : codes) {
    if (unit(rng) >= p) {
      out.push_back(c);
    } else if (rng() & 1) {
      out.push_back(static_cast<int>(below(rng, static_cast<std::uint64_t>(codebook_size))));
    }  // else: deleted
  }
  if (out.empty()) out.push_back(codes[below(rng, codes.size())]);
  return out;
}

// ---- evaluation -------------------------------------------------------------------------------

EvalLoss evaluate_loss(const M2TModel& model, const std::vector<M2TSample>& samples, std::int64_t batch) {
  EvalLoss r;
  if (samples.empty()) return r;
  auto net = model.impl().net;
  torch::NoGradGuard g;
  net->eval();
  double nll = 0;
  std::int64_t correct = 0;
  for (std::size_t start = 0; start < samples.size(); start += static_cast<std::size_t>(batch)) {
    const std::size_t end = std::min(samples.size(), start + static_cast<std::size_t>(batch));
    std::vector<std::vector<int>> codes;
    std::vector<const std::vector<int>*> words;
    for (std::size_t i = start; i < end; ++i) codes.push_back(samples[i].codes), words.push_back(&samples[i].words);
    Batch b = make_batch(model, codes, words);
    auto logits = net->forward(b.motion, b.text_in);
    auto flat = logits.view({-1, logits.size(-1)});
    auto target = b.target.view({-1});
    nll += torch::nn::functional::cross_entropy(
               flat, target,
               torch::nn::functional::CrossEntropyFuncOptions().ignore_index(Vocabulary::kPad).reduction(torch::kSum))
               .item<double>();
    auto valid = target != Vocabulary::kPad;
    correct += ((flat.argmax(1) == target) & valid).sum().item<int64_t>();
    r.tokens += b.tokens;
  }
  r.loss = nll / static_cast<double>(r.tokens);
  r.accuracy = static_cast<double>(correct) / static_cast<double>(r.tokens);
  return r;
}

// ---- training ---------------------------------------------------------------------------------

FitResult fit_m2t(M2TModel& model, const std::vector<M2TSample>& train, const std::vector<M2TSample>& val,
                  const M2TTrainConfig& config, const FitOptions& options) {
  config.validate();
  if (train.empty()) throw UsageError("M2T training: no training samples");
  check_samples(model, train, "training");
  check_samples(model, val, "validation");
  const auto started = Clock::now();
  auto net = model.impl().net;
  const M2TConfig& mc = model.config();

  std::vector<torch::Tensor> params;
  for (auto& p : net->parameters())
    if (p.requires_grad()) params.push_back(p);
  torch::optim::AdamW opt(params, torch::optim::AdamWOptions(config.lr)
                                      .betas({0.9, 0.98})
                                      .eps(1e-9)
                                      .weight_decay(config.weight_decay));
  nn::CheckpointParts parts{{{"net", net.get()}}, {{"opt", &opt}}};
  const nlohmann::json key = {{"model", mc.to_json()},
                              {"train", config.to_json()},
                              {"train_samples", train.size()},
                              {"val_samples", val.size()},
                              {"data", options.resume_key}};

  const train::TrainingRanks ranks = train::join_training("train-m2t", key, config.batch);
  const bool writer = ranks.writes_files();
  FitResult result;
  result.rank = ranks.rank;
  nn::TrainingState st;
  const bool have_ckpt = !options.checkpoint_path.empty() && nn::checkpoint_exists(options.checkpoint_path);
  if (options.resume && have_ckpt) {
    const auto peek = nn::peek_checkpoint(options.checkpoint_path);
    if (peek.config != key)
      throw UsageError(options.checkpoint_path +
                       ": checkpoint was made with a different config or data; remove it or drop --resume");
    st = nn::load_checkpoint(options.checkpoint_path, parts);
    result.resumed = true;
    spdlog::info("m2t: resuming at epoch {} step {} (batch {}/{})", st.epoch, st.step, st.batch_in_epoch,
                 st.batches_in_epoch);
  } else {
    torch::manual_seed(config.seed);
    st.rng.seed(config.seed);
    st.config = key;
  }
  ranks.check_same_start(st, options.checkpoint_path);
  // The data order comes from st.rng, equal on every rank; the torch generator only drives
  // dropout, which should differ between ranks' shards: each rank > 0 gets a seed of its own.
  const auto rank_seed = [&](int r) {
    return config.seed + 1000003ULL * static_cast<std::uint64_t>(r) + static_cast<std::uint64_t>(st.step);
  };
  if (ranks.distributed()) {
    if (ranks.rank > 0) torch::manual_seed(rank_seed(ranks.rank));
    nlohmann::json seeds = nlohmann::json::array({result.resumed ? std::string("checkpoint") : std::to_string(config.seed)});
    for (int r = 1; r < ranks.world; ++r) seeds.push_back(std::to_string(rank_seed(r)));
    result.distributed = ranks.describe(seeds);
  }
  const double seconds_before = st.extra.is_object() ? st.extra.value("seconds", 0.0) : 0.0;

  const auto n = static_cast<std::int64_t>(train.size());
  const std::int64_t batches_per_epoch = (n + config.batch - 1) / config.batch;
  const std::int64_t total_steps = batches_per_epoch * config.epochs;
  auto last_save = Clock::now();
  auto save = [&] {
    if (options.checkpoint_path.empty() || !writer) return;
    st.extra["seconds"] = seconds_before + seconds_since(started);
    nn::save_checkpoint(options.checkpoint_path, parts, st);
    last_save = Clock::now();
  };

  while (st.epoch < config.epochs && !st.finished) {
    if (st.batches_in_epoch == 0) {  // plan a new epoch: Fisher–Yates over the sample indices
      st.data_order.resize(static_cast<std::size_t>(n));
      for (std::int64_t i = 0; i < n; ++i) st.data_order[static_cast<std::size_t>(i)] = i;
      for (std::int64_t i = n - 1; i > 0; --i)
        std::swap(st.data_order[static_cast<std::size_t>(i)],
                  st.data_order[below(st.rng, static_cast<std::uint64_t>(i + 1))]);
      st.batches_in_epoch = batches_per_epoch;
      st.batch_in_epoch = 0;
      st.epoch_sums.clear();
    }
    const auto epoch_started = Clock::now();
    ProgressBar bar("m2t epoch " + std::to_string(st.epoch + 1) + "/" + std::to_string(config.epochs),
                    st.batches_in_epoch, "batches");
    if (!options.progress || !writer) bar.set_output(nullptr, false);
    bar.set(st.batch_in_epoch);
    net->train();
    double step_seconds = 0;  // the steps alone, without evaluation and checkpoints
    while (st.batch_in_epoch < st.batches_in_epoch) {
      const auto step_start = Clock::now();
      const std::int64_t first = st.batch_in_epoch * config.batch;
      const std::int64_t last = std::min(n, first + config.batch);
      // Every rank draws the augmentation of the whole global batch (st.rng stays equal on all)
      // and keeps its shard.
      const nn::Shard mine = ranks.shard(first, last);
      std::vector<std::vector<int>> codes;
      std::vector<const std::vector<int>*> words;
      std::int64_t global_tokens = 0;
      for (std::int64_t i = first; i < last; ++i) {
        const auto& s = train[static_cast<std::size_t>(st.data_order[static_cast<std::size_t>(i)])];
        auto dropped = drop_tokens(s.codes, config.token_drop, mc.motion_codes, st.rng);
        global_tokens += target_tokens(model, s.words);
        if (i < mine.begin || i >= mine.end) continue;
        codes.push_back(std::move(dropped));
        words.push_back(&s.words);
      }
      set_lr(opt, scheduled_lr(config, st.step, total_steps));
      opt.zero_grad();
      double l = 0;
      std::int64_t step_tokens = 0;
      if (mine.size() > 0) {
        Batch b = make_batch(model, codes, words);
        auto logits = net->forward(b.motion, b.text_in);
        auto loss = torch::nn::functional::cross_entropy(
            logits.view({-1, logits.size(-1)}), b.target.view({-1}),
            torch::nn::functional::CrossEntropyFuncOptions()
                .ignore_index(Vocabulary::kPad)
                .label_smoothing(config.label_smoothing));
        loss.backward();
        l = loss.item<double>();
        step_tokens = b.tokens;
      }
      if (ranks.distributed()) {
        // The loss is a mean over target tokens: each rank weighs by its share of them.
        nn::allreduce_gradients(*ranks.group, params, train::TrainingRanks::weight(step_tokens, global_tokens));
        std::vector<double> sums = {l * static_cast<double>(step_tokens), static_cast<double>(step_tokens)};
        ranks.group->allreduce_sum(sums, "summing the step's loss");
        step_tokens = static_cast<std::int64_t>(sums[1]);
        l = sums[1] > 0 ? sums[0] / sums[1] : 0.0;
      }
      if (config.grad_clip > 0) torch::nn::utils::clip_grad_norm_(params, config.grad_clip);
      opt.step();
      if (!std::isfinite(l)) throw Error("M2T training: loss became " + std::to_string(l) + " at step " + std::to_string(st.step));
      st.epoch_sums["loss"] += l * static_cast<double>(step_tokens);
      st.epoch_sums["tokens"] += static_cast<double>(step_tokens);
      step_seconds += seconds_since(step_start);
      ++st.step;
      ++st.batch_in_epoch;
      ++result.steps;
      bar.advance();
      if (options.kill_after_step >= 0 && st.step == options.kill_after_step) std::raise(SIGKILL);
      const bool by_steps = options.checkpoint_every_steps > 0 && st.step % options.checkpoint_every_steps == 0;
      const bool by_time = options.checkpoint_every_seconds > 0 &&
                           seconds_since(last_save) >= options.checkpoint_every_seconds;
      if ((by_steps || by_time) && st.batch_in_epoch < st.batches_in_epoch) save();
    }
    bar.finish();

    nlohmann::json rec = {{"epoch", st.epoch + 1},
                          {"step", st.step},
                          {"lr", scheduled_lr(config, std::max<std::int64_t>(0, st.step - 1), total_steps)},
                          {"train_loss", st.epoch_sums["loss"] / std::max(1.0, st.epoch_sums["tokens"])}};
    if (!val.empty() && writer) {  // rank 0 evaluates; the others wait at the next step
      const EvalLoss e = evaluate_loss(model, val, config.batch);
      rec["val_loss"] = e.loss;
      rec["val_acc"] = e.accuracy;
    }
    rec["seconds"] = seconds_since(epoch_started);
    rec["train_seconds"] = step_seconds;
    st.log.push_back(rec);
    spdlog::info("m2t: epoch {}/{} train_loss {:.4f}{}", st.epoch + 1, config.epochs,
                 rec["train_loss"].get<double>(),
                 !rec.contains("val_loss") ? std::string()
                             : fmt::format(" val_loss {:.4f} val_acc {:.3f}", rec["val_loss"].get<double>(),
                                           rec["val_acc"].get<double>()));
    ++st.epoch;
    st.batch_in_epoch = st.batches_in_epoch = 0;
    st.data_order.clear();
    st.epoch_sums.clear();
    st.finished = st.epoch >= config.epochs;
    save();
    if (options.on_epoch && writer) options.on_epoch(st.log);
  }
  net->eval();
  result.log = st.log;
  result.seconds = seconds_since(started);
  result.total_seconds = seconds_before + result.seconds;
  return result;
}

}  // namespace oad2d::language
