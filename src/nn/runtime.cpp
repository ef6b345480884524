#include "oad2d/nn/runtime.hpp"

#include <atomic>
#include <mutex>

#include <ATen/Parallel.h>

#include "oad2d/core/runtime.hpp"

namespace oad2d::nn {
namespace {
std::atomic<bool> g_configured{false};
}  // namespace

int configure_torch_threads(int threads) {
  static std::once_flag blas_checked;
  std::call_once(blas_checked, [] { warn_if_reference_blas(); });
  const int n = threads > 0 ? threads : hardware_threads();
  if (at::get_num_threads() != n) at::set_num_threads(n);
  g_configured = true;
  return at::get_num_threads();
}

int ensure_torch_threads() {
  return g_configured ? at::get_num_threads() : configure_torch_threads();
}

int torch_threads() { return at::get_num_threads(); }

}  // namespace oad2d::nn
