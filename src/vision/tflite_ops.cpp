// The TFLite operator table: one builder per operator (validation against the declared
// shapes, constant preparation) returning the kernel that runs it with ATen ops. Conventions
// in tflite_ops_torch.hpp; operator semantics listed in tflite_executor.hpp.
#include "oad2d/vision/tflite_ops_torch.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "oad2d/core/error.hpp"
#include "oad2d/vision/tflite_sparse.hpp"

namespace oad2d::vision::tflite_detail {

namespace {

constexpr auto kChannelsLast = at::MemoryFormat::ChannelsLast;
// NHWC axis → NCHW dim.
constexpr std::array<std::int64_t, 4> kNchwDimOfNhwc{0, 2, 3, 1};

std::string shape_str(const std::vector<std::int64_t>& s) {
  std::string out = "[";
  for (std::size_t i = 0; i < s.size(); ++i) out += (i ? "," : "") + std::to_string(s[i]);
  return out + "]";
}

at::Tensor channels_last(const at::Tensor& t) {
  return t.is_contiguous(kChannelsLast) ? t : t.contiguous(kChannelsLast);
}

// Zero-filled channels_last tensor with `x` copied in at the given offsets (a PAD that keeps
// the memory format, which at::constant_pad_nd does not promise).
at::Tensor pad_nchw(const at::Tensor& x, const std::array<std::int64_t, 8>& p, double value) {
  // p = {n0, n1, c0, c1, h0, h1, w0, w1}
  const auto s = x.sizes();
  at::Tensor y = at::full({s[0] + p[0] + p[1], s[1] + p[2] + p[3], s[2] + p[4] + p[5], s[3] + p[6] + p[7]},
                          value, x.options().memory_format(kChannelsLast));
  y.narrow(0, p[0], s[0]).narrow(1, p[2], s[1]).narrow(2, p[4], s[2]).narrow(3, p[6], s[3]).copy_(x);
  return y;
}

void check_activation(const BuildContext& c, TfliteActivation a) {
  switch (a) {
    case TfliteActivation::None: case TfliteActivation::Relu: case TfliteActivation::ReluN1To1:
    case TfliteActivation::Relu6: case TfliteActivation::Tanh:
      return;
    default:
      c.fail("unsupported fused activation " + std::to_string(int(a)));
  }
}

void activate(at::Tensor& y, TfliteActivation a) {
  switch (a) {
    case TfliteActivation::Relu: y.relu_(); break;
    case TfliteActivation::ReluN1To1: y.clamp_(-1.0, 1.0); break;
    case TfliteActivation::Relu6: y.clamp_(0.0, 6.0); break;
    case TfliteActivation::Tanh: y.tanh_(); break;
    default: break;
  }
}

// The storage of `t` is held by nobody but the value table slot, so writing into it is safe.
bool exclusive(const at::Tensor& t) { return t.defined() && t.storage().use_count() == 1; }

std::vector<std::int32_t> const_ints(const BuildContext& c, std::size_t k, const char* what) {
  if (!c.has_input(k) || !c.is_const(k)) c.fail(std::string(what) + " must be a constant tensor");
  const at::Tensor t = logical(c.const_value(k));
  if (t.scalar_type() != at::kInt && t.scalar_type() != at::kLong)
    c.fail(std::string(what) + " must be INT32 or INT64");
  const at::Tensor i = t.to(at::kLong).contiguous();
  std::vector<std::int32_t> out;
  for (std::int64_t j = 0; j < i.numel(); ++j) out.push_back(std::int32_t(i.data_ptr<std::int64_t>()[j]));
  return out;
}

// ---- CONV_2D / DEPTHWISE_CONV_2D ------------------------------------------------------------

Kernel build_conv(const BuildContext& c, bool depthwise) {
  c.expect_io(2, 3);
  c.expect_options(depthwise ? tflite_options::DepthwiseConv2D : tflite_options::Conv2D);
  const TfliteOptions& o = c.options();
  check_activation(c, o.activation);
  const TfliteTensor& in = c.input(0);
  const TfliteTensor& f = c.input(1);
  c.expect_float(in, "input");
  c.expect_float(c.output(), "output");
  if (in.shape.size() != 4 || f.shape.size() != 4) c.fail("input and filter must have rank 4");
  if (o.stride_w < 1 || o.stride_h < 1 || o.dilation_w < 1 || o.dilation_h < 1)
    c.fail("strides and dilations must be at least 1");
  if (!c.is_const(1)) c.fail("the filter must be constant");
  const std::int64_t N = in.shape[0], H = in.shape[1], W = in.shape[2], C = in.shape[3];
  const std::int64_t KH = f.shape[1], KW = f.shape[2];
  std::int64_t Co = 0, groups = 1;
  if (depthwise) {
    Co = f.shape[3];
    if (f.shape[0] != 1 || C == 0 || Co % C != 0)
      c.fail("filter " + shape_str(f.shape) + " does not fit input channels " + std::to_string(C));
    groups = C;
  } else {
    Co = f.shape[0];
    if (f.shape[3] == 0 || C % f.shape[3] != 0 || Co % (C / f.shape[3]) != 0)
      c.fail("filter " + shape_str(f.shape) + " does not fit input channels " + std::to_string(C));
    groups = C / f.shape[3];
  }
  if (KH < 1 || KW < 1) c.fail("empty filter " + shape_str(f.shape));
  at::Tensor bias;
  if (c.has_input(2)) {
    if (!c.is_const(2)) c.fail("the bias must be constant");
    if (c.input(2).num_elements() != Co) c.fail("bias has " + std::to_string(c.input(2).num_elements()) + " values for " + std::to_string(Co) + " channels");
    bias = logical(c.const_value(2)).to(c.compute()).reshape({Co}).contiguous();
  }
  const AxisPadding ph = tf_padding(o.padding, H, KH, o.stride_h, o.dilation_h);
  const AxisPadding pw = tf_padding(o.padding, W, KW, o.stride_w, o.dilation_w);
  if (ph.out < 1 || pw.out < 1) c.fail("filter larger than the input");
  c.expect_shape({N, ph.out, pw.out, Co});

  // OHWI → OIHW (conv) and 1HWO → O1HW (depthwise), in channels_last memory for oneDNN.
  const at::Tensor wl = logical(c.const_value(1)).to(c.compute());
  const at::Tensor w = channels_last(depthwise ? wl.permute({3, 0, 1, 2}) : wl.permute({0, 3, 1, 2}));
  const FusedPad& fp = c.fused_pad(0);
  const std::int64_t top = ph.before + fp.top, bottom = ph.after + fp.bottom;
  const std::int64_t left = pw.before + fp.left, right = pw.after + fp.right;
  const bool symmetric = top == bottom && left == right;
  const std::vector<std::int64_t> stride{o.stride_h, o.stride_w}, dilation{o.dilation_h, o.dilation_w};
  const Operand x = c.operand(0);
  const int out = c.output_slot();
  const TfliteActivation act = o.activation;
  const bool use_mkldnn = at::hasMKLDNN() && c.compute() == at::kFloat;
  return [=](std::vector<Value>& v) {
    at::Tensor t = channels_last(as_nchw(x.get(v)));
    std::vector<std::int64_t> pad{top, left};
    if (!symmetric) {  // TF puts the odd pixel bottom/right; ATen pads both sides alike
      t = pad_nchw(t, {0, 0, 0, 0, top, bottom, left, right}, 0.0);
      pad = {0, 0};
    }
    // oneDNN directly when it is there: at::conv2d would pick it too, after ~0.1 ms of checks
    // per call that matter for the many small convolutions of these models.
    at::Tensor y = use_mkldnn ? at::mkldnn_convolution(t, w, bias, pad, stride, dilation, groups)
                              : at::conv2d(t, w, bias, stride, pad, dilation, groups);
    activate(y, act);
    v[std::size_t(out)] = from_nchw(y);
  };
}

Kernel build_conv2d(const BuildContext& c) { return build_conv(c, false); }
Kernel build_depthwise(const BuildContext& c) { return build_conv(c, true); }

// ---- MAX_POOL_2D ----------------------------------------------------------------------------

Kernel build_max_pool(const BuildContext& c) {
  c.expect_io(1, 1);
  c.expect_options(tflite_options::Pool2D);
  const TfliteOptions& o = c.options();
  check_activation(c, o.activation);
  const TfliteTensor& in = c.input(0);
  c.expect_float(in, "input");
  if (in.shape.size() != 4) c.fail("input must have rank 4");
  if (o.filter_w < 1 || o.filter_h < 1 || o.stride_w < 1 || o.stride_h < 1)
    c.fail("filter size and strides must be at least 1");
  const AxisPadding ph = tf_padding(o.padding, in.shape[1], o.filter_h, o.stride_h, 1);
  const AxisPadding pw = tf_padding(o.padding, in.shape[2], o.filter_w, o.stride_w, 1);
  if (ph.out < 1 || pw.out < 1) c.fail("filter larger than the input");
  c.expect_shape({in.shape[0], ph.out, pw.out, in.shape[3]});
  const bool symmetric = ph.before == ph.after && pw.before == pw.after;
  const std::vector<std::int64_t> kernel{o.filter_h, o.filter_w}, stride{o.stride_h, o.stride_w};
  const Operand x = c.operand(0);
  const int out = c.output_slot();
  const TfliteActivation act = o.activation;
  return [=](std::vector<Value>& v) {
    at::Tensor t = channels_last(as_nchw(x.get(v)));
    std::vector<std::int64_t> pad{ph.before, pw.before};
    if (!symmetric) {  // -inf never wins the max, like TF's "padding is ignored"
      t = pad_nchw(t, {0, 0, 0, 0, ph.before, ph.after, pw.before, pw.after},
                   -std::numeric_limits<double>::infinity());
      pad = {0, 0};
    }
    at::Tensor y = at::max_pool2d(t, kernel, stride, pad);
    activate(y, act);
    v[std::size_t(out)] = from_nchw(y);
  };
}

// ---- ADD ------------------------------------------------------------------------------------

std::vector<std::int64_t> broadcast_shape(const BuildContext& c, std::vector<std::int64_t> a,
                                          std::vector<std::int64_t> b) {
  if (a.size() < b.size()) std::swap(a, b);
  b.insert(b.begin(), a.size() - b.size(), 1);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] == b[i] || b[i] == 1) continue;
    if (a[i] == 1) { a[i] = b[i]; continue; }
    c.fail("shapes do not broadcast");
  }
  return a;
}

// The operand in the output's layout: NCHW (lower ranks padded to 4-D NHWC first) or logical.
at::Tensor in_layout(const Value& v, bool rank4) {
  if (!rank4) return logical(v);
  if (v.nchw) return v.t;
  at::Tensor t = v.t;
  while (t.dim() < 4) t = t.unsqueeze(0);
  return t.permute({0, 3, 1, 2});
}

Kernel build_add(const BuildContext& c) {
  c.expect_io(2, 2);
  c.expect_options(tflite_options::Add);
  const TfliteActivation act = c.options().activation;
  check_activation(c, act);
  c.expect_float(c.input(0), "input");
  c.expect_float(c.input(1), "input");
  const auto shape = broadcast_shape(c, c.input(0).shape, c.input(1).shape);
  c.expect_shape(shape);
  const bool rank4 = shape.size() == 4;
  Operand a = c.operand(0), b = c.operand(1);
  for (Operand* op : {&a, &b})
    if (op->slot < 0) op->constant = Value{in_layout(op->constant, rank4).to(c.compute()).contiguous(), rank4};
  // An input that dies here and already has the output's shape can take the sum in place.
  int inplace = -1;
  for (std::size_t k = 0; k < 2 && inplace < 0; ++k)
    if (c.dies_here(k) && c.input(k).shape == shape) inplace = int(k);
  const int out = c.output_slot();
  return [=](std::vector<Value>& v) {
    at::Tensor x = in_layout(a.get(v), rank4), y = in_layout(b.get(v), rank4);
    if (inplace == 1) std::swap(x, y);
    at::Tensor r;
    if (inplace >= 0 && exclusive(x)) r = x.add_(y);
    else r = at::add(x, y);
    activate(r, act);
    v[std::size_t(out)] = Value{r, rank4};
  };
}

// ---- PAD / PADV2 ----------------------------------------------------------------------------

struct PadSpec {
  std::vector<std::int64_t> before, after;
};

PadSpec pad_spec(const BuildContext& c) {
  const TfliteTensor& in = c.input(0);
  const auto p = const_ints(c, 1, "paddings");
  if (p.size() != 2 * in.shape.size()) c.fail("paddings has " + std::to_string(p.size()) + " values for rank " + std::to_string(in.shape.size()));
  PadSpec s;
  std::vector<std::int64_t> shape;
  for (std::size_t d = 0; d < in.shape.size(); ++d) {
    if (p[2 * d] < 0 || p[2 * d + 1] < 0) c.fail("negative padding");
    s.before.push_back(p[2 * d]);
    s.after.push_back(p[2 * d + 1]);
    shape.push_back(in.shape[d] + p[2 * d] + p[2 * d + 1]);
  }
  c.expect_shape(shape);
  return s;
}

Kernel build_pad(const BuildContext& c) {
  const bool v2 = c.op().opcode == 60;  // PADV2: third input = the padding value
  c.expect_io(2, v2 ? 3 : 2);
  c.expect_float(c.input(0), "input");
  const PadSpec s = pad_spec(c);
  double value = 0.0;
  if (v2 && c.has_input(2)) {
    if (!c.is_const(2) || c.input(2).num_elements() != 1) c.fail("the padding value must be a constant scalar");
    value = logical(c.const_value(2)).to(at::kDouble).reshape({1})[0].item<double>();
  }
  const bool rank4 = s.before.size() == 4;
  const Operand x = c.operand(0);
  const int out = c.output_slot();
  return [=](std::vector<Value>& v) {
    if (rank4) {
      const auto& b = s.before;
      const auto& a = s.after;
      v[std::size_t(out)] = from_nchw(pad_nchw(as_nchw(x.get(v)), {b[0], a[0], b[3], a[3], b[1], a[1], b[2], a[2]}, value));
      return;
    }
    std::vector<std::int64_t> pads;  // ATen order: last dim first
    for (std::size_t d = s.before.size(); d-- > 0;) {
      pads.push_back(s.before[d]);
      pads.push_back(s.after[d]);
    }
    v[std::size_t(out)] = Value{at::constant_pad_nd(logical(x.get(v)), pads, value), false};
  };
}

// ---- RESHAPE --------------------------------------------------------------------------------

Kernel build_reshape(const BuildContext& c) {
  c.expect_io(1, 2);
  const TfliteTensor& in = c.input(0);
  const auto& shape = c.output().shape;
  if (in.num_elements() != c.output().num_elements())
    c.fail("cannot reshape " + shape_str(in.shape) + " to " + shape_str(shape));
  if (in.type != c.output().type) c.fail("input and output types differ");
  // The requested shape (input 1 or the options) must agree with the declared output.
  std::vector<std::int32_t> requested = c.options().new_shape;
  if (c.has_input(1) && c.is_const(1)) requested = const_ints(c, 1, "shape");
  if (!requested.empty() || (c.has_input(1) && c.is_const(1))) {
    if (requested.size() != shape.size()) c.fail("requested shape has rank " + std::to_string(requested.size()) + ", output " + shape_str(shape));
    for (std::size_t d = 0; d < shape.size(); ++d)
      if (requested[d] != -1 && requested[d] != shape[d]) c.fail("requested shape differs from output " + shape_str(shape));
  }
  const Operand x = c.operand(0);
  const int out = c.output_slot();
  // The batch passes through a reshape that keeps the leading dimension (TfliteExecutor runs
  // a whole batch of inputs at once); one that folds it into other axes gets batch 1 only.
  const bool keeps_batch = !in.shape.empty() && !shape.empty() && in.shape[0] == shape[0];
  return [=](std::vector<Value>& v) {
    const at::Tensor t = logical(x.get(v));
    if (!keeps_batch || t.dim() == 0 || t.size(0) == in.shape[0]) {
      v[std::size_t(out)] = from_logical(t.reshape(shape));
      return;
    }
    std::vector<std::int64_t> batched = shape;
    batched[0] = t.size(0);
    v[std::size_t(out)] = from_logical(t.reshape(batched));
  };
}

// ---- RESIZE_BILINEAR ------------------------------------------------------------------------

Kernel build_resize_bilinear(const BuildContext& c) {
  c.expect_io(2, 2);
  c.expect_options(tflite_options::ResizeBilinear);
  const TfliteTensor& in = c.input(0);
  c.expect_float(in, "input");
  if (in.shape.size() != 4) c.fail("input must have rank 4");
  const auto size = const_ints(c, 1, "size");
  if (size.size() != 2 || size[0] < 1 || size[1] < 1) c.fail("size must hold two positive values");
  const bool align = c.options().align_corners, half = c.options().half_pixel_centers;
  if (align && half) c.fail("align_corners and half_pixel_centers are mutually exclusive");
  c.expect_shape({in.shape[0], size[0], size[1], in.shape[3]});
  const std::int64_t oh = size[0], ow = size[1];
  const Operand x = c.operand(0);
  const int out = c.output_slot();
  return [=](std::vector<Value>& v) {
    const at::Tensor t = as_nchw(x.get(v));
    // ATen's two modes compute exactly TF's source coordinates; the legacy one it lacks.
    at::Tensor y = (align || half) ? at::upsample_bilinear2d(channels_last(t), {oh, ow}, align, c10::nullopt, c10::nullopt)
                                   : resize_bilinear_reference(t, oh, ow, false, false);
    v[std::size_t(out)] = from_nchw(channels_last(y));
  };
}

// ---- element-wise ---------------------------------------------------------------------------

template <class Fn, class FnInplace>
Kernel build_unary(const BuildContext& c, Fn fn, FnInplace fn_inplace) {
  c.expect_io(1, 1);
  c.expect_float(c.input(0), "input");
  c.expect_shape(c.input(0).shape);
  const Operand x = c.operand(0);
  const bool may_inplace = c.dies_here(0);
  const int out = c.output_slot();
  return [=](std::vector<Value>& v) {
    const Value& in = x.get(v);
    at::Tensor t = in.t;
    if (may_inplace && exclusive(t)) fn_inplace(t);
    else t = fn(t);
    v[std::size_t(out)] = Value{t, in.nchw};
  };
}

Kernel build_logistic(const BuildContext& c) {
  return build_unary(c, [](const at::Tensor& t) { return at::sigmoid(t); }, [](at::Tensor& t) { t.sigmoid_(); });
}
Kernel build_relu(const BuildContext& c) {
  return build_unary(c, [](const at::Tensor& t) { return at::relu(t); }, [](at::Tensor& t) { t.relu_(); });
}
Kernel build_relu6(const BuildContext& c) {
  return build_unary(c, [](const at::Tensor& t) { return at::clamp(t, 0.0, 6.0); }, [](at::Tensor& t) { t.clamp_(0.0, 6.0); });
}

// ---- CONCATENATION --------------------------------------------------------------------------

Kernel build_concat(const BuildContext& c) {
  if (c.num_inputs() < 1) c.fail("needs at least one input");
  c.expect_io(1, c.num_inputs());
  c.expect_options(tflite_options::Concatenation);
  const TfliteActivation act = c.options().activation;
  check_activation(c, act);
  const auto& out_t = c.output();
  const auto rank = std::int64_t(out_t.shape.size());
  std::int64_t axis = c.options().axis;
  if (axis < 0) axis += rank;
  if (axis < 0 || axis >= rank) c.fail("axis " + std::to_string(c.options().axis) + " outside rank " + std::to_string(rank));
  std::vector<std::int64_t> shape;
  for (std::size_t k = 0; k < c.num_inputs(); ++k) {
    if (!c.has_input(k)) c.fail("missing input");
    const auto& s = c.input(k).shape;
    if (c.input(k).type != out_t.type) c.fail("input types differ from the output");
    if (std::int64_t(s.size()) != rank) c.fail("inputs of different ranks");
    if (k == 0) { shape = s; continue; }
    for (std::int64_t d = 0; d < rank; ++d)
      if (d != axis && s[std::size_t(d)] != shape[std::size_t(d)]) c.fail("input shapes differ outside the axis");
    shape[std::size_t(axis)] += s[std::size_t(axis)];
  }
  c.expect_shape(shape);
  const bool rank4 = rank == 4;
  std::vector<Operand> xs;
  for (std::size_t k = 0; k < c.num_inputs(); ++k) {
    Operand op = c.operand(k);
    if (op.slot < 0) {
      at::Tensor t = in_layout(op.constant, rank4);
      if (t.is_floating_point()) t = t.to(c.compute());
      op.constant = Value{t.contiguous(), rank4};
    }
    xs.push_back(op);
  }
  const std::int64_t dim = rank4 ? kNchwDimOfNhwc[std::size_t(axis)] : axis;
  const int out = c.output_slot();
  return [=](std::vector<Value>& v) {
    std::vector<at::Tensor> parts;
    parts.reserve(xs.size());
    std::int64_t batch = 1;
    for (const auto& x : xs)
      if (x.slot >= 0) batch = std::max(batch, x.get(v).t.size(0));
    for (const auto& x : xs) {
      at::Tensor t = in_layout(x.get(v), rank4);
      // A constant of the declared batch 1 is the same for every item of a batch.
      if (x.slot < 0 && batch > 1 && dim != 0 && t.size(0) == 1) {
        std::vector<std::int64_t> sizes = t.sizes().vec();
        sizes[0] = batch;
        t = t.expand(sizes);
      }
      parts.push_back(t);
    }
    at::Tensor y = at::cat(parts, dim);
    activate(y, act);
    v[std::size_t(out)] = Value{y, rank4};
  };
}

// ---- DEQUANTIZE / DENSIFY -------------------------------------------------------------------

Kernel build_dequantize(const BuildContext& c) {
  c.expect_io(1, 1);
  const TfliteTensor& in = c.input(0);
  c.expect_float(c.output(), "output");
  c.expect_shape(in.shape);
  at::Tensor scale, zero;  // shaped to broadcast along the quantized dimension (logical layout)
  if (in.type != TfliteType::Float16) {
    if (in.type != TfliteType::Int8 && in.type != TfliteType::UInt8 && in.type != TfliteType::Int16)
      c.fail(std::string("cannot dequantize ") + tflite_type_name(in.type));
    if (!in.quantization) c.fail("quantized input without quantization parameters");
    const auto& q = *in.quantization;
    std::vector<std::int64_t> bshape(in.shape.size(), 1);
    if (q.scale.size() > 1) bshape[std::size_t(q.quantized_dimension)] = std::int64_t(q.scale.size());
    scale = at::tensor(at::ArrayRef<float>(q.scale)).reshape(bshape);
    std::vector<float> zp(q.scale.size(), 0.0f);
    for (std::size_t i = 0; i < q.zero_point.size(); ++i) zp[i] = float(q.zero_point[i]);
    zero = at::tensor(at::ArrayRef<float>(zp)).reshape(bshape);
  }
  const Operand x = c.operand(0);
  const int out = c.output_slot();
  const at::ScalarType type = c.compute();
  return [=](std::vector<Value>& v) {
    const at::Tensor t = logical(x.get(v)).to(type);
    v[std::size_t(out)] = from_logical(scale.defined() ? (t - zero) * scale : t);
  };
}

Kernel build_densify(const BuildContext& c) {
  c.expect_io(1, 1);
  const TfliteTensor& in = c.input(0);
  if (!in.sparsity || !c.model().has_data(c.input_index(0))) c.fail("the input must be a constant sparse tensor");
  if (c.output().type != in.type) c.fail("input and output types differ");
  c.expect_shape(in.shape);
  const auto bytes = c.model().tensor_data(c.input_index(0));
  const std::size_t elem = tflite_type_size(in.type);
  const auto dense = densify(in.shape, *in.sparsity, bytes.data, bytes.size, elem,
                             [&](const std::string& w) { c.fail(w); });
  const TfliteType type = in.type;
  at::Tensor t = at::empty(in.shape, type == TfliteType::Float16 ? at::kHalf
                                     : type == TfliteType::Float32 ? at::kFloat
                                     : type == TfliteType::Int8 ? at::kChar
                                     : type == TfliteType::UInt8 ? at::kByte
                                     : type == TfliteType::Int32 ? at::kInt
                                                                 : at::kFloat);
  if (std::size_t(t.numel()) * t.element_size() != dense.size()) c.fail(std::string("cannot densify ") + tflite_type_name(type));
  if (!dense.empty()) std::memcpy(t.data_ptr(), dense.data(), dense.size());
  const Value value = from_logical(t);
  const int out = c.output_slot();
  return [=](std::vector<Value>& v) { v[std::size_t(out)] = value; };
}

// ---- DEPTH_TO_SPACE -------------------------------------------------------------------------

Kernel build_depth_to_space(const BuildContext& c) {
  c.expect_io(1, 1);
  c.expect_options(tflite_options::DepthToSpace);
  const TfliteTensor& in = c.input(0);
  if (in.shape.size() != 4) c.fail("input must have rank 4");
  const std::int64_t b = c.options().block_size;
  if (b < 1) c.fail("block_size must be at least 1");
  const std::int64_t N = in.shape[0], H = in.shape[1], W = in.shape[2], C = in.shape[3];
  if (C % (b * b) != 0) c.fail("channels " + std::to_string(C) + " not divisible by block_size² " + std::to_string(b * b));
  const std::int64_t Co = C / (b * b);
  c.expect_shape({N, H * b, W * b, Co});
  const Operand x = c.operand(0);
  const int out = c.output_slot();
  return [=](std::vector<Value>& v) {
    // DCR: channel (i·b + j)·Co + c goes to pixel (h·b + i, w·b + j), channel c.
    const at::Tensor in_t = logical(x.get(v));
    const std::int64_t n = in_t.size(0);  // the batch (the declared N is 1)
    const at::Tensor t = in_t.reshape({n, H, W, b, b, Co}).permute({0, 1, 3, 2, 4, 5});
    v[std::size_t(out)] = from_logical(t.reshape({n, H * b, W * b, Co}));
  };
}

const std::unordered_map<std::int32_t, Builder>& builders() {
  static const std::unordered_map<std::int32_t, Builder> table{
      {tflite_op::ADD, build_add},
      {tflite_op::CONCATENATION, build_concat},
      {tflite_op::CONV_2D, build_conv2d},
      {tflite_op::DEPTHWISE_CONV_2D, build_depthwise},
      {tflite_op::DEPTH_TO_SPACE, build_depth_to_space},
      {tflite_op::DEQUANTIZE, build_dequantize},
      {tflite_op::LOGISTIC, build_logistic},
      {tflite_op::MAX_POOL_2D, build_max_pool},
      {tflite_op::RELU, build_relu},
      {tflite_op::RELU6, build_relu6},
      {tflite_op::RESHAPE, build_reshape},
      {tflite_op::RESIZE_BILINEAR, build_resize_bilinear},
      {tflite_op::PAD, build_pad},
      {60 /* PADV2 */, build_pad},
      {tflite_op::DENSIFY, build_densify},
  };
  return table;
}

}  // namespace

// ---- layout helpers -------------------------------------------------------------------------

at::Tensor logical(const Value& v) { return v.nchw ? v.t.permute({0, 2, 3, 1}) : v.t; }
at::Tensor as_nchw(const Value& v) { return v.nchw ? v.t : v.t.permute({0, 3, 1, 2}); }
Value from_logical(const at::Tensor& t) {
  return t.dim() == 4 ? Value{t.permute({0, 3, 1, 2}), true} : Value{t, false};
}
Value from_nchw(const at::Tensor& t) { return Value{t, true}; }

// ---- BuildContext ---------------------------------------------------------------------------

int BuildContext::input_index(std::size_t k) const { return source_[k]; }
const TfliteTensor& BuildContext::input(std::size_t k) const {
  if (!has_input(k)) fail("input " + std::to_string(k) + " is missing");
  return model_.tensors()[std::size_t(op_.inputs[k])];
}
const TfliteTensor& BuildContext::output(std::size_t k) const {
  if (k >= op_.outputs.size()) fail("output " + std::to_string(k) + " is missing");
  return model_.tensors()[std::size_t(op_.outputs[k])];
}
bool BuildContext::is_const(std::size_t k) const {
  return has_input(k) && is_const_[std::size_t(source_[k])];
}
const Value& BuildContext::const_value(std::size_t k) const {
  const Value& v = constants_[std::size_t(source_[k])];
  if (!v.t.defined()) fail("sparse tensor '" + input(k).name + "' is read by an operator other than DENSIFY");
  return v;
}
Operand BuildContext::operand(std::size_t k) const {
  if (!has_input(k)) fail("input " + std::to_string(k) + " is missing");
  if (is_const(k)) return Operand{-1, const_value(k)};
  return Operand{source_[k], Value{}};
}
const FusedPad& BuildContext::fused_pad(std::size_t k) const {
  static const FusedPad none;
  return k < fused_.size() ? fused_[k] : none;
}
std::string BuildContext::label() const {
  return "operator " + std::to_string(index_) + " (" + tflite_op_name(op_.opcode) + ")";
}
void BuildContext::fail(const std::string& what) const { throw InputError(model_.name(), label() + ": " + what); }
void BuildContext::expect_io(std::size_t min_in, std::size_t max_in, std::size_t outs) const {
  if (op_.inputs.size() < min_in || op_.inputs.size() > max_in)
    fail("has " + std::to_string(op_.inputs.size()) + " inputs, expected " + std::to_string(min_in) +
         (max_in != min_in ? ".." + std::to_string(max_in) : ""));
  for (std::size_t k = 0; k < min_in; ++k)
    if (op_.inputs[k] < 0) fail("required input " + std::to_string(k) + " is missing");
  if (op_.outputs.size() != outs) fail("has " + std::to_string(op_.outputs.size()) + " outputs, expected " + std::to_string(outs));
}
void BuildContext::expect_options(std::uint8_t tag) const {
  if (op_.options.type != tag && op_.options.type != tflite_options::NONE)
    fail("builtin options of type " + std::to_string(op_.options.type) + ", expected " + std::to_string(tag));
}
void BuildContext::expect_float(const TfliteTensor& t, const char* role) const {
  if (t.type != TfliteType::Float32)
    fail(std::string(role) + " '" + t.name + "' is " + tflite_type_name(t.type) + "; only FLOAT32 is supported");
}
void BuildContext::expect_shape(const std::vector<std::int64_t>& computed) const {
  if (output().shape != computed)
    fail("declared output shape " + shape_str(output().shape) + " but the inputs give " + shape_str(computed));
}

// ---- shared arithmetic ----------------------------------------------------------------------

AxisPadding tf_padding(TflitePadding p, std::int64_t in, std::int64_t kernel, std::int64_t stride,
                       std::int64_t dilation) {
  const std::int64_t eff = (kernel - 1) * dilation + 1;
  AxisPadding a;
  if (p == TflitePadding::Same) {
    a.out = (in + stride - 1) / stride;
    const std::int64_t total = std::max<std::int64_t>((a.out - 1) * stride + eff - in, 0);
    a.before = total / 2;
    a.after = total - a.before;  // the odd pixel goes after (bottom/right)
  } else {
    a.out = in >= eff ? (in - eff) / stride + 1 : 0;
  }
  return a;
}

at::Tensor resize_bilinear_reference(const at::Tensor& x, std::int64_t out_h, std::int64_t out_w,
                                     bool align_corners, bool half_pixel_centers) {
  // Per output row/column: the two source indices and the weight of the second, in float
  // arithmetic like TFLite's reference kernel (source coordinates clamped at 0).
  auto axis = [&](std::int64_t in, std::int64_t out, std::int64_t dim) {
    const float scale = (align_corners && out > 1) ? float(in - 1) / float(out - 1) : float(in) / float(out);
    const auto n = static_cast<std::size_t>(out);
    std::vector<std::int64_t> lo(n), hi(n);
    std::vector<float> frac(n);
    for (std::int64_t o = 0; o < out; ++o) {
      float src = half_pixel_centers ? (float(o) + 0.5f) * scale - 0.5f : float(o) * scale;
      src = std::max(src, 0.0f);
      const auto f = std::int64_t(std::floor(src));
      lo[std::size_t(o)] = std::min(f, in - 1);
      hi[std::size_t(o)] = std::min(std::int64_t(std::ceil(src)), in - 1);
      frac[std::size_t(o)] = src - float(f);
    }
    std::vector<std::int64_t> wshape{1, 1, 1, 1};
    wshape[std::size_t(dim)] = out;
    return std::make_tuple(at::tensor(at::ArrayRef<std::int64_t>(lo)), at::tensor(at::ArrayRef<std::int64_t>(hi)),
                           at::tensor(at::ArrayRef<float>(frac)).to(x.scalar_type()).reshape(wshape));
  };
  const auto [h0, h1, fh] = axis(x.size(2), out_h, 2);
  const auto [w0, w1, fw] = axis(x.size(3), out_w, 3);
  const at::Tensor rows = x.index_select(2, h0) * (1 - fh) + x.index_select(2, h1) * fh;
  return rows.index_select(3, w0) * (1 - fw) + rows.index_select(3, w1) * fw;
}

at::Tensor load_constant(const TfliteModel& model, int i) {
  const TfliteTensor& t = model.tensors()[std::size_t(i)];
  at::ScalarType dtype;
  switch (t.type) {
    case TfliteType::Float32: dtype = at::kFloat; break;
    case TfliteType::Float16: dtype = at::kHalf; break;
    case TfliteType::Float64: dtype = at::kDouble; break;
    case TfliteType::Int32: dtype = at::kInt; break;
    case TfliteType::Int64: dtype = at::kLong; break;
    case TfliteType::Int16: dtype = at::kShort; break;
    case TfliteType::Int8: dtype = at::kChar; break;
    case TfliteType::UInt8: dtype = at::kByte; break;
    case TfliteType::Bool: dtype = at::kBool; break;
    default:
      throw InputError(model.name(), "tensor " + std::to_string(i) + " '" + t.name + "': constants of type " +
                                         tflite_type_name(t.type) + " are not supported");
  }
  at::Tensor out = at::empty(t.shape, at::TensorOptions().dtype(dtype));
  const auto bytes = model.tensor_data(i);
  // The parser checked bytes.size == numel × element size; the data is little-endian like x86.
  if (bytes.size != std::size_t(out.numel()) * out.element_size())
    throw InputError(model.name(), "tensor " + std::to_string(i) + " '" + t.name + "': data size mismatch");
  if (bytes.size) std::memcpy(out.data_ptr(), bytes.data, bytes.size);
  return out;
}

Builder find_builder(std::int32_t opcode) {
  const auto& t = builders();
  const auto it = t.find(opcode);
  return it == t.end() ? nullptr : it->second;
}

std::vector<std::int32_t> supported_opcodes() {
  std::vector<std::int32_t> out;
  for (const auto& [code, b] : builders()) out.push_back(code);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace oad2d::vision::tflite_detail
