// The CLI's side of the thread policy (core/thread_policy.hpp): which workload a command is,
// and the passive-wait re-execution.
#include <unistd.h>

#include <cstdlib>
#include <string>

#include <spdlog/spdlog.h>

#include "commands.hpp"

namespace oad2d::cli {

Workload command_workload(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands()) {
    const std::string& name = sub->get_name();
    if (name.rfind("train-", 0) == 0 || name.rfind("eval-", 0) == 0 || name == "synth-motion")
      return Workload::Bulk;
  }
  return Workload::Streaming;
}

bool command_runs_networks(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands()) {
    const std::string& name = sub->get_name();
    if (name == "eval-pose" || name == "eval-text" || name == "eval-cls" || name == "eval-videos" || name == "synth-motion")
      return false;
  }
  return true;
}

void wait_passively_if_threaded(const ThreadPolicy& policy, const CLI::App& app, char** argv) {
  if (policy.intra_op <= 1 || std::getenv("OMP_WAIT_POLICY") || !command_runs_networks(app)) return;
  ::setenv("OMP_WAIT_POLICY", "passive", 1);
  // The re-executed program keeps this decision instead of sampling the load again.
  ::setenv(kDecidedThreadsEnv, std::to_string(policy.threads).c_str(), 1);
  ::execv("/proc/self/exe", argv);
  spdlog::debug("could not re-execute with OMP_WAIT_POLICY=passive; idle network threads will spin");
}

}  // namespace oad2d::cli
