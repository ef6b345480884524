// TfliteModel: bounds-checked FlatBuffer reading of the TFLite schema parts we need, then a
// graph-level validation pass. The format is described in tflite_model.hpp.
#include "oad2d/vision/tflite_model.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/vision/tflite_sparse.hpp"

namespace oad2d::vision {

namespace {

// Rank above which a tensor is surely corrupt (TFLite kernels handle ≤ 6).
constexpr std::size_t kMaxRank = 16;
// Element-count ceiling for one tensor; far above any model this reader is meant for.
constexpr std::int64_t kMaxElements = std::int64_t(1) << 34;

// ---- FlatBuffer primitives ------------------------------------------------------------------

// Little-endian reads from the file, every one bounds-checked. `budget` caps how many vector
// elements and tables may be materialised in total, so a small crafted file whose vectors all
// point at the same long range cannot make the reader do quadratic work.
class Reader {
 public:
  Reader(const std::string& bytes, const std::string& name)
      : p_(reinterpret_cast<const std::uint8_t*>(bytes.data())), n_(bytes.size()), name_(name),
        budget_(bytes.size() + (std::size_t(1) << 20)) {}

  std::size_t size() const { return n_; }
  const std::uint8_t* data() const { return p_; }
  const std::string& name() const { return name_; }

  [[noreturn]] void fail(std::size_t at, const std::string& what) const {
    throw InputError(name_, "corrupt TFLite model at byte " + std::to_string(at) + ": " + what);
  }
  void need(std::size_t at, std::size_t len, const char* what) const {
    if (at > n_ || len > n_ - at) fail(at, std::string(what) + " extends past the end of the file");
  }
  void charge(std::size_t items, std::size_t at) const {
    if (items > budget_) fail(at, "vectors reference more data than the file could hold");
    budget_ -= items;
  }

  std::uint64_t le(std::size_t at, std::size_t len, const char* what) const {
    need(at, len, what);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < len; ++i) v |= std::uint64_t(p_[at + i]) << (8 * i);
    return v;
  }
  std::uint8_t u8(std::size_t at, const char* what) const { return std::uint8_t(le(at, 1, what)); }
  std::uint16_t u16(std::size_t at, const char* what) const { return std::uint16_t(le(at, 2, what)); }
  std::uint32_t u32(std::size_t at, const char* what) const { return std::uint32_t(le(at, 4, what)); }
  std::int32_t i32(std::size_t at, const char* what) const {
    return static_cast<std::int32_t>(u32(at, what));
  }

  // Follows a uoffset stored at `at`; the target must lie inside the file.
  std::size_t deref(std::size_t at, const char* what) const {
    const std::uint64_t target = std::uint64_t(at) + u32(at, what);
    if (target >= n_) fail(at, std::string(what) + " points past the end of the file");
    return static_cast<std::size_t>(target);
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  const std::string& name_;
  mutable std::size_t budget_;
};

// A vector's element range: `count` elements of `elem` bytes starting at `pos`.
struct VecRef {
  std::size_t pos = 0, count = 0;
};

template <class T> T decode(std::uint64_t bits) {
  if constexpr (std::is_same_v<T, float>) {
    const std::uint32_t b = static_cast<std::uint32_t>(bits);
    float f;
    std::memcpy(&f, &b, 4);
    return f;
  } else if constexpr (std::is_same_v<T, bool>) {
    return bits != 0;
  } else {
    return static_cast<T>(bits);  // two's complement truncation gives the signed value
  }
}

class Table {
 public:
  Table(const Reader& r, std::size_t pos, const char* what) : r_(&r), pos_(pos), what_(what) {
    r.charge(1, pos);
    const std::int64_t vt = std::int64_t(pos) - r.i32(pos, what);
    if (vt < 0 || std::uint64_t(vt) + 4 > r.size()) r.fail(pos, std::string(what) + ": vtable outside the file");
    vt_ = static_cast<std::size_t>(vt);
    vt_size_ = r.u16(vt_, "vtable");
    table_size_ = r.u16(vt_ + 2, "vtable");
    if (vt_size_ < 4 || vt_size_ % 2 != 0) r.fail(vt_, std::string(what) + ": malformed vtable size");
    r.need(vt_, vt_size_, "vtable");
    if (table_size_ < 4) r.fail(vt_, std::string(what) + ": malformed table size");
    r.need(pos_, table_size_, what);
  }

  // Position of field `slot` (holding `size` bytes), or 0 when the field is absent.
  std::size_t field(int slot, std::size_t size) const {
    const std::size_t entry = 4 + 2 * std::size_t(slot);
    if (entry + 2 > vt_size_) return 0;
    const std::uint16_t off = r_->u16(vt_ + entry, "vtable");
    if (off == 0) return 0;
    if (off < 4 || std::size_t(off) + size > table_size_)
      r_->fail(vt_ + entry, std::string(what_) + ": field " + std::to_string(slot) +
                                " lies outside its table");
    return pos_ + off;
  }

  template <class T> T scalar(int slot, T def) const {
    const std::size_t at = field(slot, sizeof(T));
    return at ? decode<T>(r_->le(at, sizeof(T), what_)) : def;
  }

  std::optional<Table> table(int slot, const char* what) const {
    const std::size_t at = field(slot, 4);
    if (!at) return std::nullopt;
    return Table(*r_, r_->deref(at, what), what);
  }

  std::optional<VecRef> vector(int slot, std::size_t elem, const char* what) const {
    const std::size_t at = field(slot, 4);
    if (!at) return std::nullopt;
    const std::size_t v = r_->deref(at, what);
    const std::uint32_t count = r_->u32(v, what);  // checks v + 4 ≤ size
    const std::size_t avail = (r_->size() - v - 4) / elem;
    if (count > avail)
      r_->fail(v, std::string(what) + ": vector of " + std::to_string(count) +
                      " elements extends past the end of the file");
    return VecRef{v + 4, count};
  }

  template <class T> std::vector<T> scalars(int slot, const char* what) const {
    std::vector<T> out;
    if (auto v = vector(slot, sizeof(T), what)) {
      r_->charge(v->count, v->pos);
      out.reserve(v->count);
      for (std::size_t k = 0; k < v->count; ++k)
        out.push_back(decode<T>(r_->le(v->pos + k * sizeof(T), sizeof(T), what)));
    }
    return out;
  }

  std::vector<Table> tables(int slot, const char* what) const {
    std::vector<Table> out;
    if (auto v = vector(slot, 4, what)) {
      out.reserve(v->count);
      for (std::size_t k = 0; k < v->count; ++k)
        out.emplace_back(*r_, r_->deref(v->pos + 4 * k, what), what);
    }
    return out;
  }

  std::string string(int slot, const char* what) const {
    if (auto v = vector(slot, 1, what)) {
      r_->charge(v->count, v->pos);
      return std::string(reinterpret_cast<const char*>(r_->data() + v->pos), v->count);
    }
    return {};
  }

  std::size_t pos() const { return pos_; }

 private:
  const Reader* r_;
  std::size_t pos_, vt_ = 0;
  std::uint16_t vt_size_ = 0, table_size_ = 0;
  const char* what_;
};

// ---- schema field slots (schema.fbs order; a union takes a type slot then a value slot) -----

namespace slot {
namespace model { constexpr int version = 0, operator_codes = 1, subgraphs = 2, description = 3, buffers = 4; }
namespace opcode { constexpr int deprecated_builtin_code = 0, custom_code = 1, version = 2, builtin_code = 3; }
namespace subgraph { constexpr int tensors = 0, inputs = 1, outputs = 2, operators = 3, name = 4; }
namespace tensor { constexpr int shape = 0, type = 1, buffer = 2, name = 3, quantization = 4, is_variable = 5, sparsity = 6; }
namespace quant { constexpr int scale = 2, zero_point = 3, details_type = 4, quantized_dimension = 6; }
namespace sparsity { constexpr int traversal_order = 0, block_map = 1, dim_metadata = 2; }
namespace dimmeta { constexpr int format = 0, dense_size = 1, segments_type = 2, segments = 3, indices_type = 4, indices = 5; }
namespace op { constexpr int opcode_index = 0, inputs = 1, outputs = 2, options_type = 3, options = 4; }
namespace buffer { constexpr int data = 0, offset = 1, size = 2; }
}  // namespace slot

std::string tensor_label(int index, const TfliteTensor& t) {
  return "tensor " + std::to_string(index) + " '" + t.name + "'";
}

std::string shape_string(const std::vector<std::int64_t>& s) {
  std::string out = "[";
  for (std::size_t i = 0; i < s.size(); ++i) out += (i ? "," : "") + std::to_string(s[i]);
  return out + "]";
}

}  // namespace

// ---- names and sizes ------------------------------------------------------------------------

const char* tflite_type_name(TfliteType t) {
  static const char* const names[] = {
      "FLOAT32", "FLOAT16", "INT32",    "UINT8",      "INT64",   "STRING", "BOOL",
      "INT16",   "COMPLEX64", "INT8",   "FLOAT64",    "COMPLEX128", "UINT64", "RESOURCE",
      "VARIANT", "UINT32",  "UINT16",   "INT4"};
  const int i = static_cast<int>(t);
  return i >= 0 && i < int(sizeof(names) / sizeof(names[0])) ? names[i] : "UNKNOWN";
}

std::size_t tflite_type_size(TfliteType t) {
  switch (t) {
    case TfliteType::Float32: case TfliteType::Int32: case TfliteType::UInt32: return 4;
    case TfliteType::Float16: case TfliteType::Int16: case TfliteType::UInt16: return 2;
    case TfliteType::UInt8: case TfliteType::Int8: case TfliteType::Bool: return 1;
    case TfliteType::Int64: case TfliteType::UInt64: case TfliteType::Float64:
    case TfliteType::Complex64: return 8;
    case TfliteType::Complex128: return 16;
    default: return 0;
  }
}

std::string tflite_op_name(std::int32_t code) {
  // The codes below 128 of schema.fbs plus DENSIFY-era ones that show up in MediaPipe models.
  static const char* const names[] = {
      "ADD", "AVERAGE_POOL_2D", "CONCATENATION", "CONV_2D", "DEPTHWISE_CONV_2D",
      "DEPTH_TO_SPACE", "DEQUANTIZE", "EMBEDDING_LOOKUP", "FLOOR", "FULLY_CONNECTED",
      "HASHTABLE_LOOKUP", "L2_NORMALIZATION", "L2_POOL_2D", "LOCAL_RESPONSE_NORMALIZATION",
      "LOGISTIC", "LSH_PROJECTION", "LSTM", "MAX_POOL_2D", "MUL", "RELU", "RELU_N1_TO_1",
      "RELU6", "RESHAPE", "RESIZE_BILINEAR", "RNN", "SOFTMAX", "SPACE_TO_DEPTH", "SVDF", "TANH",
      "CONCAT_EMBEDDINGS", "SKIP_GRAM", "CALL", "CUSTOM", "EMBEDDING_LOOKUP_SPARSE", "PAD",
      "UNIDIRECTIONAL_SEQUENCE_RNN", "GATHER", "BATCH_TO_SPACE_ND", "SPACE_TO_BATCH_ND",
      "TRANSPOSE", "MEAN", "SUB", "DIV", "SQUEEZE", "UNIDIRECTIONAL_SEQUENCE_LSTM",
      "STRIDED_SLICE", "BIDIRECTIONAL_SEQUENCE_RNN", "EXP", "TOPK_V2", "SPLIT", "LOG_SOFTMAX",
      "DELEGATE", "BIDIRECTIONAL_SEQUENCE_LSTM", "CAST", "PRELU", "MAXIMUM", "ARG_MAX",
      "MINIMUM", "LESS", "NEG", "PADV2", "GREATER", "GREATER_EQUAL", "LESS_EQUAL", "SELECT",
      "SLICE", "SIN", "TRANSPOSE_CONV", "SPARSE_TO_DENSE", "TILE", "EXPAND_DIMS", "EQUAL",
      "NOT_EQUAL", "LOG", "SUM", "SQRT", "RSQRT", "SHAPE", "POW", "ARG_MIN", "FAKE_QUANT",
      "REDUCE_PROD", "REDUCE_MAX", "PACK", "LOGICAL_OR", "ONE_HOT", "LOGICAL_AND",
      "LOGICAL_NOT", "UNPACK", "REDUCE_MIN", "FLOOR_DIV", "REDUCE_ANY", "SQUARE", "ZEROS_LIKE",
      "FILL", "FLOOR_MOD", "RANGE", "RESIZE_NEAREST_NEIGHBOR", "LEAKY_RELU",
      "SQUARED_DIFFERENCE", "MIRROR_PAD", "ABS", "SPLIT_V", "UNIQUE", "CEIL", "REVERSE_V2",
      "ADD_N", "GATHER_ND", "COS", "WHERE", "RANK", "ELU", "REVERSE_SEQUENCE", "MATRIX_DIAG",
      "QUANTIZE", "MATRIX_SET_DIAG", "ROUND", "HARD_SWISH", "IF", "WHILE",
      "NON_MAX_SUPPRESSION_V4", "NON_MAX_SUPPRESSION_V5", "SCATTER_ND", "SELECT_V2", "DENSIFY",
      "SEGMENT_SUM", "BATCH_MATMUL"};
  if (code >= 0 && code < std::int32_t(sizeof(names) / sizeof(names[0]))) return names[code];
  return "BUILTIN_" + std::to_string(code);
}

std::int64_t TfliteTensor::num_elements() const {
  std::int64_t n = 1;
  for (auto d : shape) n *= d;
  return n;
}

// ---- the parser -----------------------------------------------------------------------------

class TfliteModelParser {
 public:
  TfliteModelParser(TfliteModel& m, const Reader& r) : m_(m), r_(r) {}

  void parse() {
    if (r_.size() < 8) r_.fail(0, "file too short for a FlatBuffer (" + std::to_string(r_.size()) + " bytes)");
    if (std::memcmp(r_.data() + 4, "TFL3", 4) != 0)
      throw InputError(m_.name_, "not a TFLite model (file identifier is not \"TFL3\")");
    const Table model(r_, r_.deref(0, "root table offset"), "Model");
    m_.version_ = model.scalar<std::uint32_t>(slot::model::version, 0);
    if (m_.version_ != 3)
      throw InputError(m_.name_, "unsupported TFLite schema version " + std::to_string(m_.version_) +
                                     " (this reader handles version 3)");
    m_.description_ = model.string(slot::model::description, "Model.description");
    parse_operator_codes(model);
    parse_buffers(model);
    const auto subgraphs = model.tables(slot::model::subgraphs, "Model.subgraphs");
    m_.num_subgraphs_ = subgraphs.size();
    if (subgraphs.empty()) throw InputError(m_.name_, "TFLite model has no subgraph");
    parse_subgraph(subgraphs[0]);
    for (std::size_t i = 0; i < m_.tensors_.size(); ++i) validate_tensor(int(i));
  }

 private:
  struct Code {
    std::int32_t builtin = 0, version = 1;
    std::string custom;
  };

  [[noreturn]] void fail(const std::string& what) const { throw InputError(m_.name_, what); }

  void parse_operator_codes(const Table& model) {
    for (const Table& t : model.tables(slot::model::operator_codes, "Model.operator_codes")) {
      Code c;
      const std::int32_t deprecated = t.scalar<std::int8_t>(slot::opcode::deprecated_builtin_code, 0);
      const std::int32_t extended = t.scalar<std::int32_t>(slot::opcode::builtin_code, 0);
      // Old writers fill only the byte field, new ones both (the byte saturating at 127).
      c.builtin = std::max(deprecated, extended);
      if (c.builtin < 0) r_.fail(t.pos(), "negative builtin operator code " + std::to_string(c.builtin));
      c.version = t.scalar<std::int32_t>(slot::opcode::version, 1);
      c.custom = t.string(slot::opcode::custom_code, "OperatorCode.custom_code");
      codes_.push_back(std::move(c));
    }
  }

  void parse_buffers(const Table& model) {
    for (const Table& b : model.tables(slot::model::buffers, "Model.buffers")) {
      TfliteModel::Range range;
      if (auto v = b.vector(slot::buffer::data, 1, "Buffer.data")) {
        range = {v->pos, v->count};
      } else {
        // Models over 2 GB keep buffers outside the FlatBuffer, at file offsets (> 1 = valid).
        const std::uint64_t off = b.scalar<std::uint64_t>(slot::buffer::offset, 0);
        const std::uint64_t size = b.scalar<std::uint64_t>(slot::buffer::size, 0);
        if (off > 1) {
          if (off > r_.size() || size > r_.size() - off)
            r_.fail(b.pos(), "external buffer range extends past the end of the file");
          range = {std::size_t(off), std::size_t(size)};
        }
      }
      m_.buffers_.push_back(range);
    }
  }

  void parse_subgraph(const Table& sg) {
    const auto tensors = sg.tables(slot::subgraph::tensors, "SubGraph.tensors");
    for (std::size_t i = 0; i < tensors.size(); ++i) m_.tensors_.push_back(parse_tensor(tensors[i], int(i)));
    m_.inputs_ = graph_indices(sg.scalars<std::int32_t>(slot::subgraph::inputs, "SubGraph.inputs"), "input");
    m_.outputs_ = graph_indices(sg.scalars<std::int32_t>(slot::subgraph::outputs, "SubGraph.outputs"), "output");
    const auto ops = sg.tables(slot::subgraph::operators, "SubGraph.operators");
    for (std::size_t k = 0; k < ops.size(); ++k) m_.operators_.push_back(parse_operator(ops[k], int(k)));
  }

  std::vector<int> graph_indices(const std::vector<std::int32_t>& idx, const char* what) const {
    for (auto i : idx)
      if (i < 0 || std::size_t(i) >= m_.tensors_.size())
        fail(std::string("subgraph ") + what + " names tensor " + std::to_string(i) + " of " +
             std::to_string(m_.tensors_.size()));
    return std::vector<int>(idx.begin(), idx.end());
  }

  TfliteTensor parse_tensor(const Table& t, int index) {
    TfliteTensor out;
    out.name = t.string(slot::tensor::name, "Tensor.name");
    for (auto d : t.scalars<std::int32_t>(slot::tensor::shape, "Tensor.shape")) out.shape.push_back(d);
    out.type = static_cast<TfliteType>(t.scalar<std::int8_t>(slot::tensor::type, 0));
    out.buffer = t.scalar<std::uint32_t>(slot::tensor::buffer, 0);
    out.is_variable = t.scalar<bool>(slot::tensor::is_variable, false);
    if (auto q = t.table(slot::tensor::quantization, "QuantizationParameters")) out.quantization = parse_quantization(*q);
    if (auto s = t.table(slot::tensor::sparsity, "SparsityParameters")) out.sparsity = parse_sparsity(*s);
    (void)index;
    return out;
  }

  std::optional<TfliteQuantization> parse_quantization(const Table& q) {
    TfliteQuantization out;
    out.scale = q.scalars<float>(slot::quant::scale, "QuantizationParameters.scale");
    out.zero_point = q.scalars<std::int64_t>(slot::quant::zero_point, "QuantizationParameters.zero_point");
    out.quantized_dimension = q.scalar<std::int32_t>(slot::quant::quantized_dimension, 0);
    if (q.scalar<std::uint8_t>(slot::quant::details_type, 0) != 0)
      fail("custom quantization details are not supported");
    if (out.scale.empty()) return std::nullopt;  // an empty table means "not quantized"
    return out;
  }

  // SparseIndexVector union: 1 Int32Vector, 2 Uint16Vector, 3 Uint8Vector, each {values:[T]}.
  std::vector<std::int32_t> parse_index_vector(const Table& dm, int type_slot, int value_slot,
                                               const char* what) {
    const std::uint8_t type = dm.scalar<std::uint8_t>(type_slot, 0);
    const auto table = dm.table(value_slot, what);
    if (type == 0 || !table) fail(std::string("sparse dimension without ") + what);
    std::vector<std::int32_t> out;
    switch (type) {
      case 1: out = table->scalars<std::int32_t>(0, what); break;
      case 2: for (auto v : table->scalars<std::uint16_t>(0, what)) out.push_back(v); break;
      case 3: for (auto v : table->scalars<std::uint8_t>(0, what)) out.push_back(v); break;
      default: fail(std::string(what) + ": unknown index vector type " + std::to_string(type));
    }
    return out;
  }

  TfliteSparsity parse_sparsity(const Table& s) {
    TfliteSparsity out;
    out.traversal_order = s.scalars<std::int32_t>(slot::sparsity::traversal_order, "SparsityParameters.traversal_order");
    out.block_map = s.scalars<std::int32_t>(slot::sparsity::block_map, "SparsityParameters.block_map");
    for (const Table& dm : s.tables(slot::sparsity::dim_metadata, "DimensionMetadata")) {
      TfliteDimMetadata d;
      const std::int8_t format = dm.scalar<std::int8_t>(slot::dimmeta::format, 0);
      if (format != 0 && format != 1) fail("unknown sparse dimension format " + std::to_string(format));
      d.sparse_csr = format == 1;
      d.dense_size = dm.scalar<std::int32_t>(slot::dimmeta::dense_size, 0);
      if (d.sparse_csr) {
        d.array_segments = parse_index_vector(dm, slot::dimmeta::segments_type, slot::dimmeta::segments, "array_segments");
        d.array_indices = parse_index_vector(dm, slot::dimmeta::indices_type, slot::dimmeta::indices, "array_indices");
      }
      out.dim_metadata.push_back(std::move(d));
    }
    return out;
  }

  TfliteOperator parse_operator(const Table& t, int k) {
    TfliteOperator op;
    const std::uint32_t code_index = t.scalar<std::uint32_t>(slot::op::opcode_index, 0);
    if (code_index >= codes_.size())
      fail("operator " + std::to_string(k) + ": opcode_index " + std::to_string(code_index) +
           " of " + std::to_string(codes_.size()) + " operator codes");
    op.opcode = codes_[code_index].builtin;
    op.version = codes_[code_index].version;
    op.custom_code = codes_[code_index].custom;
    op.inputs = t.scalars<std::int32_t>(slot::op::inputs, "Operator.inputs");
    op.outputs = t.scalars<std::int32_t>(slot::op::outputs, "Operator.outputs");
    const auto n = std::int32_t(m_.tensors_.size());
    for (auto i : op.inputs)
      if (i < -1 || i >= n) fail(op_label(k, op) + ": input tensor " + std::to_string(i) + " of " + std::to_string(n));
    for (auto i : op.outputs)
      if (i < 0 || i >= n) fail(op_label(k, op) + ": output tensor " + std::to_string(i) + " of " + std::to_string(n));
    op.options.type = t.scalar<std::uint8_t>(slot::op::options_type, 0);
    if (auto opt = t.table(slot::op::options, "Operator.builtin_options")) parse_options(*opt, op.options);
    return op;
  }

  static std::string op_label(int k, const TfliteOperator& op) {
    return "operator " + std::to_string(k) + " (" + tflite_op_name(op.opcode) + ")";
  }

  // Reads the option tables we know by their union tag; others are left at their defaults.
  static void parse_options(const Table& t, TfliteOptions& o) {
    auto activation = [&](int s) { return static_cast<TfliteActivation>(t.scalar<std::int8_t>(s, 0)); };
    auto padding = [&] { return static_cast<TflitePadding>(t.scalar<std::int8_t>(0, 0)); };
    switch (o.type) {
      case tflite_options::Conv2D:  // padding, stride_w, stride_h, activation, dilation_w, dilation_h
        o.padding = padding();
        o.stride_w = t.scalar<std::int32_t>(1, 0);
        o.stride_h = t.scalar<std::int32_t>(2, 0);
        o.activation = activation(3);
        o.dilation_w = t.scalar<std::int32_t>(4, 1);
        o.dilation_h = t.scalar<std::int32_t>(5, 1);
        break;
      case tflite_options::DepthwiseConv2D:  // ... depth_multiplier, activation, dilations
        o.padding = padding();
        o.stride_w = t.scalar<std::int32_t>(1, 0);
        o.stride_h = t.scalar<std::int32_t>(2, 0);
        o.depth_multiplier = t.scalar<std::int32_t>(3, 0);
        o.activation = activation(4);
        o.dilation_w = t.scalar<std::int32_t>(5, 1);
        o.dilation_h = t.scalar<std::int32_t>(6, 1);
        break;
      case tflite_options::Pool2D:  // padding, stride_w, stride_h, filter_width, filter_height, act
        o.padding = padding();
        o.stride_w = t.scalar<std::int32_t>(1, 0);
        o.stride_h = t.scalar<std::int32_t>(2, 0);
        o.filter_w = t.scalar<std::int32_t>(3, 0);
        o.filter_h = t.scalar<std::int32_t>(4, 0);
        o.activation = activation(5);
        break;
      case tflite_options::Concatenation:  // axis, activation
        o.axis = t.scalar<std::int32_t>(0, 0);
        o.activation = activation(1);
        break;
      case tflite_options::Add:  // activation, pot_scale_int16
        o.activation = activation(0);
        break;
      case tflite_options::ResizeBilinear:  // new_height (dep.), new_width (dep.), align, half
        o.align_corners = t.scalar<bool>(2, false);
        o.half_pixel_centers = t.scalar<bool>(3, false);
        break;
      case tflite_options::Reshape:
        o.new_shape = t.scalars<std::int32_t>(0, "ReshapeOptions.new_shape");
        break;
      case tflite_options::DepthToSpace:
        o.block_size = t.scalar<std::int32_t>(0, 0);
        break;
      default:
        break;
    }
  }

  // Graph-level checks of one tensor: buffer index, shape, data size, sparsity, quantization.
  void validate_tensor(int i) {
    TfliteTensor& t = m_.tensors_[std::size_t(i)];
    const std::string label = tensor_label(i, t);
    if (static_cast<int>(t.type) < 0 || static_cast<int>(t.type) > static_cast<int>(TfliteType::Int4))
      fail(label + ": unknown tensor type " + std::to_string(int(t.type)));
    if (t.buffer >= m_.buffers_.size() && !(t.buffer == 0 && m_.buffers_.empty()))
      fail(label + ": buffer " + std::to_string(t.buffer) + " of " + std::to_string(m_.buffers_.size()));
    if (t.shape.size() > kMaxRank) fail(label + ": rank " + std::to_string(t.shape.size()));
    std::int64_t count = 1;
    for (auto d : t.shape) {
      if (d < 0) fail(label + ": negative dimension in shape " + shape_string(t.shape));
      if (d > 0 && count > kMaxElements / d) fail(label + ": shape " + shape_string(t.shape) + " is too large");
      count *= d;
    }
    const std::size_t bytes = m_.buffers_.empty() ? 0 : m_.buffers_[t.buffer].size;
    const std::size_t elem = tflite_type_size(t.type);
    if (bytes > 0) {
      if (elem == 0) fail(label + ": constant data of type " + tflite_type_name(t.type) + " is not supported");
      if (t.sparsity) {
        if (bytes % elem != 0) fail(label + ": sparse values are not a whole number of elements");
        const std::int64_t expected = sparse_stored_count(t.shape, *t.sparsity, [&](const std::string& w) { fail(label + ": " + w); });
        if (std::uint64_t(expected) != bytes / elem)
          fail(label + ": sparsity metadata describes " + std::to_string(expected) + " stored values, buffer holds " +
               std::to_string(bytes / elem));
      } else if (std::uint64_t(count) * elem != bytes) {
        fail(label + ": buffer holds " + std::to_string(bytes) + " bytes, shape " + shape_string(t.shape) + " " +
             tflite_type_name(t.type) + " needs " + std::to_string(std::uint64_t(count) * elem));
      }
    } else if (t.sparsity) {
      fail(label + ": sparse tensor without data");
    }
    if (t.quantization) validate_quantization(label, t);
  }

  void validate_quantization(const std::string& label, const TfliteTensor& t) const {
    const auto& q = *t.quantization;
    if (!q.zero_point.empty() && q.zero_point.size() != q.scale.size())
      fail(label + ": " + std::to_string(q.scale.size()) + " scales but " + std::to_string(q.zero_point.size()) + " zero points");
    if (q.scale.size() > 1) {
      if (q.quantized_dimension < 0 || std::size_t(q.quantized_dimension) >= t.shape.size())
        fail(label + ": quantized_dimension " + std::to_string(q.quantized_dimension) + " outside rank " + std::to_string(t.shape.size()));
      if (std::int64_t(q.scale.size()) != t.shape[std::size_t(q.quantized_dimension)])
        fail(label + ": " + std::to_string(q.scale.size()) + " per-channel scales for dimension of size " +
             std::to_string(t.shape[std::size_t(q.quantized_dimension)]));
    }
  }

  TfliteModel& m_;
  const Reader& r_;
  std::vector<Code> codes_;
};

// ---- TfliteModel ----------------------------------------------------------------------------

TfliteModel TfliteModel::load(const std::string& path) { return parse(read_file(path), path); }

TfliteModel TfliteModel::parse(std::string bytes, const std::string& name) {
  TfliteModel m;
  m.name_ = name;
  auto shared = std::make_shared<const std::string>(std::move(bytes));
  m.bytes_ = shared;
  const Reader reader(*shared, m.name_);
  TfliteModelParser(m, reader).parse();
  return m;
}

std::vector<TfliteTensorInfo> TfliteModel::inputs() const {
  std::vector<TfliteTensorInfo> out;
  for (int i : inputs_) out.push_back({tensors_[std::size_t(i)].name, tensors_[std::size_t(i)].shape, tensors_[std::size_t(i)].type, i});
  return out;
}

std::vector<TfliteTensorInfo> TfliteModel::outputs() const {
  std::vector<TfliteTensorInfo> out;
  for (int i : outputs_) out.push_back({tensors_[std::size_t(i)].name, tensors_[std::size_t(i)].shape, tensors_[std::size_t(i)].type, i});
  return out;
}

TfliteModel::Bytes TfliteModel::tensor_data(int i) const {
  if (i < 0 || std::size_t(i) >= tensors_.size()) return {};
  const auto b = tensors_[std::size_t(i)].buffer;
  if (b >= buffers_.size() || buffers_[b].size == 0) return {};
  return {reinterpret_cast<const std::uint8_t*>(bytes_->data()) + buffers_[b].offset, buffers_[b].size};
}

std::map<std::string, int> TfliteModel::op_counts() const {
  std::map<std::string, int> counts;
  for (const auto& op : operators_) ++counts[tflite_op_name(op.opcode)];
  return counts;
}

}  // namespace oad2d::vision
