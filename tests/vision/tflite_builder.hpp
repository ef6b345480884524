#pragma once
// A minimal FlatBuffer writer and a TFLite model builder on top of it, for tests: hand-made
// models that exercise one operator at a time, and malformed files. Written from the format
// description in src/vision/tflite_model.hpp (no flatbuffers library).
//
// Layout: objects are written front to back, a parent before its children, so that every
// uoffset points forward as the format requires; a table's vtable sits just before it.
//
//   oad2d::test::TfliteBuilder b;
//   int x = b.tensor("x", {1, 4, 4, 2});
//   int w = b.constant("w", {3, 1, 1, 2}, std::vector<float>{...});
//   int y = b.tensor("y", {1, 4, 4, 3});
//   b.op(oad2d::vision::tflite_op::CONV_2D, {x, w, -1}, {y}, 1, conv_options(...));
//   std::string bytes = b.finish({x}, {y});
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace oad2d::test {

// ---- generic FlatBuffer tree ---------------------------------------------------------------

class FbNode;
using FbRef = std::shared_ptr<FbNode>;

class FbNode {
 public:
  enum class Kind { Table, Bytes, Tables };

  static FbRef table() { return FbRef(new FbNode(Kind::Table)); }
  // A vector of scalars given as raw little-endian bytes (count = bytes / elem).
  static FbRef bytes(std::vector<std::uint8_t> data, std::size_t elem, std::size_t align = 4) {
    FbRef n(new FbNode(Kind::Bytes));
    n->data_ = std::move(data);
    n->elem_ = elem;
    n->align_ = align;
    return n;
  }
  template <class T> static FbRef vec(const std::vector<T>& v, std::size_t align = 4) {
    std::vector<std::uint8_t> b(v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
    return bytes(std::move(b), sizeof(T), align);
  }
  static FbRef str(const std::string& s) {
    std::vector<std::uint8_t> b(s.begin(), s.end());
    FbRef n = bytes(std::move(b), 1);
    n->nul_ = true;
    return n;
  }
  static FbRef tables(std::vector<FbRef> items) {
    FbRef n(new FbNode(Kind::Tables));
    n->items_ = std::move(items);
    return n;
  }

  // Table fields, by slot (schema field index; a union takes two slots).
  template <class T> FbNode& scalar(int slot, T v) {
    std::vector<std::uint8_t> b(sizeof(T));
    std::memcpy(b.data(), &v, sizeof(T));
    fields_[slot] = Field{std::move(b), nullptr};
    return *this;
  }
  FbNode& child(int slot, FbRef c) {
    fields_[slot] = Field{{}, std::move(c)};
    return *this;
  }

  // Appends this object (and then its children) to `out`; returns the position that offsets
  // to it must point at.
  std::size_t write(std::vector<std::uint8_t>& out) const {
    switch (kind_) {
      case Kind::Table: return write_table(out);
      case Kind::Bytes: return write_bytes(out);
      default: return write_tables(out);
    }
  }

 private:
  struct Field {
    std::vector<std::uint8_t> inline_bytes;  // scalar value, or empty for a child offset
    FbRef child;
  };
  explicit FbNode(Kind k) : kind_(k) {}

  static void pad_to(std::vector<std::uint8_t>& out, std::size_t align) {
    while (out.size() % align) out.push_back(0);
  }
  static void put_u32(std::vector<std::uint8_t>& out, std::size_t at, std::uint32_t v) {
    std::memcpy(out.data() + at, &v, 4);
  }
  static void append_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    out.resize(out.size() + 4);
    put_u32(out, out.size() - 4, v);
  }

  std::size_t write_table(std::vector<std::uint8_t>& out) const {
    // Inline layout: soffset, then fields in slot order, each aligned to its size.
    std::map<int, std::size_t> offset;
    std::size_t size = 4;
    for (const auto& [slot, f] : fields_) {
      const std::size_t n = f.child ? 4 : f.inline_bytes.size();
      while (size % n) ++size;
      offset[slot] = size;
      size += n;
    }
    const int max_slot = fields_.empty() ? -1 : fields_.rbegin()->first;
    const std::size_t vt_size = 4 + 2 * std::size_t(max_slot + 1);
    pad_to(out, 2);
    const std::size_t vt = out.size();
    std::vector<std::uint16_t> vtable(vt_size / 2, 0);
    vtable[0] = std::uint16_t(vt_size);
    vtable[1] = std::uint16_t(size);
    for (const auto& [slot, off] : offset) vtable[2 + std::size_t(slot)] = std::uint16_t(off);
    out.resize(out.size() + vt_size);
    std::memcpy(out.data() + vt, vtable.data(), vt_size);
    pad_to(out, 8);
    const std::size_t table = out.size();
    out.resize(out.size() + size, 0);
    const std::int32_t soffset = std::int32_t(table - vt);
    std::memcpy(out.data() + table, &soffset, 4);
    for (const auto& [slot, f] : fields_)
      if (!f.child) std::memcpy(out.data() + table + offset[slot], f.inline_bytes.data(), f.inline_bytes.size());
    for (const auto& [slot, f] : fields_) {
      if (!f.child) continue;
      const std::size_t field = table + offset[slot];
      const std::size_t target = f.child->write(out);
      put_u32(out, field, std::uint32_t(target - field));
    }
    return table;
  }

  std::size_t write_bytes(std::vector<std::uint8_t>& out) const {
    // The length sits just before the data, which is aligned to align_.
    while ((out.size() + 4) % align_) out.push_back(0);
    const std::size_t at = out.size();
    append_u32(out, std::uint32_t(data_.size() / elem_));
    out.insert(out.end(), data_.begin(), data_.end());
    if (nul_) out.push_back(0);
    return at;
  }

  std::size_t write_tables(std::vector<std::uint8_t>& out) const {
    pad_to(out, 4);
    const std::size_t at = out.size();
    append_u32(out, std::uint32_t(items_.size()));
    const std::size_t slots = out.size();
    out.resize(out.size() + 4 * items_.size(), 0);
    for (std::size_t i = 0; i < items_.size(); ++i) {
      const std::size_t field = slots + 4 * i;
      const std::size_t target = items_[i]->write(out);
      put_u32(out, field, std::uint32_t(target - field));
    }
    return at;
  }

  Kind kind_;
  std::map<int, Field> fields_;
  std::vector<std::uint8_t> data_;
  std::size_t elem_ = 1, align_ = 4;
  bool nul_ = false;
  std::vector<FbRef> items_;
};

// ---- TFLite model builder ------------------------------------------------------------------

struct SparseLevel {
  bool csr = false;
  std::int32_t dense_size = 0;
  std::vector<std::int32_t> segments, indices;  // written as Int32Vector (or Uint8Vector, see below)
  bool uint8_indices = false;
};

class TfliteBuilder {
 public:
  // TensorType codes (schema.fbs).
  static constexpr std::int8_t kFloat32 = 0, kFloat16 = 1, kInt32 = 2, kUInt8 = 3, kInt8 = 9;

  int tensor(const std::string& name, std::vector<std::int32_t> shape, std::int8_t type = kFloat32) {
    return add_tensor(name, std::move(shape), type, {});
  }
  int constant(const std::string& name, std::vector<std::int32_t> shape, const std::vector<float>& v) {
    return add_tensor(name, std::move(shape), kFloat32, raw(v));
  }
  int constant_i32(const std::string& name, std::vector<std::int32_t> shape, const std::vector<std::int32_t>& v) {
    return add_tensor(name, std::move(shape), kInt32, raw(v));
  }
  int constant_f16(const std::string& name, std::vector<std::int32_t> shape, const std::vector<std::uint16_t>& v) {
    return add_tensor(name, std::move(shape), kFloat16, raw(v));
  }
  int constant_raw(const std::string& name, std::vector<std::int32_t> shape, std::int8_t type, std::vector<std::uint8_t> data) {
    return add_tensor(name, std::move(shape), type, std::move(data));
  }
  // A sparse constant: `values` are the stored values (raw bytes), the rest the metadata.
  int sparse(const std::string& name, std::vector<std::int32_t> shape, std::int8_t type, std::vector<std::uint8_t> values,
             std::vector<std::int32_t> traversal, std::vector<std::int32_t> block_map, std::vector<SparseLevel> levels) {
    const int t = add_tensor(name, std::move(shape), type, std::move(values));
    FbRef sp = FbNode::table();
    sp->child(0, FbNode::vec(traversal));
    if (!block_map.empty()) sp->child(1, FbNode::vec(block_map));
    std::vector<FbRef> dims;
    for (const auto& l : levels) {
      FbRef d = FbNode::table();
      d->scalar<std::int8_t>(0, l.csr ? 1 : 0).scalar<std::int32_t>(1, l.dense_size);
      if (l.csr) {
        d->scalar<std::uint8_t>(2, 1).child(3, int_vector(l.segments, false));
        d->scalar<std::uint8_t>(4, l.uint8_indices ? 3 : 1).child(5, int_vector(l.indices, l.uint8_indices));
      }
      dims.push_back(d);
    }
    sp->child(2, FbNode::tables(dims));
    tensors_[std::size_t(t)]->child(6, sp);
    return t;
  }
  void quantize(int t, std::vector<float> scale, std::vector<std::int64_t> zero_point, std::int32_t dim = 0) {
    FbRef q = FbNode::table();
    q->child(2, FbNode::vec(scale)).child(3, FbNode::vec(zero_point, 8)).scalar<std::int32_t>(6, dim);
    tensors_[std::size_t(t)]->child(4, q);
  }

  // options_type = BuiltinOptions union tag; options may be null.
  void op(std::int32_t opcode, std::vector<std::int32_t> inputs, std::vector<std::int32_t> outputs,
          std::uint8_t options_type = 0, FbRef options = nullptr) {
    FbRef o = FbNode::table();
    o->scalar<std::uint32_t>(0, opcode_index(opcode)).child(1, FbNode::vec(inputs)).child(2, FbNode::vec(outputs));
    if (options_type) o->scalar<std::uint8_t>(3, options_type);
    if (options) o->child(4, options);
    ops_.push_back(o);
  }

  std::string finish(const std::vector<std::int32_t>& inputs, const std::vector<std::int32_t>& outputs) const {
    FbRef sg = FbNode::table();
    sg->child(0, FbNode::tables(tensors_)).child(1, FbNode::vec(inputs)).child(2, FbNode::vec(outputs));
    sg->child(3, FbNode::tables(ops_)).child(4, FbNode::str("main"));
    std::vector<FbRef> codes;
    for (auto c : codes_) {
      FbRef oc = FbNode::table();
      oc->scalar<std::int8_t>(0, std::int8_t(c < 127 ? c : 127)).scalar<std::int32_t>(2, 1).scalar<std::int32_t>(3, c);
      codes.push_back(oc);
    }
    std::vector<FbRef> buffers;
    for (const auto& b : buffers_) {
      FbRef t = FbNode::table();
      if (!b.empty()) t->child(0, FbNode::bytes(b, 1, 16));
      buffers.push_back(t);
    }
    FbRef model = FbNode::table();
    model->scalar<std::uint32_t>(0, 3).child(1, FbNode::tables(codes)).child(2, FbNode::tables({sg}));
    model->child(3, FbNode::str("oad2d test model")).child(4, FbNode::tables(buffers));
    std::vector<std::uint8_t> out(8, 0);
    std::memcpy(out.data() + 4, "TFL3", 4);
    const std::size_t root = model->write(out);
    const std::uint32_t r = std::uint32_t(root);
    std::memcpy(out.data(), &r, 4);
    return std::string(out.begin(), out.end());
  }

  template <class T> static std::vector<std::uint8_t> raw(const std::vector<T>& v) {
    std::vector<std::uint8_t> b(v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
    return b;
  }

 private:
  int add_tensor(const std::string& name, std::vector<std::int32_t> shape, std::int8_t type, std::vector<std::uint8_t> data) {
    FbRef t = FbNode::table();
    std::uint32_t buffer = 0;
    if (!data.empty()) {
      buffer = std::uint32_t(buffers_.size());
      buffers_.push_back(std::move(data));
    }
    t->child(0, FbNode::vec(shape)).scalar<std::int8_t>(1, type).scalar<std::uint32_t>(2, buffer).child(3, FbNode::str(name));
    tensors_.push_back(t);
    return int(tensors_.size() - 1);
  }
  static FbRef int_vector(const std::vector<std::int32_t>& v, bool as_uint8) {
    FbRef t = FbNode::table();
    if (as_uint8) {
      std::vector<std::uint8_t> b(v.begin(), v.end());
      t->child(0, FbNode::vec(b));
    } else {
      t->child(0, FbNode::vec(v));
    }
    return t;
  }
  std::uint32_t opcode_index(std::int32_t code) {
    for (std::size_t i = 0; i < codes_.size(); ++i)
      if (codes_[i] == code) return std::uint32_t(i);
    codes_.push_back(code);
    return std::uint32_t(codes_.size() - 1);
  }

  std::vector<FbRef> tensors_, ops_;
  std::vector<std::vector<std::uint8_t>> buffers_{{}};  // buffer 0: the empty sentinel
  std::vector<std::int32_t> codes_;
};

// Option tables (field slots as in schema.fbs).
inline FbRef conv_options(std::int8_t padding, std::int32_t stride_w, std::int32_t stride_h, std::int8_t activation = 0,
                          std::int32_t dilation_w = 1, std::int32_t dilation_h = 1) {
  FbRef o = FbNode::table();
  o->scalar<std::int8_t>(0, padding).scalar<std::int32_t>(1, stride_w).scalar<std::int32_t>(2, stride_h);
  o->scalar<std::int8_t>(3, activation).scalar<std::int32_t>(4, dilation_w).scalar<std::int32_t>(5, dilation_h);
  return o;
}
inline FbRef depthwise_options(std::int8_t padding, std::int32_t stride_w, std::int32_t stride_h, std::int32_t multiplier,
                               std::int8_t activation = 0) {
  FbRef o = FbNode::table();
  o->scalar<std::int8_t>(0, padding).scalar<std::int32_t>(1, stride_w).scalar<std::int32_t>(2, stride_h);
  o->scalar<std::int32_t>(3, multiplier).scalar<std::int8_t>(4, activation);
  return o;
}
inline FbRef pool_options(std::int8_t padding, std::int32_t stride, std::int32_t filter) {
  FbRef o = FbNode::table();
  o->scalar<std::int8_t>(0, padding).scalar<std::int32_t>(1, stride).scalar<std::int32_t>(2, stride);
  o->scalar<std::int32_t>(3, filter).scalar<std::int32_t>(4, filter);
  return o;
}
inline FbRef activation_options(std::int8_t activation) {  // AddOptions
  FbRef o = FbNode::table();
  o->scalar<std::int8_t>(0, activation);
  return o;
}
inline FbRef concat_options(std::int32_t axis, std::int8_t activation = 0) {
  FbRef o = FbNode::table();
  o->scalar<std::int32_t>(0, axis).scalar<std::int8_t>(1, activation);
  return o;
}
inline FbRef resize_options(bool align_corners, bool half_pixel) {
  FbRef o = FbNode::table();
  o->scalar<std::uint8_t>(2, align_corners).scalar<std::uint8_t>(3, half_pixel);
  return o;
}
inline FbRef block_options(std::int32_t block) {  // DepthToSpaceOptions
  FbRef o = FbNode::table();
  o->scalar<std::int32_t>(0, block);
  return o;
}

}  // namespace oad2d::test
