#pragma once
// How many threads the networks get: one policy for every command, decided here.
//
// Two kinds of work, measured on the 2-core development machine (docs/speed.md):
//   Streaming  one frame, one crop, one window at a time (pose, analyze, describe, detect,
//              tokenize, ...). Every network runs with ONE intra-op thread: a second one buys
//              nothing idle (oad2d pose on a 150-frame 320×240 clip: 4.51 s with 2 against
//              4.35 s with 1) and costs 1.8× under load (8.5 s against 4.75 s beside one busy
//              process): LibTorch forks and joins its OpenMP team around every operator, a
//              join waits for the slowest thread, and a thread that shares its core with
//              another process is slow. The `threads` are used instead as coarse workers that
//              share a frame's people (TaskPool, PoseLandmarkModelOptions::workers: one small
//              batch of crops each, tens of milliseconds) and by the pipeline's own stages
//              (decoding and flow, front end, back end). Default: every core.
//   Bulk       training and corpus evaluation, big batches (train-*, eval-*, synth-motion):
//              intra-op threads pay there when the cores are free (VQ-VAE training step 1.30×,
//              M2T training step 1.1× with 2 threads) but not when another process holds one
//              (the M2T step: 204 ms with 2 against 131 ms with 1). Default: the cores that
//              are idle when the command starts (sampled over 0.2 s from /proc/stat), all of
//              them intra-op.
// With one intra-op thread LibTorch opens no OpenMP team and OpenBLAS no worker, so nothing
// spins; with more, OMP_WAIT_POLICY=passive (read by libgomp when it loads, so it must be in
// the environment before the program starts: the CLI re-executes itself to set it) makes idle
// workers sleep instead of spinning.
//
// Precedence: the command's --threads, then OAD2D_THREADS, then the default (every core for
// streaming, the idle cores for bulk). 0 (from either) means every core.
#include <optional>
#include <string>

namespace oad2d {

enum class Workload { Streaming, Bulk };

struct ThreadPolicy {
  int threads = 1;     // threads the command may keep busy (≥ 1)
  int intra_op = 1;    // LibTorch intra-op threads of every network: 1 (streaming) or `threads`
  std::string source;  // "--threads", "OAD2D_THREADS", "default" or "default (K idle cores of N)"
};

inline constexpr const char* kThreadsEnv = "OAD2D_THREADS";
// Set by the CLI for the copy of itself it re-executes (see wait_passively_if_threaded): the
// bulk default the parent already sampled, so that both decide the same.
inline constexpr const char* kDecidedThreadsEnv = "OAD2D_DECIDED_BULK_THREADS";

// `flag`: the --threads value when given. `env`: OAD2D_THREADS's value or nullptr; a value
// that is not a whole number ≥ 0 is a UsageError naming the variable. `cores` ≥ 1;
// `idle_cores`: how many are idle now (the bulk default; clamped to [1, cores]).
ThreadPolicy resolve_thread_policy(std::optional<int> flag, const char* env, Workload workload, int cores,
                                   int idle_cores);

// The same with this process's environment, hardware_threads() and, for a bulk default only,
// idle_cores_now().
ThreadPolicy thread_policy(std::optional<int> flag, Workload workload);

// Cores idle over the next `sample_s` seconds (from /proc/stat's aggregate line, rounded to
// the nearest whole core); hardware_threads() when /proc/stat cannot be read.
int idle_cores_now(double sample_s = 0.2);

const char* workload_name(Workload w);

}  // namespace oad2d
