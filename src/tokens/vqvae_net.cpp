// VQ-VAE modules (contract: vqvae_net_torch.hpp, architecture: vqvae_config.hpp).
#include <cmath>

#include "oad2d/tokens/vqvae_net_torch.hpp"

namespace oad2d::tokens::detail {
namespace F = torch::nn::functional;
using torch::indexing::Slice;

// ---- quantiser maths ------------------------------------------------------------------------------

torch::Tensor nearest_code(const torch::Tensor& x, const torch::Tensor& codebook) {
  // ‖x‖² − 2 x·c + ‖c‖², one matmul instead of an (N, K, d) difference tensor.
  const auto d = x.pow(2).sum(1, true) - 2 * torch::matmul(x, codebook.t()) +
                 codebook.pow(2).sum(1).unsqueeze(0);
  return std::get<1>(d.min(1));
}

double perplexity_of_counts(const torch::Tensor& counts) {
  const double total = counts.sum().item<double>();
  if (total <= 0) return 0.0;
  const auto p = counts.to(torch::kDouble) / total;
  const double h = -(p * torch::log(p + 1e-10)).sum().item<double>();
  return std::exp(h);
}

std::pair<torch::Tensor, torch::Tensor> code_statistics(const torch::Tensor& x, const torch::Tensor& idx, std::int64_t k) {
  torch::NoGradGuard no_grad;
  const auto onehot = torch::zeros({k, x.size(0)}, x.options());
  onehot.scatter_(0, idx.view({1, -1}), 1.0);
  return {torch::matmul(onehot, x), onehot.sum(1)};  // (K, d), (K,)
}

torch::Tensor ema_update(torch::Tensor& codebook, torch::Tensor& code_sum, torch::Tensor& code_count,
                         const torch::Tensor& x, const torch::Tensor& idx, double decay, bool reset,
                         double threshold, const torch::Tensor& rand_rows) {
  const auto [batch_sum, batch_count] = code_statistics(x, idx, codebook.size(0));
  ema_apply(codebook, code_sum, code_count, batch_sum, batch_count, decay, reset, threshold, rand_rows);
  return batch_count;
}

void ema_apply(torch::Tensor& codebook, torch::Tensor& code_sum, torch::Tensor& code_count,
               const torch::Tensor& batch_sum, const torch::Tensor& batch_count, double decay, bool reset,
               double threshold, const torch::Tensor& rand_rows) {
  torch::NoGradGuard no_grad;
  code_sum.mul_(decay).add_(batch_sum, 1.0 - decay);
  code_count.mul_(decay).add_(batch_count, 1.0 - decay);
  const auto updated = code_sum / code_count.clamp_min(1e-12).unsqueeze(1);
  if (reset) {
    const auto alive = (code_count >= threshold).to(codebook.dtype()).unsqueeze(1);
    codebook.copy_(alive * updated + (1 - alive) * rand_rows);
  } else {
    codebook.copy_(updated);
  }
}

torch::Tensor random_rows(const torch::Tensor& x, std::int64_t k) {
  torch::NoGradGuard no_grad;
  auto out = x;
  if (x.size(0) < k) {
    const auto repeats = (k + x.size(0) - 1) / x.size(0);
    const double sd = 0.01 / std::sqrt(static_cast<double>(x.size(1)));
    out = x.repeat({repeats, 1});
    out = out + torch::randn_like(out) * sd;
  }
  return out.index_select(0, torch::randperm(out.size(0), torch::kLong).narrow(0, 0, k)).clone();
}

torch::Tensor random_rows_of_ranks(const torch::Tensor& x, std::int64_t k, const QuantizerRanks& ranks,
                                   torch::Tensor* extra, c10::optional<at::Generator> generator) {
  torch::NoGradGuard no_grad;
  const std::int64_t n = ranks.global_rows, d = x.size(1);
  // The draws of random_rows() on the whole batch, in its order: noise (when tiling), then the permutation.
  torch::Tensor noise, source;
  std::int64_t pool = n;
  if (n < k) {
    pool = (k + n - 1) / n * n;
    noise = torch::randn({pool, d}, generator, x.options()) * (0.01 / std::sqrt(static_cast<double>(d)));
  }
  const auto pick = torch::randperm(pool, generator, torch::kLong).narrow(0, 0, k);
  source = pick.remainder(n);  // row j of the tiled batch is row j mod n
  auto rows = torch::zeros({k, d}, x.options());
  const auto mine = (source >= ranks.first_row) & (source < ranks.first_row + x.size(0));
  const auto at = mine.nonzero().squeeze(1);
  rows.index_copy_(0, at, x.index_select(0, source.index_select(0, at) - ranks.first_row));
  if (extra) {
    auto both = torch::cat({rows, *extra}, 1);
    ranks.sum(both);
    rows = both.narrow(1, 0, d).contiguous();
    *extra = both.narrow(1, d, extra->size(1)).contiguous();
  } else {
    ranks.sum(rows);
  }
  if (noise.defined()) rows = rows + noise.index_select(0, pick);
  return rows;
}

torch::Tensor pad_to_multiple(const torch::Tensor& x, std::int64_t multiple) {
  const auto t = x.size(1);
  const auto padded = (t + multiple - 1) / multiple * multiple;
  if (padded == t) return x;
  const auto last = x.index({Slice(), Slice(t - 1, t), Slice()});
  return torch::cat({x, last.expand({x.size(0), padded - t, x.size(2)})}, 1);
}

// ---- network blocks ------------------------------------------------------------------------------

namespace {

torch::nn::Conv1d conv(int in, int out, int kernel, int stride = 1, int padding = 0, int dilation = 1) {
  return torch::nn::Conv1d(
      torch::nn::Conv1dOptions(in, out, kernel).stride(stride).padding(padding).dilation(dilation));
}

// `depth` residual blocks with dilations growth^(depth−1), …, growth^0 (T2M-GPT's
// reverse_dilation: the widest context first).
void add_resnet(torch::nn::Sequential& s, int width, int depth, int growth) {
  for (int i = depth - 1; i >= 0; --i) {
    int dil = 1;
    for (int j = 0; j < i; ++j) dil *= growth;
    s->push_back(ResBlock(width, dil));
  }
}

// Nearest-neighbour up-sampling by `factor` along time: (B, C, T) → (B, C, T·factor).
struct UpsampleImpl : torch::nn::Module {
  explicit UpsampleImpl(int factor) : factor(factor) {}
  torch::Tensor forward(const torch::Tensor& x) { return x.repeat_interleave(factor, 2); }
  int factor;
};
TORCH_MODULE(Upsample);

}  // namespace

ResBlockImpl::ResBlockImpl(int channels, int dilation)
    : conv1(register_module("conv1", conv(channels, channels, 3, 1, dilation, dilation))),
      conv2(register_module("conv2", conv(channels, channels, 1))) {}

torch::Tensor ResBlockImpl::forward(const torch::Tensor& x) {
  return x + conv2(torch::relu(conv1(torch::relu(x))));
}

EncoderImpl::EncoderImpl(const VqVaeConfig& c) {
  torch::nn::Sequential s;
  s->push_back(conv(c.input_dim, c.width, 3, 1, 1));
  s->push_back(torch::nn::ReLU());
  for (int i = 0; i < c.down_t; ++i) {
    s->push_back(conv(c.width, c.width, 2 * c.stride_t, c.stride_t, c.stride_t / 2));
    add_resnet(s, c.width, c.depth, c.dilation_growth);
  }
  s->push_back(conv(c.width, c.code_dim, 3, 1, 1));
  net = register_module("net", s);
}

torch::Tensor EncoderImpl::forward(const torch::Tensor& x) { return net->forward(x); }

DecoderImpl::DecoderImpl(const VqVaeConfig& c) {
  torch::nn::Sequential s;
  s->push_back(conv(c.code_dim, c.width, 3, 1, 1));
  s->push_back(torch::nn::ReLU());
  for (int i = 0; i < c.down_t; ++i) {
    add_resnet(s, c.width, c.depth, c.dilation_growth);
    s->push_back(Upsample(c.stride_t));
    s->push_back(conv(c.width, c.width, 3, 1, 1));
  }
  s->push_back(conv(c.width, c.width, 3, 1, 1));
  s->push_back(torch::nn::ReLU());
  s->push_back(conv(c.width, c.input_dim, 3, 1, 1));
  net = register_module("net", s);
}

torch::Tensor DecoderImpl::forward(const torch::Tensor& z) { return net->forward(z); }

// ---- quantiser -----------------------------------------------------------------------------------

QuantizerImpl::QuantizerImpl(const VqVaeConfig& c) : cfg(c) {
  const auto k = c.codebook_size, d = c.code_dim;
  if (c.quantizer == "plain")
    codebook = register_parameter("codebook", torch::zeros({k, d}));
  else
    codebook = register_buffer("codebook", torch::zeros({k, d}));
  code_sum = register_buffer("code_sum", torch::zeros({k, d}));
  code_count = register_buffer("code_count", torch::zeros({k}));
  initialized = register_buffer("initialized", torch::zeros({}, torch::kUInt8));
}

torch::Tensor QuantizerImpl::lookup(const torch::Tensor& indices) {
  const auto flat = codebook.index_select(0, indices.reshape({-1}));
  return flat.view({indices.size(0), indices.size(1), -1}).permute({0, 2, 1});
}

QuantizerOutput QuantizerImpl::forward(const torch::Tensor& z) {
  const auto b = z.size(0), len = z.size(2);
  const auto x = z.permute({0, 2, 1}).reshape({b * len, -1});  // (N, d)
  const bool ema = cfg.quantizer == "ema";
  const auto draw_rows = [&] {
    return ranks ? random_rows_of_ranks(x.detach(), cfg.codebook_size, *ranks) : random_rows(x.detach(), cfg.codebook_size);
  };
  if (is_training()) {
    torch::NoGradGuard no_grad;
    if (initialized.item<std::uint8_t>() == 0) {
      codebook.copy_(draw_rows());
      code_sum.copy_(codebook);
      code_count.fill_(1.0);
      initialized.fill_(1);
    } else if (!ema && cfg.reset_dead_codes) {
      // "plain": reset codes that went unused (EMA count) before this step uses them.
      const auto dead = (code_count < cfg.dead_code_threshold).to(x.dtype()).unsqueeze(1);
      const auto rows = draw_rows();
      codebook.copy_((1 - dead) * codebook + dead * rows);
      code_count.copy_(torch::where(code_count < cfg.dead_code_threshold, torch::ones_like(code_count), code_count));
    }
  }
  const auto idx = nearest_code(x.detach(), codebook.detach());
  const auto e = codebook.index_select(0, idx);  // (N, d); carries grad to a "plain" codebook
  QuantizerOutput out;
  out.commit_loss = F::mse_loss(x, e.detach());
  out.codebook_loss = ema ? torch::zeros({}, x.options()) : F::mse_loss(x.detach(), e);
  torch::Tensor counts;
  if (is_training()) {
    if (ema) {
      auto [batch_sum, batch_count] = code_statistics(x.detach(), idx, cfg.codebook_size);
      torch::Tensor rows = cfg.reset_dead_codes ? torch::Tensor() : torch::zeros_like(codebook);
      if (ranks) {
        // The whole batch's statistics and reset rows, in one exchange.
        auto stats = torch::cat({batch_sum, batch_count.unsqueeze(1)}, 1);
        if (cfg.reset_dead_codes)
          rows = random_rows_of_ranks(x.detach(), cfg.codebook_size, *ranks, &stats);
        else
          ranks->sum(stats);
        batch_sum = stats.narrow(1, 0, batch_sum.size(1));
        batch_count = stats.select(1, batch_sum.size(1)).contiguous();
      } else if (cfg.reset_dead_codes) {
        rows = random_rows(x.detach(), cfg.codebook_size);
      }
      ema_apply(codebook, code_sum, code_count, batch_sum, batch_count, cfg.ema_decay, cfg.reset_dead_codes,
                cfg.dead_code_threshold, rows);
      counts = batch_count;
    } else {
      torch::NoGradGuard no_grad;
      counts = torch::bincount(idx, {}, cfg.codebook_size).to(x.dtype());
      if (ranks) ranks->sum(counts);
      code_count.mul_(cfg.ema_decay).add_(counts, 1.0 - cfg.ema_decay);
    }
  } else {
    counts = torch::bincount(idx, {}, cfg.codebook_size).to(x.dtype());
  }
  out.perplexity = perplexity_of_counts(counts);
  const auto st = x + (e - x).detach();  // straight-through: value e, gradient identity to x
  out.quantized = st.view({b, len, -1}).permute({0, 2, 1});
  out.indices = idx.view({b, len});
  return out;
}

// ---- the whole model -----------------------------------------------------------------------------

VqVaeNetImpl::VqVaeNetImpl(const VqVaeConfig& c) : cfg(c) {
  c.validate();
  encoder = register_module("encoder", Encoder(c));
  quantizer = register_module("quantizer", Quantizer(c));
  decoder = register_module("decoder", Decoder(c));
  norm_mean = register_buffer("mean", torch::zeros({c.input_dim}));
  norm_std = register_buffer("std", torch::ones({c.input_dim}));
}

VqVaeOutput VqVaeNetImpl::forward(const torch::Tensor& x) {
  VqVaeOutput out;
  const auto z = encoder(x.permute({0, 2, 1}));
  out.q = quantizer(z);
  out.recon = decoder(out.q.quantized).permute({0, 2, 1});
  return out;
}

torch::Tensor VqVaeNetImpl::encode(const torch::Tensor& x) {
  const auto padded = pad_to_multiple(x, cfg.frames_per_token());
  const auto z = encoder(padded.permute({0, 2, 1}));
  const auto b = z.size(0), len = z.size(2);
  const auto flat = z.permute({0, 2, 1}).reshape({b * len, -1});
  return nearest_code(flat, quantizer->codebook.detach()).view({b, len});
}

torch::Tensor VqVaeNetImpl::decode(const torch::Tensor& indices) {
  return decoder(quantizer->lookup(indices)).permute({0, 2, 1});
}

DiscriminatorImpl::DiscriminatorImpl(int input_dim, int width) {
  torch::nn::Sequential s;
  s->push_back(conv(input_dim, width, 4, 2, 1));
  s->push_back(torch::nn::LeakyReLU(torch::nn::LeakyReLUOptions().negative_slope(0.2)));
  s->push_back(conv(width, width, 4, 2, 1));
  s->push_back(torch::nn::LeakyReLU(torch::nn::LeakyReLUOptions().negative_slope(0.2)));
  s->push_back(conv(width, 1, 3, 1, 1));
  net = register_module("net", s);
}

torch::Tensor DiscriminatorImpl::forward(const torch::Tensor& x) { return net->forward(x); }

}  // namespace oad2d::tokens::detail
