#pragma once
// LibTorch process set-up, behind a torch-free header so that the CLI's main() and torch-free
// modules can call it without paying for <torch/torch.h>.
//
// Debian's LibTorch starts with one intra-op thread, and 1×1 convolutions then take a slow
// path; configure_torch_threads() sets intra-op threads to the core count (or `threads` > 0)
// and warns (once) when libblas.so.3 is the reference BLAS.
namespace oad2d::nn {

// Returns the thread count now in effect. Idempotent; safe to call from any thread before
// the first network runs.
int configure_torch_threads(int threads = 0);
int torch_threads();
// configure_torch_threads() unless it was called before (by anyone): what libraries call at
// construction, so that a caller's explicit count (--threads) is kept.
int ensure_torch_threads();

}  // namespace oad2d::nn
