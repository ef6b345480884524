// TfliteExecutor, one operator at a time: hand-built models (tflite_builder.hpp) against
// expectations computed here independently — LibTorch NCHW ops with explicit padding, or
// plain loops straight from TensorFlow's definitions (SAME split, half-pixel resize, DCR
// depth-to-space, TFLite sparsity). Also: folding/fusion counts, liveness under in-place
// reuse, and the errors for unsupported ops, bad shapes and bad inputs.
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include "oad2d/core/error.hpp"
#include "oad2d/vision/tflite_executor.hpp"
#include "oad2d/vision/tflite_executor_torch.hpp"
#include "oad2d/vision/tflite_model.hpp"
#include "oad2d/vision/tflite_ops_torch.hpp"
#include "vision/tflite_builder.hpp"

namespace vi = oad2d::vision;
namespace op = vi::tflite_op;
namespace opt = vi::tflite_options;
using oad2d::test::TfliteBuilder;

namespace {

constexpr std::int8_t kSame = 0, kValid = 1, kRelu = 1, kRelu6 = 3;

std::vector<float> random_values(std::size_t n, unsigned seed, float lo = -1, float hi = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

std::size_t numel(const std::vector<std::int32_t>& s) {
  std::size_t n = 1;
  for (auto d : s) n *= std::size_t(d);
  return n;
}

at::Tensor tensor_of(const std::vector<float>& v, const std::vector<std::int32_t>& shape) {
  std::vector<std::int64_t> s(shape.begin(), shape.end());
  return at::tensor(at::ArrayRef<float>(v)).reshape(s);
}

oad2d::Array array_of(const std::vector<float>& v, const std::vector<std::int32_t>& shape) {
  return oad2d::Array::from<float>(std::vector<std::int64_t>(shape.begin(), shape.end()), v);
}

at::Tensor tensor_of(const oad2d::Array& a) {
  return at::tensor(at::ArrayRef<float>(a.data<float>(), std::size_t(a.size()))).reshape(a.shape());
}

std::vector<at::Tensor> run(const std::string& bytes, const std::vector<oad2d::Array>& in) {
  const auto model = vi::TfliteModel::parse(bytes, "test.tflite");
  vi::TfliteExecutor exec(model);
  std::vector<at::Tensor> out;
  for (const auto& a : exec.run(in)) out.push_back(tensor_of(a));
  return out;
}

double max_diff(const at::Tensor& a, const at::Tensor& b) {
  EXPECT_EQ(a.sizes(), b.sizes());
  if (a.sizes() != b.sizes()) return 1e9;
  return (a.to(at::kDouble) - b.to(at::kDouble)).abs().max().item<double>();
}

at::Tensor nhwc_to_nchw(const at::Tensor& t) { return t.permute({0, 3, 1, 2}); }
at::Tensor nchw_to_nhwc(const at::Tensor& t) { return t.permute({0, 2, 3, 1}).contiguous(); }

// Reference convolution: TFLite layouts in, explicit (top, bottom, left, right) zero padding.
at::Tensor reference_conv(const at::Tensor& x_nhwc, const at::Tensor& w_ohwi, const at::Tensor& bias,
                          std::array<std::int64_t, 4> pad, std::int64_t stride, std::int64_t dilation = 1,
                          std::int64_t groups = 1, bool depthwise = false) {
  at::Tensor x = at::constant_pad_nd(nhwc_to_nchw(x_nhwc), {pad[2], pad[3], pad[0], pad[1]}, 0);
  at::Tensor w = depthwise ? w_ohwi.permute({3, 0, 1, 2}) : w_ohwi.permute({0, 3, 1, 2});
  return nchw_to_nhwc(at::conv2d(x, w.contiguous(), bias, at::IntArrayRef{stride, stride}, at::IntArrayRef{0, 0},
                                 at::IntArrayRef{dilation, dilation}, groups));
}

}  // namespace

// ---- convolutions ---------------------------------------------------------------------------

TEST(TfliteOps, Conv2dSamePaddingPutsTheOddPixelBottomRight) {
  // H = 5, W = 6, 3×3, stride 2: SAME gives out 3×3; H pads 1/1, W pads 0/1 (TF's split).
  const std::vector<std::int32_t> xs{1, 5, 6, 3}, ws{4, 3, 3, 3}, ys{1, 3, 3, 4};
  const auto xv = random_values(numel(xs), 1), wv = random_values(numel(ws), 2), bv = random_values(4, 3);
  TfliteBuilder b;
  const int x = b.tensor("x", xs), w = b.constant("w", ws, wv), bias = b.constant("b", {4}, bv), y = b.tensor("y", ys);
  b.op(op::CONV_2D, {x, w, bias}, {y}, opt::Conv2D, oad2d::test::conv_options(kSame, 2, 2, kRelu6));
  const auto out = run(b.finish({x}, {y}), {array_of(xv, xs)});
  const at::Tensor X = tensor_of(xv, xs), W = tensor_of(wv, ws), B = tensor_of(bv, {4});
  const at::Tensor expected = reference_conv(X, W, B, {1, 1, 0, 1}, 2).clamp(0, 6);
  EXPECT_LT(max_diff(out[0], expected), 1e-5);
  // ATen's symmetric padding would put the extra column on the left: a different answer.
  const at::Tensor symmetric = reference_conv(X, W, B, {1, 1, 1, 0}, 2).clamp(0, 6);
  EXPECT_GT(max_diff(out[0], symmetric), 1e-2);
}

TEST(TfliteOps, Conv2dValidWithDilationAndGroups) {
  // Grouped conv: input channels 4, filter input channels 2 → 2 groups; dilation 2, VALID.
  const std::vector<std::int32_t> xs{1, 7, 8, 4}, ws{6, 3, 3, 2}, ys{1, 3, 4, 6};
  const auto xv = random_values(numel(xs), 4), wv = random_values(numel(ws), 5);
  TfliteBuilder b;
  const int x = b.tensor("x", xs), w = b.constant("w", ws, wv), y = b.tensor("y", ys);
  b.op(op::CONV_2D, {x, w, -1}, {y}, opt::Conv2D, oad2d::test::conv_options(kValid, 1, 1, 0, 2, 2));
  const auto out = run(b.finish({x}, {y}), {array_of(xv, xs)});
  const at::Tensor expected = reference_conv(tensor_of(xv, xs), tensor_of(wv, ws), {}, {0, 0, 0, 0}, 1, 2, 2);
  EXPECT_LT(max_diff(out[0], expected), 1e-5);
}

TEST(TfliteOps, DepthwiseWithMultiplier) {
  // 3 input channels × multiplier 2; output channel c·2 + m uses input channel c.
  const std::vector<std::int32_t> xs{1, 6, 5, 3}, ws{1, 3, 3, 6}, ys{1, 3, 3, 6};
  const auto xv = random_values(numel(xs), 6), wv = random_values(numel(ws), 7), bv = random_values(6, 8);
  TfliteBuilder b;
  const int x = b.tensor("x", xs), w = b.constant("w", ws, wv), bias = b.constant("b", {6}, bv), y = b.tensor("y", ys);
  b.op(op::DEPTHWISE_CONV_2D, {x, w, bias}, {y}, opt::DepthwiseConv2D, oad2d::test::depthwise_options(kSame, 2, 2, 2, kRelu));
  const auto out = run(b.finish({x}, {y}), {array_of(xv, xs)});
  // SAME, stride 2: H 6 → 3, pads 0/1; W 5 → 3, pads 1/1.
  const at::Tensor expected =
      reference_conv(tensor_of(xv, xs), tensor_of(wv, ws), tensor_of(bv, {6}), {0, 1, 1, 1}, 2, 1, 3, true).relu();
  EXPECT_LT(max_diff(out[0], expected), 1e-5);
}

TEST(TfliteOps, PadIsFusedIntoTheFollowingConvolution) {
  const std::vector<std::int32_t> xs{1, 8, 8, 4}, ws{1, 3, 3, 4}, ys{1, 5, 4, 4};
  const auto xv = random_values(numel(xs), 9), wv = random_values(numel(ws), 10);
  TfliteBuilder b;
  const int x = b.tensor("x", xs), pads = b.constant_i32("pads", {4, 2}, {0, 0, 1, 2, 0, 1, 0, 0});
  const int p = b.tensor("padded", {1, 11, 9, 4}), w = b.constant("w", ws, wv), y = b.tensor("y", ys);
  b.op(op::PAD, {x, pads}, {p});
  b.op(op::DEPTHWISE_CONV_2D, {p, w, -1}, {y}, opt::DepthwiseConv2D, oad2d::test::depthwise_options(kValid, 2, 2, 1));
  const auto model = vi::TfliteModel::parse(b.finish({x}, {y}), "pad.tflite");
  vi::TfliteExecutor exec(model);
  EXPECT_EQ(exec.num_fused(), 1u);
  EXPECT_EQ(exec.num_steps(), 1u);
  const at::Tensor out = tensor_of(exec.run({array_of(xv, xs)})[0]);
  const at::Tensor expected = reference_conv(tensor_of(xv, xs), tensor_of(wv, ws), {}, {1, 2, 0, 1}, 2, 1, 4, true);
  EXPECT_LT(max_diff(out, expected), 1e-5);
}

// ---- pooling, element-wise ------------------------------------------------------------------

TEST(TfliteOps, MaxPoolSameIgnoresPadding) {
  // All values negative: zero padding would win the max, TF's SAME padding never does.
  const std::vector<std::int32_t> xs{1, 5, 5, 2}, ys{1, 3, 3, 2};
  const auto xv = random_values(numel(xs), 11, -2.0f, -1.0f);
  TfliteBuilder b;
  const int x = b.tensor("x", xs), y = b.tensor("y", ys);
  b.op(op::MAX_POOL_2D, {x}, {y}, opt::Pool2D, oad2d::test::pool_options(kSame, 2, 2));
  const auto out = run(b.finish({x}, {y}), {array_of(xv, xs)});
  // SAME, 2×2 stride 2 on 5: out 3, pad 0 before / 1 after → window rows {2i, 2i+1} ∩ [0, 5).
  at::Tensor expected = at::empty({1, 3, 3, 2});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int c = 0; c < 2; ++c) {
        float m = -1e30f;
        for (int r = 2 * i; r < std::min(2 * i + 2, 5); ++r)
          for (int s = 2 * j; s < std::min(2 * j + 2, 5); ++s) m = std::max(m, xv[std::size_t((r * 5 + s) * 2 + c)]);
        expected[0][i][j][c] = m;
      }
  EXPECT_LT(max_diff(out[0], expected), 1e-7);
  EXPECT_LT(out[0].max().item<float>(), -0.5f);
}

TEST(TfliteOps, AddBroadcastsAndKeepsValuesReadLater) {
  // a = x + k (k: per-channel constant, RELU); c = a + (a + x): a is read after the first
  // consumer, so that consumer must not overwrite it in place.
  const std::vector<std::int32_t> xs{1, 3, 4, 5};
  const auto xv = random_values(numel(xs), 12), kv = random_values(5, 13);
  TfliteBuilder b;
  const int x = b.tensor("x", xs), k = b.constant("k", {5}, kv);
  const int a = b.tensor("a", xs), t = b.tensor("t", xs), c = b.tensor("c", xs);
  b.op(op::ADD, {x, k}, {a}, opt::Add, oad2d::test::activation_options(kRelu));
  b.op(op::ADD, {a, x}, {t}, opt::Add, oad2d::test::activation_options(0));
  b.op(op::ADD, {a, t}, {c}, opt::Add, oad2d::test::activation_options(0));
  const auto out = run(b.finish({x}, {c}), {array_of(xv, xs)});
  const at::Tensor X = tensor_of(xv, xs);
  const at::Tensor A = (X + tensor_of(kv, {5})).relu();
  EXPECT_LT(max_diff(out[0], A + (A + X)), 1e-6);
}

TEST(TfliteOps, LogisticReluRelu6) {
  const std::vector<std::int32_t> xs{1, 2, 3, 4};
  const auto xv = random_values(numel(xs), 14, -8, 8);
  TfliteBuilder b;
  const int x = b.tensor("x", xs), s = b.tensor("s", xs), r = b.tensor("r", xs), r6 = b.tensor("r6", xs);
  b.op(op::LOGISTIC, {x}, {s});
  b.op(op::RELU, {x}, {r});
  b.op(op::RELU6, {x}, {r6});
  const auto out = run(b.finish({x}, {s, r, r6}), {array_of(xv, xs)});
  const at::Tensor X = tensor_of(xv, xs);
  EXPECT_LT(max_diff(out[0], 1 / (1 + (-X).exp())), 1e-6);
  EXPECT_LE(max_diff(out[1], X.clamp_min(0)), 0.0);
  EXPECT_LT(max_diff(out[2], X.clamp(0, 6)), 1e-7);
}

// ---- shape operators ------------------------------------------------------------------------

TEST(TfliteOps, PadAndReshapeKeepNhwcOrder) {
  const std::vector<std::int32_t> xs{1, 2, 3, 2};
  std::vector<float> xv(numel(xs));
  for (std::size_t i = 0; i < xv.size(); ++i) xv[i] = float(i + 1);
  TfliteBuilder b;
  const int x = b.tensor("x", xs), pads = b.constant_i32("pads", {4, 2}, {0, 0, 1, 0, 0, 2, 1, 0});
  const int p = b.tensor("p", {1, 3, 5, 3}), shape = b.constant_i32("shape", {2}, {1, -1}), r = b.tensor("r", {1, 45});
  b.op(op::PAD, {x, pads}, {p});
  b.op(op::RESHAPE, {p, shape}, {r});
  const auto out = run(b.finish({x}, {r, p}), {array_of(xv, xs)});
  at::Tensor expected = at::zeros({1, 3, 5, 3});
  expected.narrow(1, 1, 2).narrow(2, 0, 3).narrow(3, 1, 2).copy_(tensor_of(xv, xs));
  EXPECT_LE(max_diff(out[1], expected), 0.0);
  EXPECT_LE(max_diff(out[0], expected.reshape({1, 45})), 0.0);  // row-major NHWC flattening
}

TEST(TfliteOps, ConcatenationOnEveryAxis) {
  const std::vector<std::int32_t> as{1, 2, 3, 4};
  const auto av = random_values(numel(as), 15);
  for (int axis : {1, 2, 3, -1}) {
    std::vector<std::int32_t> bs = as, ys = as;
    const int ax = axis < 0 ? axis + 4 : axis;
    bs[std::size_t(ax)] = 2;
    ys[std::size_t(ax)] += 2;
    const auto bv = random_values(numel(bs), 16);
    TfliteBuilder b;
    const int x = b.tensor("a", as), c = b.constant("b", bs, bv), y = b.tensor("y", ys);
    b.op(op::CONCATENATION, {x, c}, {y}, opt::Concatenation, oad2d::test::concat_options(axis));
    const auto out = run(b.finish({x}, {y}), {array_of(av, as)});
    EXPECT_LE(max_diff(out[0], at::cat({tensor_of(av, as), tensor_of(bv, bs)}, ax)), 0.0) << "axis " << axis;
  }
  // Rank 3, as in the detector's box outputs.
  const auto p = random_values(2 * 3 * 4, 17), q = random_values(2 * 5 * 4, 18);
  TfliteBuilder b;
  const int x = b.tensor("p", {2, 3, 4}), y = b.tensor("q", {2, 5, 4}), z = b.tensor("z", {2, 8, 4});
  b.op(op::CONCATENATION, {x, y}, {z}, opt::Concatenation, oad2d::test::concat_options(1));
  const auto out = run(b.finish({x, y}, {z}), {array_of(p, {2, 3, 4}), array_of(q, {2, 5, 4})});
  EXPECT_LE(max_diff(out[0], at::cat({tensor_of(p, {2, 3, 4}), tensor_of(q, {2, 5, 4})}, 1)), 0.0);
}

TEST(TfliteOps, DepthToSpaceUsesDcrOrder) {
  // out[n, h·b + i, w·b + j, c] = in[n, h, w, (i·b + j)·C_out + c]
  const int B = 2, H = 2, W = 3, Co = 3, C = B * B * Co;
  std::vector<float> xv(std::size_t(H * W * C));
  for (std::size_t i = 0; i < xv.size(); ++i) xv[i] = float(i);
  TfliteBuilder b;
  const int x = b.tensor("x", {1, H, W, C}), y = b.tensor("y", {1, H * B, W * B, Co});
  b.op(op::DEPTH_TO_SPACE, {x}, {y}, opt::DepthToSpace, oad2d::test::block_options(B));
  const auto out = run(b.finish({x}, {y}), {array_of(xv, {1, H, W, C})});
  at::Tensor expected = at::empty({1, H * B, W * B, Co});
  for (int h = 0; h < H; ++h)
    for (int w = 0; w < W; ++w)
      for (int i = 0; i < B; ++i)
        for (int j = 0; j < B; ++j)
          for (int c = 0; c < Co; ++c) expected[0][h * B + i][w * B + j][c] = xv[std::size_t((h * W + w) * C + (i * B + j) * Co + c)];
  EXPECT_LE(max_diff(out[0], expected), 0.0);
  // pixel_shuffle (CRD: channel c·b² + i·b + j) is a different permutation.
  const at::Tensor crd = nchw_to_nhwc(at::pixel_shuffle(nhwc_to_nchw(tensor_of(xv, {1, H, W, C})), B));
  EXPECT_GT(max_diff(out[0], crd), 0.5);
}

// ---- resize ---------------------------------------------------------------------------------

namespace {
// TensorFlow's ResizeBilinear for one NHWC tensor, straight from its definition (double math).
at::Tensor tf_resize(const std::vector<float>& x, int H, int W, int C, int oh, int ow, bool align, bool half) {
  auto src = [&](int o, int in, int out) {
    const double scale = (align && out > 1) ? double(in - 1) / (out - 1) : double(in) / out;
    return half ? std::max(0.0, (o + 0.5) * scale - 0.5) : o * scale;
  };
  at::Tensor y = at::empty({1, oh, ow, C});
  auto at_ = [&](int r, int c, int k) { return double(x[std::size_t((r * W + c) * C + k)]); };
  for (int r = 0; r < oh; ++r) {
    const double sy = src(r, H, oh);
    const int y0 = int(std::floor(sy)), y1 = std::min(int(std::ceil(sy)), H - 1);
    const double fy = sy - y0;
    for (int c = 0; c < ow; ++c) {
      const double sx = src(c, W, ow);
      const int x0 = int(std::floor(sx)), x1 = std::min(int(std::ceil(sx)), W - 1);
      const double fx = sx - x0;
      for (int k = 0; k < C; ++k) {
        const double top = at_(y0, x0, k) * (1 - fx) + at_(y0, x1, k) * fx;
        const double bottom = at_(y1, x0, k) * (1 - fx) + at_(y1, x1, k) * fx;
        y[0][r][c][k] = float(top * (1 - fy) + bottom * fy);
      }
    }
  }
  return y;
}
}  // namespace

TEST(TfliteOps, ResizeBilinearMatchesTensorFlowInEveryMode) {
  const int H = 3, W = 4, C = 2;
  const auto xv = random_values(std::size_t(H * W * C), 19);
  struct Mode { bool align, half; };
  for (const Mode m : {Mode{false, true}, Mode{true, false}, Mode{false, false}}) {
    for (auto [oh, ow] : {std::pair<int, int>{7, 5}, {6, 8}, {2, 3}}) {
      TfliteBuilder b;
      const int x = b.tensor("x", {1, H, W, C}), size = b.constant_i32("size", {2}, {oh, ow});
      const int y = b.tensor("y", {1, oh, ow, C});
      b.op(op::RESIZE_BILINEAR, {x, size}, {y}, opt::ResizeBilinear, oad2d::test::resize_options(m.align, m.half));
      const auto out = run(b.finish({x}, {y}), {array_of(xv, {1, H, W, C})});
      EXPECT_LT(max_diff(out[0], tf_resize(xv, H, W, C, oh, ow, m.align, m.half)), 2e-6)
          << "align " << m.align << " half " << m.half << " → " << oh << "×" << ow;
    }
  }
}

// ---- constants: DEQUANTIZE and DENSIFY ------------------------------------------------------

namespace {
std::uint16_t to_half(float f) { return at::Half(f).x; }
float from_half(std::uint16_t h) { return float(at::Half(h, at::Half::from_bits())); }
}  // namespace

TEST(TfliteOps, Float16WeightsAreDequantizedOnceAtLoad) {
  const std::vector<std::int32_t> xs{1, 4, 4, 3}, ws{5, 1, 1, 3};
  const auto xv = random_values(numel(xs), 20), wf = random_values(numel(ws), 21);
  std::vector<std::uint16_t> wh;
  std::vector<float> wq;  // the fp16-rounded weights
  for (float v : wf) wh.push_back(to_half(v)), wq.push_back(from_half(wh.back()));
  TfliteBuilder b;
  const int x = b.tensor("x", xs), w16 = b.constant_f16("w16", ws, wh), w = b.tensor("w", ws), y = b.tensor("y", {1, 4, 4, 5});
  b.op(op::DEQUANTIZE, {w16}, {w});
  b.op(op::CONV_2D, {x, w, -1}, {y}, opt::Conv2D, oad2d::test::conv_options(kSame, 1, 1));
  const auto model = vi::TfliteModel::parse(b.finish({x}, {y}), "fp16.tflite");
  vi::TfliteExecutor exec(model);
  EXPECT_EQ(exec.num_folded(), 1u);
  EXPECT_EQ(exec.num_steps(), 1u);
  const at::Tensor out = tensor_of(exec.run({array_of(xv, xs)})[0]);
  EXPECT_LT(max_diff(out, reference_conv(tensor_of(xv, xs), tensor_of(wq, ws), {}, {0, 0, 0, 0}, 1)), 1e-6);
}

TEST(TfliteOps, Int8PerChannelDequantize) {
  // f = scale[c] · (q − zero_point[c]) along dimension 0.
  TfliteBuilder b;
  const std::vector<std::int8_t> q{-128, 0, 127, 5, -5, 10};
  std::vector<std::uint8_t> raw(q.size());
  std::memcpy(raw.data(), q.data(), q.size());
  const int c = b.constant_raw("q", {2, 3}, TfliteBuilder::kInt8, raw);
  b.quantize(c, {0.5f, 0.25f}, {0, 4}, 0);
  const int y = b.tensor("y", {2, 3});
  b.op(op::DEQUANTIZE, {c}, {y});
  const auto model = vi::TfliteModel::parse(b.finish({}, {y}), "int8.tflite");
  vi::TfliteExecutor exec(model);
  EXPECT_EQ(exec.num_steps(), 0u);  // the output itself is a folded constant
  const at::Tensor out = tensor_of(exec.run({})[0]);
  const at::Tensor expected = tensor_of({-64, 0, 63.5f, 0.25f, -2.25f, 1.5f}, {2, 3});
  EXPECT_LE(max_diff(out, expected), 0.0);
}

TEST(TfliteOps, DensifiedSparseWeightsFeedTheConvolution) {
  // Sparse fp16 [4,1,1,6] weights, CSR on the last dimension, as in the pose detector:
  // DENSIFY → DEQUANTIZE → CONV_2D 1×1, all folded.
  const std::vector<std::vector<std::int32_t>> cols{{0, 5}, {}, {1, 2, 3}, {4}};
  std::vector<std::int32_t> seg{0}, idx;
  std::vector<float> dense(4 * 6, 0.0f), stored;
  std::vector<std::uint16_t> halves;
  std::mt19937 rng(22);
  for (std::size_t r = 0; r < cols.size(); ++r) {
    for (int c : cols[r]) {
      const std::uint16_t h = to_half(float(int(rng() % 200) - 100) / 64.0f);
      halves.push_back(h);
      dense[r * 6 + std::size_t(c)] = from_half(h);
      idx.push_back(c);
    }
    seg.push_back(std::int32_t(idx.size()));
  }
  oad2d::test::SparseLevel d4{false, 4, {}, {}}, d1{false, 1, {}, {}}, sparse{true, 0, seg, idx, true};
  TfliteBuilder b;
  const int x = b.tensor("x", {1, 3, 3, 6});
  const int ws = b.sparse("w_sparse", {4, 1, 1, 6}, TfliteBuilder::kFloat16, TfliteBuilder::raw(halves), {0, 1, 2, 3}, {},
                          {d4, d1, d1, sparse});
  const int wd = b.tensor("w_dense16", {4, 1, 1, 6}, TfliteBuilder::kFloat16), w = b.tensor("w", {4, 1, 1, 6});
  const int y = b.tensor("y", {1, 3, 3, 4});
  b.op(op::DENSIFY, {ws}, {wd});
  b.op(op::DEQUANTIZE, {wd}, {w});
  b.op(op::CONV_2D, {x, w, -1}, {y}, opt::Conv2D, oad2d::test::conv_options(kValid, 1, 1));
  const auto model = vi::TfliteModel::parse(b.finish({x}, {y}), "sparse.tflite");
  vi::TfliteExecutor exec(model);
  EXPECT_EQ(exec.num_folded(), 2u);
  const auto xv = random_values(9 * 6, 23);
  const at::Tensor out = tensor_of(exec.run({array_of(xv, {1, 3, 3, 6})})[0]);
  EXPECT_LT(max_diff(out, reference_conv(tensor_of(xv, {1, 3, 3, 6}), tensor_of(dense, {4, 1, 1, 6}), {}, {0, 0, 0, 0}, 1)), 1e-6);
}

// ---- errors ---------------------------------------------------------------------------------

TEST(TfliteOps, UnsupportedOperatorsAreNamed) {
  TfliteBuilder b;
  const int x = b.tensor("x", {1, 4}), y = b.tensor("y", {1, 4}), z = b.tensor("z", {1, 4});
  b.op(18 /* MUL */, {x, x}, {y});
  b.op(op::CUSTOM, {y}, {z});
  const auto model = vi::TfliteModel::parse(b.finish({x}, {z}), "mul.tflite");
  try {
    vi::TfliteExecutor exec(model);
    FAIL() << "no error";
  } catch (const oad2d::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mul.tflite"), std::string::npos) << what;
    EXPECT_NE(what.find("MUL"), std::string::npos) << what;
    EXPECT_NE(what.find("CUSTOM"), std::string::npos) << what;
  }
  const auto names = vi::tflite_supported_ops();
  EXPECT_NE(std::find(names.begin(), names.end(), "DEPTH_TO_SPACE"), names.end());
}

TEST(TfliteOps, DeclaredShapeMismatchIsAnInputError) {
  TfliteBuilder b;
  const int x = b.tensor("x", {1, 4, 4, 2}), w = b.constant("w", {3, 1, 1, 2}, random_values(6, 24));
  const int y = b.tensor("y", {1, 4, 4, 4});  // the filter gives 3 channels
  b.op(op::CONV_2D, {x, w, -1}, {y}, opt::Conv2D, oad2d::test::conv_options(kSame, 1, 1));
  const auto model = vi::TfliteModel::parse(b.finish({x}, {y}), "shape.tflite");
  try {
    vi::TfliteExecutor exec(model);
    FAIL() << "no error";
  } catch (const oad2d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("declared output shape"), std::string::npos) << e.what();
  }
}

TEST(TfliteOps, ReadBeforeWriteIsAnInputError) {
  TfliteBuilder b;
  const int x = b.tensor("x", {4}), t = b.tensor("t", {4}), y = b.tensor("y", {4});
  b.op(op::LOGISTIC, {t}, {y});
  b.op(op::LOGISTIC, {x}, {t});
  const auto model = vi::TfliteModel::parse(b.finish({x}, {y}), "order.tflite");
  EXPECT_THROW(vi::TfliteExecutor exec(model), oad2d::InputError);
}

TEST(TfliteOps, InputsAreChecked) {
  TfliteBuilder b;
  const int x = b.tensor("x", {1, 2, 2, 1}), y = b.tensor("y", {1, 2, 2, 1});
  b.op(op::LOGISTIC, {x}, {y});
  const auto model = vi::TfliteModel::parse(b.finish({x}, {y}), "in.tflite");
  vi::TfliteExecutor exec(model);
  EXPECT_THROW(exec.run({}), oad2d::InputError);
  EXPECT_THROW(exec.run({oad2d::Array(oad2d::DType::Float32, {1, 2, 1, 2})}), oad2d::InputError);
  EXPECT_THROW(exec.run({oad2d::Array(oad2d::DType::Int32, {1, 2, 2, 1})}), oad2d::InputError);
  const auto out = exec.run({oad2d::Array(oad2d::DType::Float64, {1, 2, 2, 1})});  // converted
  EXPECT_FLOAT_EQ(out[0].data<float>()[3], 0.5f);
  // The torch entry point gives the same.
  const auto t = vi::run_tensors(exec, {at::zeros({1, 2, 2, 1})});
  EXPECT_EQ(t[0].sizes(), (at::IntArrayRef{1, 2, 2, 1}));
  EXPECT_FLOAT_EQ(t[0][0][1][1][0].item<float>(), 0.5f);
}

// The layout helpers: a 4-D value is NCHW over channels_last memory, i.e. NHWC bytes.
TEST(TfliteOps, ValueLayoutSharesNhwcMemory) {
  const at::Tensor nhwc = at::arange(24, at::kFloat).reshape({1, 2, 3, 4});
  const auto v = vi::tflite_detail::from_logical(nhwc);
  EXPECT_TRUE(v.nchw);
  EXPECT_EQ(v.t.sizes(), (at::IntArrayRef{1, 4, 2, 3}));
  EXPECT_TRUE(v.t.is_contiguous(at::MemoryFormat::ChannelsLast));
  EXPECT_EQ(v.t.data_ptr(), nhwc.data_ptr());
  EXPECT_TRUE(vi::tflite_detail::logical(v).equal(nhwc));
  const auto p = vi::tflite_detail::tf_padding(vi::TflitePadding::Same, 6, 3, 2, 1);
  EXPECT_EQ(p.out, 3);
  EXPECT_EQ(p.before, 0);
  EXPECT_EQ(p.after, 1);
}

// ---- batches (TfliteExecutor "Batches") ------------------------------------------------------

namespace {

// conv → depth-to-space → concat with a constant → reshape keeping the batch: every kernel
// that reads a declared shape at run time.
std::string batchable_model() {
  TfliteBuilder b;
  const std::vector<std::int32_t> xs{1, 4, 4, 3}, ws{8, 3, 3, 3};
  const int x = b.tensor("x", xs), w = b.constant("w", ws, random_values(numel(ws), 40));
  const int y = b.tensor("y", {1, 4, 4, 8}), d = b.tensor("d", {1, 8, 8, 2});
  const int k = b.constant("k", {1, 8, 8, 1}, random_values(64, 41));
  const int c = b.tensor("c", {1, 8, 8, 3}), shape = b.constant_i32("shape", {2}, {1, -1});
  const int r = b.tensor("r", {1, 192});
  b.op(op::CONV_2D, {x, w, -1}, {y}, opt::Conv2D, oad2d::test::conv_options(kSame, 1, 1));
  b.op(op::DEPTH_TO_SPACE, {y}, {d}, opt::DepthToSpace, oad2d::test::block_options(2));
  b.op(op::CONCATENATION, {d, k}, {c}, opt::Concatenation, oad2d::test::concat_options(3));
  b.op(op::RESHAPE, {c, shape}, {r});
  return b.finish({x}, {r, c});
}

}  // namespace

TEST(TfliteOps, ABatchOfNGivesEachItemAsAlone) {
  const auto model = vi::TfliteModel::parse(batchable_model(), "batch.tflite");
  vi::TfliteExecutor exec(model);
  ASSERT_TRUE(exec.batchable());
  constexpr int kN = 3;
  const auto items = random_values(kN * 4 * 4 * 3, 42);
  const auto batch = exec.run({array_of(items, {kN, 4, 4, 3})});
  ASSERT_EQ(batch[0].shape(), (std::vector<std::int64_t>{kN, 192}));
  ASSERT_EQ(batch[1].shape(), (std::vector<std::int64_t>{kN, 8, 8, 3}));
  for (int i = 0; i < kN; ++i) {
    const std::vector<float> one(items.begin() + i * 48, items.begin() + (i + 1) * 48);
    const auto alone = exec.run({array_of(one, {1, 4, 4, 3})});
    for (std::size_t o = 0; o < 2; ++o) {
      const std::size_t per = std::size_t(alone[o].size());
      EXPECT_EQ(0, std::memcmp(batch[o].data<float>() + i * per, alone[o].data<float>(), per * sizeof(float)))
          << "item " << i << " output " << o;
    }
  }
  // Inputs of different batch sizes, or another inner shape, are still refused.
  EXPECT_THROW(exec.run({array_of(random_values(2 * 4 * 4 * 4, 43), {2, 4, 4, 4})}), oad2d::InputError);
}

TEST(TfliteOps, AModelThatMixesTheBatchAxisRunsBatchOneOnly) {
  TfliteBuilder b;
  const int x = b.tensor("x", {1, 2, 2, 3}), shape = b.constant_i32("shape", {2}, {4, 3});
  const int r = b.tensor("r", {4, 3});
  b.op(op::RESHAPE, {x, shape}, {r});
  const auto model = vi::TfliteModel::parse(b.finish({x}, {r}), "mix.tflite");
  vi::TfliteExecutor exec(model);
  EXPECT_FALSE(exec.batchable());
  EXPECT_NO_THROW(exec.run({array_of(random_values(12, 44), {1, 2, 2, 3})}));
  try {
    exec.run({array_of(random_values(24, 45), {2, 2, 2, 3})});
    FAIL() << "a batch of 2 was accepted";
  } catch (const oad2d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot run a batch"), std::string::npos) << e.what();
  }
}

TEST(TfliteOps, BatchesRefusedWhereTheGraphOrTheInputsDisagree) {
  {  // a PAD of the leading axis makes the graph unbatchable
    TfliteBuilder b;
    const int x = b.tensor("x", {1, 2, 2, 1}), pads = b.constant_i32("pads", {4, 2}, {1, 0, 0, 0, 0, 0, 0, 0});
    const int y = b.tensor("y", {2, 2, 2, 1});
    b.op(op::PAD, {x, pads}, {y});
    vi::TfliteExecutor exec(vi::TfliteModel::parse(b.finish({x}, {y}), "padn.tflite"));
    EXPECT_FALSE(exec.batchable());
  }
  {  // two inputs must carry the same batch
    TfliteBuilder b;
    const int x = b.tensor("x", {1, 2, 2, 3}), y = b.tensor("y", {1, 2, 2, 3}), z = b.tensor("z", {1, 2, 2, 3});
    b.op(op::ADD, {x, y}, {z}, opt::Add, oad2d::test::activation_options(0));
    vi::TfliteExecutor exec(vi::TfliteModel::parse(b.finish({x, y}, {z}), "add2.tflite"));
    ASSERT_TRUE(exec.batchable());
    const auto two = array_of(random_values(24, 50), {2, 2, 2, 3}), one = array_of(random_values(12, 51), {1, 2, 2, 3});
    EXPECT_NO_THROW(exec.run({two, two}));
    EXPECT_THROW(exec.run({two, one}), oad2d::InputError);
  }
}
