// oad2d command-line entry point: global flags, subcommand registry, error → exit-code mapping.
#include <exception>
#include <iostream>
#include <optional>

#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/logging.hpp"
#include "oad2d/core/memory_policy.hpp"
#include "oad2d/core/thread_policy.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/core/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"oad2d — occlusion-aware abnormal behaviour detection from monocular video", "oad2d"};
  app.set_version_flag("--version", std::string("oad2d ") + OAD2D_VERSION);
  app.require_subcommand(1);
  app.fallthrough();  // global flags may follow the subcommand name

  bool quiet = false, verbose = false, progress = false;
  std::optional<int> threads;
  app.add_flag("-q,--quiet", quiet, "Only print errors; no progress bars");
  app.add_flag("-v,--verbose", verbose, "Debug logging");
  app.add_flag("--progress", progress, "Draw progress bars even when stderr is not a terminal");
  app.add_option("--threads", threads,
                 "Threads to use (0: every core; default OAD2D_THREADS, else every core). Streaming "
                 "commands (pose, analyze, describe, ...) run each network on one thread and share "
                 "work between threads; training and evaluation run networks on all (docs/speed.md)");
  app.parse_complete_callback([&] {
    oad2d::configure_logging(quiet     ? oad2d::Verbosity::Quiet
                             : verbose ? oad2d::Verbosity::Verbose
                                       : oad2d::Verbosity::Normal);
    const oad2d::Workload workload = oad2d::cli::command_workload(app);
    if (workload == oad2d::Workload::Bulk) oad2d::keep_freed_memory();  // core/memory_policy.hpp
    const oad2d::ThreadPolicy policy = oad2d::thread_policy(threads, workload);
    oad2d::cli::wait_passively_if_threaded(policy, app, argv);  // may re-execute this program
    oad2d::nn::apply_thread_policy(policy);
    spdlog::debug("threads: {} ({}), {} intra-op per network", policy.threads, policy.source, policy.intra_op);
    if (quiet) oad2d::set_progress_enabled(false);
    else if (progress) oad2d::set_progress_enabled(true);
  });

  oad2d::cli::add_all_commands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message and a hint on stderr
    return 2;
  } catch (const oad2d::Error& e) {
    std::cerr << "oad2d: error: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "oad2d: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
