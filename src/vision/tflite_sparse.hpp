#pragma once
// TFLite's sparse tensor format (SparsityParameters in schema.fbs), torch-free: validation of
// the metadata against the dense shape, and densification of the stored values (what the
// DENSIFY operator does; the executor folds it at load).
//
// A dense tensor of shape (d0..dn-1), optionally split into blocks by k block dimensions
// (block_map[j] = the original dimension that block dimension n+j splits; its block size is
// the dense_size of the traversal level that visits n+j), is visited in traversal_order
// (n + k levels). Level l is DENSE (dense_size positions, all stored) or SPARSE_CSR: for every
// position p of the previous level, array_indices[array_segments[p] .. array_segments[p+1])
// are the coordinates at this level that hold values. The stored values follow the visiting
// order. Example (the pose detector's weights): shape [16,1,1,24], traversal (0,1,2,3), levels
// DENSE 16, DENSE 1, DENSE 1, SPARSE_CSR → a CSR matrix of 16 rows × 24 columns.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "oad2d/vision/tflite_model.hpp"

namespace oad2d::vision {

// Called with a description of what is wrong; must throw.
using SparseFail = std::function<void(const std::string&)>;

// Checks the metadata (permutations, block sizes, dense sizes, monotone segments, indices in
// range) and returns how many values it says are stored.
std::int64_t sparse_stored_count(const std::vector<std::int64_t>& shape, const TfliteSparsity& s,
                                 const SparseFail& fail);

// Scatters `values` (stored order, `elem_size` bytes each; count must match
// sparse_stored_count) into a zero-filled dense row-major buffer of `shape`.
std::vector<std::uint8_t> densify(const std::vector<std::int64_t>& shape, const TfliteSparsity& s,
                                  const std::uint8_t* values, std::size_t value_bytes,
                                  std::size_t elem_size, const SparseFail& fail);

}  // namespace oad2d::vision
