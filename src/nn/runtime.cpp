#include "oad2d/nn/runtime.hpp"

#include <dlfcn.h>

#include <atomic>
#include <mutex>

#include <ATen/Parallel.h>

#include "oad2d/core/runtime.hpp"

namespace oad2d::nn {
namespace {

std::atomic<bool> g_configured{false};
std::mutex g_policy_mutex;
bool g_policy_applied = false;
ThreadPolicy g_policy;

// OpenBLAS (libopenblas0-pthread behind libblas.so.3) keeps a pool of its own, one worker per
// core, that ATen's matmuls use whatever LibTorch's thread count is. It is looked up by name
// because we link the generic libblas.so.3, which may be another BLAS without these symbols.
using SetThreads = void (*)(int);
using GetThreads = int (*)();

SetThreads openblas_set() { return reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")); }
GetThreads openblas_get() { return reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads")); }

}  // namespace

int configure_torch_threads(int threads) {
  static std::once_flag blas_checked;
  std::call_once(blas_checked, [] { warn_if_reference_blas(); });
  const int n = threads > 0 ? threads : thread_policy(std::nullopt, Workload::Streaming).intra_op;
  if (at::get_num_threads() != n) at::set_num_threads(n);
  if (SetThreads set = openblas_set()) set(n);
  g_configured = true;
  return at::get_num_threads();
}

int apply_thread_policy(const ThreadPolicy& policy) {
  const int n = configure_torch_threads(policy.intra_op);
  std::lock_guard<std::mutex> lock(g_policy_mutex);
  g_policy = policy;
  g_policy.intra_op = n;
  g_policy_applied = true;
  return n;
}

ThreadPolicy applied_thread_policy() {
  {
    std::lock_guard<std::mutex> lock(g_policy_mutex);
    if (g_policy_applied) return g_policy;
  }
  ThreadPolicy p = thread_policy(std::nullopt, Workload::Streaming);
  p.intra_op = at::get_num_threads();
  return p;
}

int policy_threads() { return applied_thread_policy().threads; }

int ensure_torch_threads(Workload workload) {
  return g_configured ? at::get_num_threads()
                      : configure_torch_threads(thread_policy(std::nullopt, workload).intra_op);
}

int torch_threads() { return at::get_num_threads(); }

int blas_threads() {
  GetThreads get = openblas_get();
  return get ? get() : 0;
}

}  // namespace oad2d::nn
