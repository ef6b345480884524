#pragma once
// Intra-op threads of the benchmarks' networks: OAD2D_BENCH_THREADS, else 1 — what the
// streaming commands use (core/thread_policy.hpp). Training steps are bulk work: run them with
// OAD2D_BENCH_THREADS=<cores> to see what `train-*` gets by default.
#include <cstdlib>

namespace oad2d::bench {

inline int intra_op_threads() {
  const char* v = std::getenv("OAD2D_BENCH_THREADS");
  const int n = v ? std::atoi(v) : 0;
  return n > 0 ? n : 1;
}

}  // namespace oad2d::bench
