#pragma once
// The oad2d CLI: one file per subcommand. Each file defines a function that adds its
// subcommand to the root app and registers it with OAD2D_REGISTER_COMMAND, so adding a
// command touches no other file. A command parses flags and calls the library; it holds no
// logic of its own. Errors are thrown as oad2d::Error subclasses and mapped to exit codes by
// main.cpp (DESIGN.md §4).
//
//   void add_eval_pose(CLI::App& app) {
//     auto* cmd = app.add_subcommand("eval-pose", "...");
//     ...
//     cmd->callback([=] { ... });
//   }
//   OAD2D_REGISTER_COMMAND(eval_pose, add_eval_pose)
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "oad2d/core/thread_policy.hpp"

namespace oad2d::cli {

using AddCommand = std::function<void(CLI::App&)>;

struct CommandEntry {
  std::string key;
  AddCommand add;
};

std::vector<CommandEntry>& command_registry();

struct CommandRegistrar {
  CommandRegistrar(const char* key, AddCommand add) {
    command_registry().push_back({key, std::move(add)});
  }
};

// Adds every registered command, in key order (the order `oad2d --help` lists them).
void add_all_commands(CLI::App& app);

// The command line as typed ("oad2d train-m2t --data ..."), from /proc/self/cmdline: what
// meta.json and result.json record so that a run can be repeated.
std::string typed_command_line();

}  // namespace oad2d::cli

#define OAD2D_REGISTER_COMMAND(key, fn) \
  static ::oad2d::cli::CommandRegistrar oad2d_command_registrar_##key(#key, fn);

namespace oad2d::cli {

// The workload of the subcommand chosen on `app` (thread_policy.hpp): training, corpus
// evaluation and corpus synthesis (train-*, eval-*, synth-motion) are Bulk, the rest Streaming.
Workload command_workload(const CLI::App& app);

// With more than one network thread, libgomp's workers should sleep between parallel regions
// instead of spinning (a spinning worker steals the core of whatever else runs there). libgomp
// reads OMP_WAIT_POLICY only when it loads, before main(): so when it is unset this sets it to
// passive and re-executes the program with the same arguments (≈ 0.5 s, once, for bulk
// commands only). A caller's own OMP_WAIT_POLICY is kept. Returns only when no re-execution
// was needed or it failed.
void wait_passively_if_threaded(const ThreadPolicy& policy, const CLI::App& app, char** argv);
// False for the commands that load no network (eval-pose, eval-text, eval-cls, synth-motion).
bool command_runs_networks(const CLI::App& app);

}  // namespace oad2d::cli
