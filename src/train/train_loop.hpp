#pragma once
// A resumable epoch/batch loop shared by the trainers: progress bar, periodic checkpoints and a
// JSON metrics log. Torch-free; the trainer supplies the steps as callbacks.
//
// Per epoch e (from state.epoch to options.epochs − 1):
//   1. if state.batches_in_epoch == 0: hooks.begin_epoch(state) draws the epoch's plan (from
//      state.rng into state.data_order) and returns the number of batches (≥ 1);
//   2. for b = state.batch_in_epoch .. batches − 1: metrics = hooks.train_step(state, b);
//      every value is added to state.epoch_sums[name] (and "batches" counts them);
//      state.step / state.batch_in_epoch advance; a checkpoint is written when
//      checkpoint_every_steps or checkpoint_every_seconds says so;
//   3. record = {"epoch": e+1, "step", "train": {name: sum / batches}, "seconds" (the epoch),
//      "train_seconds" (its steps alone: for speed figures)}, merged with
//      hooks.end_epoch(state, e) (evaluation metrics); appended to state.log; the epoch
//      counters reset; state.finished set after the last epoch; hooks.save(state) writes the
//      checkpoint and, when options.log_path is set, the log is written there atomically as a
//      JSON array.
// A run started from a loaded checkpoint therefore continues at the exact batch it stopped
// after. `seconds` in the log is wall time (the only field that differs between runs).
//
//   oad2d::nn::TrainLoopOptions lo; lo.epochs = 10; lo.log_path = dir + "/train_log.json";
//   oad2d::nn::TrainLoopHooks h;
//   h.begin_epoch = [&](TrainingState& s) { ...; return n_batches; };
//   h.train_step = [&](TrainingState& s, std::int64_t b) { ...; return Metrics{{"loss", l}}; };
//   h.end_epoch = [&](TrainingState& s, std::int64_t e) { return nlohmann::json{{"val", ...}}; };
//   h.save = [&](const TrainingState& s) { save_checkpoint(path, parts, s); };
//   oad2d::nn::run_train_loop(lo, h, state);
#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "oad2d/nn/checkpoint.hpp"

namespace oad2d::nn {

using Metrics = std::map<std::string, double>;

struct TrainLoopOptions {
  std::int64_t epochs = 1;
  std::string label = "train";          // progress bar label
  std::int64_t checkpoint_every_steps = 0;  // 0: only at epoch ends
  double checkpoint_every_seconds = 0;      // 0: off; else also when this much time passed
  std::string log_path;                 // "" = do not write the log file
  bool progress = true;                 // draw a bar (when progress bars are enabled)
};

struct TrainLoopHooks {
  std::function<std::int64_t(TrainingState&)> begin_epoch;
  std::function<Metrics(TrainingState&, std::int64_t batch)> train_step;
  std::function<nlohmann::json(TrainingState&, std::int64_t epoch)> end_epoch;  // optional
  std::function<void(const TrainingState&)> save;                               // optional
};

// Runs the remaining epochs; returns normally when state.finished.
void run_train_loop(const TrainLoopOptions& options, const TrainLoopHooks& hooks,
                    TrainingState& state);

// Writes `log` (a JSON array) to `path` atomically, pretty-printed.
void write_metrics_log(const std::string& path, const nlohmann::json& log);

}  // namespace oad2d::nn
