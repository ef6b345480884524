// TfliteExecutor: plans a TfliteModel's main subgraph once (support check, data-flow checks,
// constant folding, PAD→convolution fusion, liveness) and runs the plan with the kernels of
// tflite_ops.cpp. Contract in tflite_executor.hpp.
#include "oad2d/vision/tflite_executor.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>

#include <ATen/Parallel.h>
#include <c10/core/InferenceMode.h>

#include "oad2d/core/error.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/vision/tflite_executor_torch.hpp"
#include "oad2d/vision/tflite_ops_torch.hpp"

namespace oad2d::vision {

using tflite_detail::BuildContext;
using tflite_detail::FusedPad;
using tflite_detail::Kernel;
using tflite_detail::Value;

namespace {

std::string shape_str(const std::vector<std::int64_t>& s) {
  std::string out = "[";
  for (std::size_t i = 0; i < s.size(); ++i) out += (i ? "," : "") + std::to_string(s[i]);
  return out + "]";
}

std::string op_display_name(const TfliteOperator& op) {
  if (op.opcode == tflite_op::CUSTOM) return "CUSTOM(" + op.custom_code + ")";
  return tflite_op_name(op.opcode);
}

bool is_conv(std::int32_t code) { return code == tflite_op::CONV_2D || code == tflite_op::DEPTHWISE_CONV_2D; }

DType array_dtype(TfliteType t) {
  switch (t) {
    case TfliteType::Int32: return DType::Int32;
    case TfliteType::Int64: return DType::Int64;
    case TfliteType::UInt8: return DType::UInt8;
    case TfliteType::Bool: return DType::Bool;
    case TfliteType::Float64: return DType::Float64;
    default: return DType::Float32;  // FLOAT32, and FLOAT16 outputs widened
  }
}

at::ScalarType scalar_type(DType t) {
  switch (t) {
    case DType::Bool: return at::kBool;
    case DType::UInt8: return at::kByte;
    case DType::Int32: return at::kInt;
    case DType::Int64: return at::kLong;
    case DType::Float64: return at::kDouble;
    default: return at::kFloat;
  }
}

}  // namespace

struct TfliteExecutor::Impl {
  struct Step {
    Kernel kernel;
    std::vector<int> release;  // value slots not read after this step
    std::string label, op, detail;
  };

  std::string name;
  std::vector<TfliteTensorInfo> inputs, outputs;
  std::vector<Value> values;          // one slot per tensor of the subgraph
  std::vector<Value> const_outputs;   // graph outputs that are constants (else undefined)
  std::vector<Step> steps;
  std::size_t folded = 0, fused = 0, pruned = 0;
  std::vector<bool> wanted;           // per output: computed (TfliteExecutorOptions::outputs)
  bool profiling = false;
  std::vector<double> step_seconds;   // per step (profiling)
  std::int64_t runs = 0;
  at::ScalarType compute = at::kFloat;
  bool batchable = false;             // the leading dimension is a batch (TfliteExecutor::batchable)

  Impl(const TfliteModel& m, const TfliteExecutorOptions& options);
  std::vector<at::Tensor> run(const std::vector<at::Tensor>& in);
  // `given` is `declared` with its leading 1 replaced by `batch` (when the model batches).
  bool shape_accepted(const std::vector<std::int64_t>& given, const std::vector<std::int64_t>& declared,
                      std::int64_t batch) const {
    if (given == declared && (declared.empty() || given[0] == batch)) return true;
    if (!batchable || batch < 1 || given.size() != declared.size() || given.empty() || given[0] != batch) return false;
    return std::equal(given.begin() + 1, given.end(), declared.begin() + 1);
  }

 private:
  void check_supported(const TfliteModel& m) const;
};

namespace {

// A graph whose inputs all declare batch 1 runs a batch of N when no operator mixes the
// leading axis with the others: a RESHAPE that changes it, or a CONCATENATION along it.
bool leading_axis_is_batch(const TfliteModel& m) {
  const auto& tensors = m.tensors();
  for (int i : m.input_indices()) {
    const auto& s = tensors[std::size_t(i)].shape;
    if (s.empty() || s[0] != 1) return false;
  }
  for (const auto& op : m.operators()) {
    if (op.inputs.empty() || op.outputs.empty() || op.inputs[0] < 0) continue;
    const auto& in = tensors[std::size_t(op.inputs[0])].shape;
    const auto& out = tensors[std::size_t(op.outputs[0])].shape;
    if (op.opcode == tflite_op::RESHAPE && (in.empty() || out.empty() || in[0] != out[0])) return false;
    if (op.opcode == tflite_op::ADD && op.inputs.size() == 2 && op.inputs[1] >= 0 &&
        tensors[std::size_t(op.inputs[1])].shape.size() != in.size())
      return false;  // broadcasting across ranks would move the batch axis
    if (op.opcode == tflite_op::PAD && (in.size() != out.size() || in.empty() || in[0] != out[0]))
      return false;  // pads the batch axis
    if (op.opcode == tflite_op::CONCATENATION) {
      std::int64_t axis = op.options.axis;
      if (axis < 0) axis += std::int64_t(out.size());
      if (axis == 0) return false;
    }
  }
  return true;
}

}  // namespace

void TfliteExecutor::Impl::check_supported(const TfliteModel& m) const {
  std::map<std::string, int> missing;
  for (const auto& op : m.operators())
    if (!tflite_detail::find_builder(op.opcode)) ++missing[op_display_name(op)];
  if (missing.empty()) return;
  std::string list;
  for (const auto& [op, n] : missing) list += (list.empty() ? "" : ", ") + op + " (" + std::to_string(n) + "×)";
  throw Error(m.name() + ": unsupported TFLite operators: " + list);
}

TfliteExecutor::Impl::Impl(const TfliteModel& m, const TfliteExecutorOptions& options)
    : name(m.name()), inputs(m.inputs()), outputs(m.outputs()),
      compute(options.precision == TfliteExecutorOptions::Precision::Float64 ? at::kDouble : at::kFloat) {
  // Only when nobody chose a count yet: a caller's --threads must survive loading a model.
  nn::ensure_torch_threads();
  c10::InferenceMode guard;
  check_supported(m);
  const auto& tensors = m.tensors();
  const auto& ops = m.operators();
  const std::size_t nt = tensors.size(), nops = ops.size();
  auto tensor_label = [&](int i) { return "tensor " + std::to_string(i) + " '" + tensors[std::size_t(i)].name + "'"; };
  auto op_label = [&](std::size_t k) { return "operator " + std::to_string(k) + " (" + op_display_name(ops[k]) + ")"; };

  // 1. Data flow: every tensor read is a constant, a graph input or written earlier, and is
  //    written once. An operator whose inputs are all constant is folded.
  std::vector<bool> is_const(nt, false), defined(nt, false), is_output(nt, false);
  std::vector<int> uses(nt, 0);
  for (std::size_t i = 0; i < nt; ++i) {
    if (tensors[i].is_variable) continue;  // variables are state, never constants
    is_const[i] = defined[i] = m.has_data(int(i));
  }
  for (int i : m.input_indices()) {
    if (is_const[std::size_t(i)]) throw InputError(name, "graph input " + tensor_label(i) + " has constant data");
    defined[std::size_t(i)] = true;
  }
  for (int i : m.output_indices()) is_output[std::size_t(i)] = true;
  std::vector<bool> foldable(nops, false);
  std::vector<bool> const_after = is_const;
  for (std::size_t k = 0; k < nops; ++k) {
    bool all_const = true;
    for (int i : ops[k].inputs) {
      if (i < 0) continue;
      if (!defined[std::size_t(i)]) throw InputError(name, op_label(k) + " reads " + tensor_label(i) + " before it is written");
      all_const = all_const && const_after[std::size_t(i)];
      ++uses[std::size_t(i)];
    }
    foldable[k] = all_const;
    for (int o : ops[k].outputs) {
      if (defined[std::size_t(o)]) throw InputError(name, op_label(k) + " writes " + tensor_label(o) + ", which is already defined");
      defined[std::size_t(o)] = true;
      const_after[std::size_t(o)] = all_const;
    }
  }
  for (int i : m.output_indices())
    if (!defined[std::size_t(i)]) throw InputError(name, "graph output " + tensor_label(i) + " is never written");

  // 1b. Which operators the wanted outputs need (backwards from them).
  wanted.assign(outputs.size(), options.outputs.empty());
  for (int j : options.outputs) {
    if (j < 0 || std::size_t(j) >= outputs.size())
      throw UsageError(name + ": output position " + std::to_string(j) + " out of range (the model has " +
                       std::to_string(outputs.size()) + " outputs)");
    wanted[std::size_t(j)] = true;
  }
  std::vector<bool> needed_tensor(nt, false), needed(nops, false);
  for (std::size_t j = 0; j < outputs.size(); ++j)
    if (wanted[j]) needed_tensor[std::size_t(outputs[j].index)] = true;
  for (std::size_t k = nops; k-- > 0;) {
    for (int o : ops[k].outputs) needed[k] = needed[k] || needed_tensor[std::size_t(o)];
    if (!needed[k]) continue;
    for (int i : ops[k].inputs)
      if (i >= 0) needed_tensor[std::size_t(i)] = true;
  }

  // 2. Constants from the file (sparse ones stay raw: only DENSIFY reads them).
  values.resize(nt);
  for (std::size_t i = 0; i < nt; ++i) {
    if (!is_const[i] || tensors[i].sparsity) continue;
    try {
      values[i] = Value{tflite_detail::load_constant(m, int(i)), false};
    } catch (const c10::Error& e) {
      throw InputError(name, tensor_label(int(i)) + ": " + e.what_without_backtrace());
    }
  }

  // 3. PAD → convolution fusion: a constant zero PAD of H/W only, read once, by input 0 of a
  //    convolution, becomes that convolution's padding (ATen pads inside the oneDNN kernel).
  std::vector<bool> skipped(nops, false);
  std::vector<std::vector<int>> source(nops);
  std::vector<std::vector<FusedPad>> fused_pads(nops);
  for (std::size_t k = 0; k < nops; ++k) source[k].assign(ops[k].inputs.begin(), ops[k].inputs.end());
  std::vector<int> producer(nt, -1);
  for (std::size_t k = 0; k < nops; ++k)
    for (int o : ops[k].outputs) producer[std::size_t(o)] = int(k);
  for (std::size_t k = 0; k < nops; ++k) {
    if (!is_conv(ops[k].opcode) || foldable[k] || ops[k].inputs.empty() || ops[k].inputs[0] < 0) continue;
    const int y = ops[k].inputs[0];
    const int p = producer[std::size_t(y)];
    if (p < 0 || ops[std::size_t(p)].opcode != tflite_op::PAD || foldable[std::size_t(p)]) continue;
    const auto& pad = ops[std::size_t(p)];
    if (uses[std::size_t(y)] != 1 || is_output[std::size_t(y)] || pad.inputs.size() != 2 || pad.inputs[1] < 0) continue;
    const int pi = pad.inputs[1];
    if (!is_const[std::size_t(pi)] || !values[std::size_t(pi)].t.defined() ||
        values[std::size_t(pi)].t.scalar_type() != at::kInt || values[std::size_t(pi)].t.numel() != 8 ||
        tensors[std::size_t(pad.inputs[0])].type != TfliteType::Float32)
      continue;
    const at::Tensor pv = values[std::size_t(pi)].t.contiguous();
    const std::int32_t* q = pv.data_ptr<std::int32_t>();  // [[n0,n1],[h0,h1],[w0,w1],[c0,c1]]
    if (q[0] || q[1] || q[6] || q[7] || std::any_of(q, q + 8, [](std::int32_t v) { return v < 0; })) continue;
    // Validate the PAD itself as if it ran, then drop it.
    {
      std::vector<bool> dies(pad.inputs.size(), false);
      BuildContext ctx(m, p, const_after, values, dies, {}, source[std::size_t(p)], compute);
      try {
        (void)tflite_detail::find_builder(pad.opcode)(ctx);
      } catch (const c10::Error& e) {
        throw InputError(name, op_label(std::size_t(p)) + ": " + e.what_without_backtrace());
      }
    }
    skipped[std::size_t(p)] = true;
    source[k][0] = pad.inputs[0];
    fused_pads[k].resize(1);
    fused_pads[k][0] = FusedPad{true, q[2], q[3], q[4], q[5]};
    ++fused;
  }

  // 4. Liveness over the operators that will run.
  std::vector<int> last_use(nt, -1);
  for (std::size_t k = 0; k < nops; ++k) {
    if (foldable[k] || skipped[k] || !needed[k]) continue;
    for (int i : source[k])
      if (i >= 0) last_use[std::size_t(i)] = int(k);
  }

  // 5. Build every operator in order: fold it now, or append it to the plan.
  std::vector<bool> now_const = is_const;
  for (std::size_t k = 0; k < nops; ++k) {
    if (skipped[k]) continue;
    const auto& op = ops[k];
    std::vector<bool> dies(op.inputs.size(), false);
    std::vector<int> release;
    for (std::size_t j = 0; j < source[k].size() && (needed[k] || foldable[k]); ++j) {
      const int i = source[k][j];
      if (i < 0 || now_const[std::size_t(i)] || is_output[std::size_t(i)] || last_use[std::size_t(i)] != int(k)) continue;
      const bool once = std::count(source[k].begin(), source[k].end(), i) == 1;
      dies[j] = once;
      if (std::find(release.begin(), release.end(), i) == release.end()) release.push_back(i);
    }
    BuildContext ctx(m, int(k), now_const, values, dies, fused_pads[k], source[k], compute);
    Kernel kernel;
    try {
      kernel = tflite_detail::find_builder(op.opcode)(ctx);
    } catch (const c10::Error& e) {  // the builders check shapes first; this is a backstop
      throw InputError(name, op_label(k) + ": " + e.what_without_backtrace());
    }
    if (foldable[k]) {
      try {
        kernel(values);
      } catch (const c10::Error& e) {
        throw InputError(name, op_label(k) + ": folding failed: " + e.what_without_backtrace());
      }
      for (int o : op.outputs) now_const[std::size_t(o)] = true;
      ++folded;
    } else if (needed[k]) {
      std::string detail;
      if (!op.outputs.empty()) detail = "out " + shape_str(tensors[std::size_t(op.outputs[0])].shape);
      if (is_conv(op.opcode) && op.inputs.size() > 1 && op.inputs[1] >= 0)
        detail += " w " + shape_str(tensors[std::size_t(op.inputs[1])].shape);
      steps.push_back(Step{std::move(kernel), std::move(release), op_label(k), op_display_name(op), std::move(detail)});
    } else {
      ++pruned;  // built above only to validate it
    }
  }

  // 6. Keep the constants that are graph outputs; the kernels hold the rest they need.
  const_outputs.resize(outputs.size());
  for (std::size_t j = 0; j < outputs.size(); ++j)
    if (now_const[std::size_t(outputs[j].index)]) const_outputs[j] = values[std::size_t(outputs[j].index)];
  for (auto& v : values) v = Value{};
  profiling = options.profile;
  // A constant graph output would come back with one row whatever the batch.
  batchable = leading_axis_is_batch(m) &&
              std::none_of(const_outputs.begin(), const_outputs.end(), [](const Value& v) { return v.t.defined(); });
  step_seconds.assign(profiling ? steps.size() : 0, 0.0);
}

std::vector<at::Tensor> TfliteExecutor::Impl::run(const std::vector<at::Tensor>& in) {
  // OpenMP's thread count is per thread: a worker thread (TaskPool) that calls a oneDNN kernel
  // directly would otherwise get an all-cores team instead of the configured count.
  at::internal::lazy_init_num_threads();
  c10::InferenceMode guard;
  if (in.size() != inputs.size())
    throw InputError(name, std::to_string(in.size()) + " inputs given, the model takes " + std::to_string(inputs.size()));
  const std::int64_t batch = in.empty() || in[0].dim() == 0 ? 1 : in[0].size(0);
  for (std::size_t j = 0; j < in.size(); ++j) {
    const auto& info = inputs[j];
    if (!shape_accepted(in[j].sizes().vec(), info.shape, batch))
      throw InputError("input " + std::to_string(j) + " '" + info.name + "'",
                       "shape " + shape_str(in[j].sizes().vec()) + " does not match the model's " + shape_str(info.shape) +
                           (batch > 1 && !batchable ? " (this model cannot run a batch)" : ""));
    const at::Tensor t = in[j].is_floating_point() ? in[j].to(compute) : in[j];
    values[std::size_t(info.index)] = tflite_detail::from_logical(t.contiguous());
  }
  struct Clear {  // no activation outlives a call, whatever happens
    std::vector<Value>& v;
    ~Clear() { for (auto& x : v) x = Value{}; }
  } clear{values};
  using Clock = std::chrono::steady_clock;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const Step& s = steps[k];
    const auto t0 = profiling ? Clock::now() : Clock::time_point{};
    try {
      s.kernel(values);
    } catch (const c10::Error& e) {
      throw Error(name + ": " + s.label + ": " + e.what_without_backtrace());
    }
    for (int r : s.release) values[std::size_t(r)] = Value{};
    if (profiling) step_seconds[k] += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  ++runs;
  std::vector<at::Tensor> out;
  for (std::size_t j = 0; j < outputs.size(); ++j) {
    if (!wanted[j]) {
      out.push_back(at::empty({0}, at::kFloat));
      continue;
    }
    const Value& v = const_outputs[j].t.defined() ? const_outputs[j] : values[std::size_t(outputs[j].index)];
    at::Tensor t = tflite_detail::logical(v).contiguous();
    if (t.is_floating_point() && t.scalar_type() != at::kFloat) t = t.to(at::kFloat);  // FLOAT32 outputs
    out.push_back(t);
  }
  return out;
}

// ---- public API -----------------------------------------------------------------------------

TfliteExecutor::TfliteExecutor(const TfliteModel& model, const TfliteExecutorOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {}
TfliteExecutor::~TfliteExecutor() = default;
TfliteExecutor::TfliteExecutor(TfliteExecutor&&) noexcept = default;
TfliteExecutor& TfliteExecutor::operator=(TfliteExecutor&&) noexcept = default;

const std::vector<TfliteTensorInfo>& TfliteExecutor::inputs() const { return impl_->inputs; }
const std::vector<TfliteTensorInfo>& TfliteExecutor::outputs() const { return impl_->outputs; }
std::size_t TfliteExecutor::num_steps() const { return impl_->steps.size(); }
std::size_t TfliteExecutor::num_folded() const { return impl_->folded; }
std::size_t TfliteExecutor::num_fused() const { return impl_->fused; }
std::size_t TfliteExecutor::num_pruned() const { return impl_->pruned; }
bool TfliteExecutor::batchable() const { return impl_->batchable; }

std::vector<TfliteStepProfile> TfliteExecutor::profile() const {
  std::vector<TfliteStepProfile> out;
  for (std::size_t k = 0; k < impl_->step_seconds.size(); ++k)
    out.push_back({impl_->steps[k].label, impl_->steps[k].op, impl_->steps[k].detail, impl_->step_seconds[k], impl_->runs});
  return out;
}

std::vector<Array> TfliteExecutor::run(const std::vector<Array>& inputs) {
  std::vector<at::Tensor> in;
  {
    c10::InferenceMode guard;
    if (inputs.size() != impl_->inputs.size())
      throw InputError(impl_->name, std::to_string(inputs.size()) + " inputs given, the model takes " +
                                        std::to_string(impl_->inputs.size()));
    for (std::size_t j = 0; j < inputs.size(); ++j) {
      const auto& info = impl_->inputs[j];
      DType want = array_dtype(info.type);
      const Array* a = &inputs[j];
      Array converted;
      if (a->dtype() != want) {
        if (!(want == DType::Float32 && a->dtype() == DType::Float64))
          throw InputError("input " + std::to_string(j) + " '" + info.name + "'",
                           std::string("dtype ") + dtype_name(a->dtype()) + ", the model takes " + dtype_name(want));
        converted = a->astype(DType::Float32);
        a = &converted;
      }
      const std::int64_t batch = inputs[0].shape().empty() ? 1 : inputs[0].shape()[0];
      if (!impl_->shape_accepted(a->shape(), info.shape, batch))
        throw InputError("input " + std::to_string(j) + " '" + info.name + "'",
                         "shape " + a->shape_string() + " does not match the model's " + shape_str(info.shape) +
                             (batch > 1 && !impl_->batchable ? " (this model cannot run a batch)" : ""));
      at::Tensor t = at::empty(a->shape(), at::TensorOptions().dtype(scalar_type(want)));
      if (a->nbytes()) std::memcpy(t.data_ptr(), a->raw(), a->nbytes());
      in.push_back(t);
    }
  }
  const std::vector<at::Tensor> out = impl_->run(in);
  std::vector<Array> result;
  for (std::size_t j = 0; j < out.size(); ++j) {
    const DType dt = array_dtype(impl_->outputs[j].type);
    const at::Tensor t = out[j].to(scalar_type(dt)).contiguous();
    Array a(dt, t.sizes().vec());
    if (a.nbytes()) std::memcpy(a.raw(), t.data_ptr(), a.nbytes());
    result.push_back(std::move(a));
  }
  return result;
}

std::vector<at::Tensor> run_tensors(TfliteExecutor& exec, const std::vector<at::Tensor>& inputs) {
  std::vector<at::Tensor> in;
  for (const auto& t : inputs) in.push_back(t.to(at::kFloat));
  return exec.impl().run(in);
}

std::vector<std::string> tflite_supported_ops() {
  std::vector<std::string> names;
  for (auto code : tflite_detail::supported_opcodes()) names.push_back(tflite_op_name(code));
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace oad2d::vision
