#pragma once
// TfliteModel: our own reader for TensorFlow Lite model files, torch-free (no TensorFlow, no
// flatbuffers library). Only the parts of the schema that running a float graph needs are read;
// the executor that runs them is tflite_executor.hpp.
//
// File format (tensorflow/lite/schema/schema.fbs, schema version 3): a FlatBuffer whose bytes
// 4..7 are the file identifier "TFL3". Bytes 0..3 hold the offset of the root table, Model.
// A table starts with a signed 32-bit offset back to its vtable; the vtable is
//   u16 vtable_size, u16 table_size, u16 field_offset[n]   (0 = field absent → schema default).
// Offset-typed fields (tables, vectors, strings) hold a u32 relative to the field's own
// position; a vector is u32 length followed by the elements; a string is a vector of bytes
// followed by a NUL. A union field takes two slots: a u8 type tag, then the table offset.
// All values are little-endian.
//
// Tables read (field slots in schema order):
//   Model          version, operator_codes, subgraphs[0], description, buffers
//   OperatorCode   deprecated_builtin_code (i8), custom_code, version, builtin_code (i32);
//                  the builtin is max(deprecated_builtin_code, builtin_code), as TFLite does
//   SubGraph       tensors, inputs, outputs, operators, name
//   Tensor         shape, type, buffer, name, quantization, is_variable, sparsity
//   Operator       opcode_index, inputs, outputs, builtin_options (union)
//   Buffer         data, or (offset, size) into the file for models over 2 GB
//   QuantizationParameters, SparsityParameters, DimensionMetadata, Int32/Uint16/Uint8Vector,
//   Conv2D, DepthwiseConv2D, Pool2D, Concatenation, Add, Reshape, ResizeBilinear,
//   DepthToSpace options.
//
// Every offset and size is checked against the file before it is read (vtable bounds, field
// extents, vector lengths, string lengths, buffer ranges), and the model is then checked as a
// graph: tensor and buffer indices in range, shapes non-negative and not overflowing, constant
// data exactly shape × element size, sparsity metadata consistent with the shape and with the
// number of stored values, quantization parameters per channel. Any violation throws
// oad2d::InputError naming the file (and the byte offset or the tensor/operator); a corrupt file
// never crashes the reader.
//
//   auto model = oad2d::vision::TfliteModel::load("pose_landmark_lite.tflite");
//   for (const auto& in : model.inputs()) std::cout << in.name << "\n";   // "input_1" [1,256,256,3]
//   oad2d::vision::TfliteExecutor exec(model);                            // tflite_executor.hpp
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace oad2d::vision {

// TensorType in the schema.
enum class TfliteType : std::int8_t {
  Float32 = 0, Float16 = 1, Int32 = 2, UInt8 = 3, Int64 = 4, String = 5, Bool = 6, Int16 = 7,
  Complex64 = 8, Int8 = 9, Float64 = 10, Complex128 = 11, UInt64 = 12, Resource = 13,
  Variant = 14, UInt32 = 15, UInt16 = 16, Int4 = 17,
};
const char* tflite_type_name(TfliteType t);  // "FLOAT32", ...
// Bytes per element; 0 for types without a fixed element size (STRING, RESOURCE, VARIANT, INT4).
std::size_t tflite_type_size(TfliteType t);

// BuiltinOperator codes that the executor knows (the schema has ~200; names for all of those
// we print come from tflite_op_name).
namespace tflite_op {
constexpr std::int32_t ADD = 0, AVERAGE_POOL_2D = 1, CONCATENATION = 2, CONV_2D = 3,
                       DEPTHWISE_CONV_2D = 4, DEPTH_TO_SPACE = 5, DEQUANTIZE = 6,
                       LOGISTIC = 14, MAX_POOL_2D = 17, RELU = 19, RELU6 = 21, RESHAPE = 22,
                       RESIZE_BILINEAR = 23, CUSTOM = 32, PAD = 34, DENSIFY = 124;
}  // namespace tflite_op
// "CONV_2D"; custom operators are "CUSTOM"; unknown codes "BUILTIN_<n>".
std::string tflite_op_name(std::int32_t code);

// BuiltinOptions union tags of the option tables we read.
namespace tflite_options {
constexpr std::uint8_t NONE = 0, Conv2D = 1, DepthwiseConv2D = 2, Pool2D = 5, Concatenation = 10,
                       Add = 11, ResizeBilinear = 15, Reshape = 17, Pad = 22, DepthToSpace = 94,
                       Densify = 99;
}  // namespace tflite_options

enum class TflitePadding : std::int8_t { Same = 0, Valid = 1 };
enum class TfliteActivation : std::int8_t {
  None = 0, Relu = 1, ReluN1To1 = 2, Relu6 = 3, Tanh = 4, SignBit = 5,
};

// f = scale * (q - zero_point), per tensor (one scale) or per channel along quantized_dimension.
struct TfliteQuantization {
  std::vector<float> scale;
  std::vector<std::int64_t> zero_point;
  std::int32_t quantized_dimension = 0;
};

// TFLite's sparse tensor format (a variant of TACO): the dense tensor with dims d0..dn-1,
// optionally blocked with k block dims dn..dn+k-1, is traversed in traversal_order (n + k
// entries); block_map[j] says which original dim block dim n+j splits. dim_metadata has one
// entry per traversal level: DENSE (dense_size entries, implicit) or SPARSE_CSR (array_segments
// = row pointers into array_indices, one segment per position of the previous level).
struct TfliteDimMetadata {
  bool sparse_csr = false;
  std::int32_t dense_size = 0;
  std::vector<std::int32_t> array_segments;
  std::vector<std::int32_t> array_indices;
};
struct TfliteSparsity {
  std::vector<std::int32_t> traversal_order;
  std::vector<std::int32_t> block_map;
  std::vector<TfliteDimMetadata> dim_metadata;
};

struct TfliteTensor {
  std::string name;
  std::vector<std::int64_t> shape;
  TfliteType type = TfliteType::Float32;
  std::uint32_t buffer = 0;  // index into the model's buffers; 0 = no data (by convention)
  bool is_variable = false;
  std::optional<TfliteQuantization> quantization;  // only when it has scales
  std::optional<TfliteSparsity> sparsity;          // the data holds only the stored values
  std::int64_t num_elements() const;               // of the (dense) shape
};

// The builtin options the executor reads, flattened; fields keep the schema defaults when the
// operator has no options table or the field is absent.
struct TfliteOptions {
  std::uint8_t type = tflite_options::NONE;  // BuiltinOptions union tag as stored
  TflitePadding padding = TflitePadding::Same;
  std::int32_t stride_w = 0, stride_h = 0;
  std::int32_t dilation_w = 1, dilation_h = 1;
  std::int32_t filter_w = 0, filter_h = 0;  // Pool2D
  std::int32_t depth_multiplier = 0;        // DepthwiseConv2D (redundant with the shapes)
  TfliteActivation activation = TfliteActivation::None;
  std::int32_t axis = 0;                    // Concatenation
  std::vector<std::int32_t> new_shape;      // Reshape (may be empty; the shape input rules)
  bool align_corners = false, half_pixel_centers = false;  // ResizeBilinear
  std::int32_t block_size = 0;              // DepthToSpace
};

struct TfliteOperator {
  std::int32_t opcode = 0;   // builtin code (tflite_op), resolved through operator_codes
  std::int32_t version = 1;  // operator version from its OperatorCode
  std::string custom_code;   // for CUSTOM
  std::vector<std::int32_t> inputs, outputs;  // tensor indices; -1 = optional input left out
  TfliteOptions options;
};

struct TfliteTensorInfo {
  std::string name;
  std::vector<std::int64_t> shape;
  TfliteType type = TfliteType::Float32;
  int index = 0;  // tensor index in the subgraph
};

class TfliteModel {
 public:
  // Reads and validates a .tflite file; InputError naming `path` on any problem.
  static TfliteModel load(const std::string& path);
  // Same from bytes in memory; `name` is used in error messages only.
  static TfliteModel parse(std::string bytes, const std::string& name);

  const std::string& name() const { return name_; }
  std::uint32_t schema_version() const { return version_; }
  const std::string& description() const { return description_; }
  std::size_t num_subgraphs() const { return num_subgraphs_; }  // only subgraph 0 is read

  std::vector<TfliteTensorInfo> inputs() const;
  std::vector<TfliteTensorInfo> outputs() const;
  const std::vector<int>& input_indices() const { return inputs_; }
  const std::vector<int>& output_indices() const { return outputs_; }
  const std::vector<TfliteTensor>& tensors() const { return tensors_; }
  const std::vector<TfliteOperator>& operators() const { return operators_; }

  // The constant data of tensor i (little-endian, as stored; for sparse tensors the stored
  // values only); empty when the tensor has none.
  struct Bytes {
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
  };
  Bytes tensor_data(int i) const;
  bool has_data(int i) const { return tensor_data(i).size > 0; }

  // Operator name → count, e.g. {"CONV_2D": 54, "DEQUANTIZE": 176, ...}.
  std::map<std::string, int> op_counts() const;

 private:
  struct Range {
    std::size_t offset = 0, size = 0;
  };
  std::string name_, description_;
  std::shared_ptr<const std::string> bytes_;  // the whole file; buffers point into it
  std::uint32_t version_ = 0;
  std::size_t num_subgraphs_ = 0;
  std::vector<Range> buffers_;
  std::vector<TfliteTensor> tensors_;
  std::vector<TfliteOperator> operators_;
  std::vector<int> inputs_, outputs_;

  friend class TfliteModelParser;
};

}  // namespace oad2d::vision
