#pragma once
// LibTorch process set-up, behind a torch-free header so that the CLI's main() and torch-free
// modules can call it without paying for <torch/torch.h>.
//
// Debian's LibTorch starts with one intra-op thread; how many every network uses is decided
// by the thread policy (core/thread_policy.hpp: --threads, OAD2D_THREADS, the workload).
// configure_torch_threads() applies a count to LibTorch's intra-op pool and to OpenBLAS's own
// pool (which otherwise starts one worker per core and spins between calls), and warns (once)
// when libblas.so.3 is the reference BLAS.
#include "oad2d/core/thread_policy.hpp"

namespace oad2d::nn {

// Applies `threads` intra-op threads (≥ 1; ≤ 0: the streaming policy's, i.e. 1) and returns
// the count now in effect. Idempotent; call it from the main thread before the first network
// runs.
int configure_torch_threads(int threads = 0);
int torch_threads();
// configure_torch_threads(policy.intra_op), remembering the policy (`oad2d info`, and the
// workers of the streaming front end: policy_threads()).
int apply_thread_policy(const ThreadPolicy& policy);
// The policy last applied; before any, the streaming policy of OAD2D_THREADS / the cores.
ThreadPolicy applied_thread_policy();
// applied_thread_policy().threads: how many coarse workers a streaming stage may use.
int policy_threads();
// The policy's intra-op count for `workload` unless someone configured a count before: what
// libraries call at construction, so that a caller's --threads is kept.
int ensure_torch_threads(Workload workload = Workload::Streaming);
// OpenBLAS's thread count now (0 when the BLAS in use is not OpenBLAS).
int blas_threads();

}  // namespace oad2d::nn
