#pragma once
// Internal to src/trajectory (and its tests): the trajectory CVAE as LibTorch modules. Includes
// torch — never include it from a public header. Layouts: x (B, T, 126) normalised pose
// features, y (B, T, 11) normalised ego-centric targets, z (B, latent).
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "oad2d/trajectory/trajectory.hpp"

namespace oad2d::trajectory::detail {

struct Gaussian {
  torch::Tensor mu, logvar;  // (B, latent)
};

// KL(q ‖ p) of diagonal Gaussians, summed over the latent, averaged over the batch.
torch::Tensor kl_divergence(const Gaussian& q, const Gaussian& p);

struct CvaeOutput {
  torch::Tensor y;  // (B, T, 11) normalised prediction
  Gaussian q, p;
};

struct TrajectoryNetImpl : torch::nn::Module {
  explicit TrajectoryNetImpl(const TrajectoryConfig& c);
  torch::Tensor context(const torch::Tensor& x);                   // (B,T,2H)
  Gaussian encode(const torch::Tensor& ctx, const torch::Tensor& y);  // q(z | y, ctx)
  Gaussian prior(const torch::Tensor& ctx);                        // p(z | ctx)
  torch::Tensor decode(const torch::Tensor& ctx, const torch::Tensor& z);  // (B,T,11)
  // Training pass: z ~ q (reparameterised) with standard-normal `eps` (B, latent), drawn here
  // when not given (data-parallel ranks pass their rows of the global batch's draw).
  CvaeOutput forward(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& eps = {});
  // Inference: z = prior mean, or a sample when `sample`.
  torch::Tensor infer(const torch::Tensor& x, bool sample);

  TrajectoryConfig cfg;
  torch::nn::Linear in_proj{nullptr};
  torch::nn::GRU ctx_gru{nullptr}, enc_gru{nullptr};
  torch::nn::Linear enc_out{nullptr}, prior1{nullptr}, prior2{nullptr};
  torch::nn::Linear dec1{nullptr}, dec2{nullptr}, dec3{nullptr};
  // Normalisation (saved with the weights): features and targets.
  torch::Tensor in_mean, in_std, out_mean, out_std;
};
TORCH_MODULE(TrajectoryNet);

}  // namespace oad2d::trajectory::detail

namespace oad2d::trajectory {

struct TrajectoryModel::Impl {
  detail::TrajectoryNet net{nullptr};
  nlohmann::json meta;
};

}  // namespace oad2d::trajectory
