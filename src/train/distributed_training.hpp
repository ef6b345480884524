#pragma once
// What every data-parallel trainer does around its steps (docs/distributed.md): join the run,
// agree on where it starts, let rank 0 alone write files, record the ranks in meta.json.
// Torch-free; the gradient sums are nn/data_parallel_torch.hpp.
//
//   TrainingRanks ranks = join_training("train-vqvae", run_config, global_batch);
//   ... load or start st ...
//   ranks.check_same_start(st, checkpoint_path);     // every rank at the same step
//   const nn::Shard mine = ranks.shard(first, last);   // this rank's part of a global batch
//   if (ranks.writes_files()) save(...);
#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "oad2d/nn/checkpoint.hpp"
#include "oad2d/nn/distributed.hpp"

namespace oad2d::train {

struct TrainingRanks {
  std::shared_ptr<nn::ProcessGroup> group;  // null: one process
  int rank = 0;
  int world = 1;

  bool distributed() const { return group != nullptr; }
  bool writes_files() const { return rank == 0; }  // checkpoints, logs, the model, progress bars
  nn::Shard shard(std::int64_t first, std::int64_t last) const { return nn::shard_of(first, last, rank, world); }
  // This rank's weight in a mean over the global batch: local / global (1 for one process).
  static double weight(std::int64_t local, std::int64_t global) {
    return global > 0 ? static_cast<double>(local) / static_cast<double>(global) : 0.0;
  }
  // Fails (Error naming the ranks) unless every rank starts at st.step of st.epoch: a rank
  // that could not see rank 0's checkpoint would otherwise train from scratch beside it.
  void check_same_start(const nn::TrainingState& st, const std::string& checkpoint_path) const;
  // {"world_size", "rank_seeds"}: for meta.json.
  nlohmann::json describe(const nlohmann::json& rank_seeds) const;
};

// Joins the run when WORLD_SIZE > 1 (nn::join_run). `global_batch` must hold at least one
// item per rank (UsageError otherwise).
TrainingRanks join_training(const std::string& job, const nlohmann::json& run_key, std::int64_t global_batch);

}  // namespace oad2d::train
