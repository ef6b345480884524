#pragma once
// How freed memory is kept, per kind of work (core/thread_policy.hpp's Workload).
//
// Bulk work (training, corpus evaluation) allocates and frees tensors of the same large sizes
// every step. glibc serves blocks above its mmap threshold (128 KiB, adapting up to 32 MiB)
// with fresh mmap()s and unmaps them when freed, so every step pays a page fault per 4 KiB of
// memory it had a moment ago; where page faults are slow (this machine: ~9 µs each, a 5.5 MB
// tensor's first touch ≈ 12 ms) that is a large share of a step. keep_freed_memory() raises
// the mmap threshold to 32 MiB (glibc's largest) and the trim threshold to 1 GiB, so freed blocks stay in the
// heap and the next step reuses them (measured in docs/speed.md: the VQ-VAE training step
// 73 → 67 ms in one process and 90 → 54 ms on two ranks). The cost is that the process keeps
// its peak heap until it exits: right for a job that runs to an end, wrong for a long-running
// stream, so streaming commands (analyze, watch, ...) keep glibc's defaults.
namespace oad2d {

// Applies the above (glibc's mallopt); a no-op elsewhere. Call once, early, from main().
void keep_freed_memory();

}  // namespace oad2d
