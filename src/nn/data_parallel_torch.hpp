#pragma once
// Data-parallel training steps over a ProcessGroup (nn/distributed.hpp). Private header: the
// trainers' .cpp files include it (they include <torch/torch.h> anyway).
//
// The scheme makes a run on N ranks compute what one process computes with the same global
// batch: every rank draws the same data plan from the same seed, takes its shard_of() of each
// global batch, and weights its loss gradient by (its share of the loss's denominator) before
// the sum over ranks, so the summed gradient is the gradient of the global batch's mean loss.
// Gradient clipping and the optimiser then run on identical gradients on every rank, and the
// weights stay identical without being sent. What still differs from one process is the order
// of float additions (≈ 1e-7 relative per step).
#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "oad2d/nn/distributed.hpp"

namespace oad2d::nn {

// Bytes per bucket of flattened gradients sent in one allreduce (PyTorch DDP's default size).
inline constexpr std::int64_t kGradientBucketBytes = 25 << 20;

// grad ← Σ_ranks weight_r · grad_r for every parameter, in buckets of kGradientBucketBytes,
// all buckets in flight at once. A parameter whose gradient is undefined on every rank stays
// undefined (the optimiser skips it, as it would in one process); one undefined on some ranks
// only counts as zero there. Returns the bytes this rank sent (for docs/distributed.md).
std::int64_t allreduce_gradients(ProcessGroup& group, const std::vector<torch::Tensor>& params, double weight);

// t ← Σ_ranks t, in place (any dtype Gloo sums).
void allreduce_sum(ProcessGroup& group, torch::Tensor& t);

// Every parameter and buffer of `module` set to rank `root`'s values.
void broadcast_module(ProcessGroup& group, torch::nn::Module& module, int root = 0);

// The metrics of one step as the whole batch's: Σ_ranks weight_r · value_r (the same keys on
// every rank).
std::map<std::string, double> reduce_metrics(ProcessGroup& group, const std::map<std::string, double>& local,
                                             double weight);

}  // namespace oad2d::nn
