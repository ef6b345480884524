// Data-parallel trainers' shared bookkeeping (contract: distributed_training.hpp).
#include "oad2d/train/distributed_training.hpp"

#include <spdlog/fmt/fmt.h>

#include "oad2d/core/error.hpp"

namespace oad2d::train {

TrainingRanks join_training(const std::string& job, const nlohmann::json& run_key, std::int64_t global_batch) {
  TrainingRanks r;
  const nn::DistEnv env = nn::dist_env_from();
  if (!env.distributed()) return r;
  if (global_batch < env.world)
    throw UsageError(fmt::format("{}: a batch of {} cannot be shared by WORLD_SIZE={} ranks (each needs an item)",
                                 job, global_batch, env.world));
  r.group = nn::join_run(job, run_key);
  r.rank = r.group->rank();
  r.world = r.group->world();
  return r;
}

void TrainingRanks::check_same_start(const nn::TrainingState& st, const std::string& checkpoint_path) const {
  if (!group) return;
  // Sum and sum of squares of (epoch, step): equal on every rank exactly when both sums match.
  const double e = static_cast<double>(st.epoch), s = static_cast<double>(st.step);
  std::vector<double> v = {e, s, e * e, s * s};
  group->allreduce_sum(v, "comparing where the ranks start");
  const double w = world;
  if (v[0] * v[0] != w * v[2] || v[1] * v[1] != w * v[3])
    throw Error(fmt::format("distributed rank {} of {}: the ranks start from different points (this one at epoch {}, "
                            "step {}); {} must be on a folder every rank sees (a shared file system), or absent "
                            "on all of them",
                            rank, world, st.epoch, st.step, checkpoint_path));
}

nlohmann::json TrainingRanks::describe(const nlohmann::json& rank_seeds) const {
  return {{"world_size", world}, {"rank_seeds", rank_seeds}};
}

}  // namespace oad2d::train
