#pragma once
// Private (torch): the visual classifier's network and the tensors it takes, shared by the
// classifier (detect/visual_classifier.cpp) and its trainer (train/visual_classifier_train.cpp).
// Not installed; include only from those two files.
#include <torch/torch.h>

#include <string>
#include <utility>
#include <vector>

#include "oad2d/detect/visual_classifier.hpp"
#include "oad2d/motion/humanml3d_features.hpp"

namespace oad2d::detect {
namespace visual_net {

struct ResBlockImpl : torch::nn::Module {
  torch::nn::Conv1d conv{nullptr};
  ResBlockImpl(int width, int kernel, int dilation) {
    conv = register_module("conv", torch::nn::Conv1d(torch::nn::Conv1dOptions(width, width, kernel)
                                                          .padding(kernel / 2 * dilation)
                                                          .dilation(dilation)));
  }
  torch::Tensor forward(const torch::Tensor& x) { return x + torch::relu(conv->forward(x)); }
};
TORCH_MODULE(ResBlock);

struct NetImpl : torch::nn::Module {
  torch::Tensor mean, std, keep;
  torch::nn::Conv1d input{nullptr};
  torch::nn::ModuleList blocks;
  torch::nn::Dropout drop{nullptr};
  torch::nn::Linear head{nullptr};
  NetImpl(const VisualClassifierConfig& c, int classes) {
    mean = register_buffer("mean", torch::zeros({motion::kFeatureDim}));
    std = register_buffer("std", torch::ones({motion::kFeatureDim}));
    // 1 for the feature columns the network sees (rot_data is dropped unless use_rotations).
    keep = register_buffer("keep", torch::ones({motion::kFeatureDim}));
    if (!c.use_rotations) keep.narrow(0, motion::feature_layout::kRot, 126).zero_();
    input = register_module("input", torch::nn::Conv1d(torch::nn::Conv1dOptions(motion::kFeatureDim, c.width, c.kernel)
                                                            .padding(c.kernel / 2)));
    blocks = register_module("blocks", torch::nn::ModuleList());
    for (int i = 1; i < c.layers; ++i) blocks->push_back(ResBlock(c.width, c.kernel, 1 << i));
    drop = register_module("drop", torch::nn::Dropout(c.dropout));
    head = register_module("head", torch::nn::Linear(2 * c.width, classes));
  }
  // x: (B, L, 263) raw features, mask: (B, L) 1 for valid rows.
  torch::Tensor forward(const torch::Tensor& x_raw, const torch::Tensor& mask) {
    auto x = ((x_raw - mean) / std * keep).transpose(1, 2);  // (B, 263, L)
    const auto m = mask.unsqueeze(1);                // (B, 1, L)
    x = torch::relu(input->forward(x * m)) * m;
    for (auto& b : *blocks) x = b->as<ResBlock>()->forward(x) * m;
    const auto n = m.sum(2).clamp_min(1);
    const auto avg = x.sum(2) / n;
    const auto mx = (x + (m - 1) * 1e4).amax(2);
    return head->forward(drop->forward(torch::cat({avg, mx}, 1)));
  }
};
TORCH_MODULE(Net);

// Pads windows to the longest (and to at least `min_length` rows): (B, L, 263) and mask (B, L).
std::pair<torch::Tensor, torch::Tensor> batch_of(const std::vector<torch::Tensor>& windows, std::int64_t min_length = 0);
// (T, 263) features as a float tensor (a copy); InputError for another shape.
torch::Tensor to_tensor(const motion::Features& f);
// The network's logits over windows, 64 at a time, without gradients.
torch::Tensor logits_of(Net& net, const std::vector<torch::Tensor>& xs);

}  // namespace visual_net

struct VisualClassifier::Impl {
  VisualClassifierConfig config;
  std::vector<std::string> classes;
  double temperature = 1.0;
  visual_net::Net net{nullptr};
};


}  // namespace oad2d::detect
