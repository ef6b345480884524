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
