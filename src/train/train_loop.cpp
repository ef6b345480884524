// Resumable epoch loop (contract: train_loop.hpp).
#include "oad2d/train/train_loop.hpp"

#include <chrono>
#include <cmath>
#include <memory>

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/progress.hpp"

namespace oad2d::nn {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

nlohmann::json epoch_means(const TrainingState& s) {
  nlohmann::json train = nlohmann::json::object();
  const auto n = s.epoch_sums.find("batches");
  const double batches = n == s.epoch_sums.end() ? 0.0 : n->second;
  for (const auto& [k, v] : s.epoch_sums)
    if (k != "batches") train[k] = batches > 0 ? v / batches : 0.0;
  return train;
}

std::string summary(const nlohmann::json& rec) {
  std::string out;
  for (const auto& [k, v] : rec.at("train").items())
    if (v.is_number()) out += fmt::format(" {}={:.4g}", k, v.get<double>());
  return out;
}

}  // namespace

void write_metrics_log(const std::string& path, const nlohmann::json& log) {
  write_file_atomic(path, log.dump(2) + "\n");
}

void run_train_loop(const TrainLoopOptions& o, const TrainLoopHooks& h, TrainingState& s) {
  if (!h.begin_epoch || !h.train_step) throw Error("run_train_loop: begin_epoch and train_step are required");
  if (s.epoch >= o.epochs) s.finished = true;
  if (s.finished) return;
  // Progress counts batches over all remaining epochs once the first epoch's size is known.
  auto last_save = Clock::now();
  std::unique_ptr<ProgressBar> bar;
  while (s.epoch < o.epochs) {
    const auto epoch_start = Clock::now();
    if (s.batches_in_epoch == 0) {
      s.batches_in_epoch = h.begin_epoch(s);
      s.batch_in_epoch = 0;
      s.epoch_sums.clear();
      if (s.batches_in_epoch < 1) throw Error("run_train_loop: an epoch needs at least one batch");
    }
    if (!bar && o.progress) {
      const std::int64_t total = s.batches_in_epoch * (o.epochs - s.epoch) - s.batch_in_epoch;
      bar = std::make_unique<ProgressBar>(o.label, total, "batches");
    }
    double step_seconds = 0;  // the steps alone, without evaluation and checkpoints
    for (; s.batch_in_epoch < s.batches_in_epoch;) {
      const auto step_start = Clock::now();
      const Metrics m = h.train_step(s, s.batch_in_epoch);
      step_seconds += seconds_since(step_start);
      for (const auto& [k, v] : m) s.epoch_sums[k] += v;
      s.epoch_sums["batches"] += 1.0;
      ++s.batch_in_epoch;
      ++s.step;
      if (bar) bar->advance();
      const bool last = s.batch_in_epoch == s.batches_in_epoch;
      const bool by_steps = o.checkpoint_every_steps > 0 && s.step % o.checkpoint_every_steps == 0;
      const bool by_time = o.checkpoint_every_seconds > 0 && seconds_since(last_save) >= o.checkpoint_every_seconds;
      if (!last && (by_steps || by_time) && h.save) {
        h.save(s);
        last_save = Clock::now();
      }
    }
    nlohmann::json rec = {{"epoch", s.epoch + 1}, {"step", s.step}, {"train", epoch_means(s)}};
    if (h.end_epoch) rec.update(h.end_epoch(s, s.epoch));
    rec["seconds"] = std::round(seconds_since(epoch_start) * 1000.0) / 1000.0;
    rec["train_seconds"] = std::round(step_seconds * 1000.0) / 1000.0;
    s.log.push_back(rec);
    spdlog::debug("{} epoch {}/{}:{}", o.label, s.epoch + 1, o.epochs, summary(rec));
    s.batches_in_epoch = 0;
    s.batch_in_epoch = 0;
    s.data_order.clear();
    s.epoch_sums.clear();
    // Saved with the epoch counted as done: a kill right after resumes at the next epoch.
    ++s.epoch;
    s.finished = s.epoch == o.epochs;
    if (h.save) h.save(s);
    last_save = Clock::now();
    if (!o.log_path.empty()) write_metrics_log(o.log_path, s.log);
  }
  if (bar) bar->finish();
}

}  // namespace oad2d::nn
