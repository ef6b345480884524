// Sparse tensor metadata checks and densification; the format is described in tflite_sparse.hpp.
#include "oad2d/vision/tflite_sparse.hpp"

#include <cstring>
#include <stdexcept>

namespace oad2d::vision {

namespace {

[[noreturn]] void raise(const SparseFail& fail, const std::string& what) {
  fail(what);
  throw std::logic_error("SparseFail returned: " + what);  // the callback must throw
}

// The shape of the traversal: per level, its original dimension and its extent; per original
// dimension, its block size and the level of its block dimension (-1 = not blocked).
struct Layout {
  std::vector<std::int64_t> level_size;
  std::vector<int> level_dim;
  std::vector<std::int64_t> block_size;
  std::vector<int> block_level;
  std::vector<int> dim_level;  // level visiting original dimension d (d < n)
};

Layout layout_of(const std::vector<std::int64_t>& shape, const TfliteSparsity& s, const SparseFail& fail) {
  const std::size_t n = shape.size(), k = s.block_map.size(), levels = n + k;
  if (s.traversal_order.size() != levels)
    raise(fail, "traversal_order has " + std::to_string(s.traversal_order.size()) + " entries for rank " +
                    std::to_string(n) + " with " + std::to_string(k) + " block dimensions");
  if (s.dim_metadata.size() != levels)
    raise(fail, "dim_metadata has " + std::to_string(s.dim_metadata.size()) + " entries, expected " + std::to_string(levels));
  Layout L;
  L.level_size.assign(levels, 0);
  L.level_dim.assign(levels, -1);
  L.block_size.assign(n, 1);
  L.block_level.assign(n, -1);
  L.dim_level.assign(n, -1);
  std::vector<int> seen(levels, 0);
  for (std::size_t l = 0; l < levels; ++l) {
    const std::int32_t d = s.traversal_order[l];
    // The first n levels permute the original dims, the last k the block dims.
    const bool ok = l < n ? (d >= 0 && std::size_t(d) < n) : (std::size_t(d) >= n && std::size_t(d) < levels);
    if (!ok || seen[std::size_t(d)]++) raise(fail, "traversal_order is not a valid permutation");
    L.level_dim[l] = d;
    if (std::size_t(d) < n) L.dim_level[std::size_t(d)] = int(l);
  }
  for (std::size_t j = 0; j < k; ++j) {
    const std::int32_t d = s.block_map[j];
    if (d < 0 || std::size_t(d) >= n || L.block_level[std::size_t(d)] >= 0) raise(fail, "invalid block_map");
    int level = -1;
    for (std::size_t l = n; l < levels; ++l)
      if (std::size_t(L.level_dim[l]) == n + j) level = int(l);
    const auto& meta = s.dim_metadata[std::size_t(level)];
    if (meta.sparse_csr || meta.dense_size <= 0 || shape[std::size_t(d)] % meta.dense_size != 0)
      raise(fail, "block dimension " + std::to_string(n + j) + " must be dense with a size dividing dimension " + std::to_string(d));
    L.block_size[std::size_t(d)] = meta.dense_size;
    L.block_level[std::size_t(d)] = level;
  }
  for (std::size_t l = 0; l < levels; ++l) {
    const std::size_t d = std::size_t(L.level_dim[l]);
    L.level_size[l] = d < n ? shape[d] / L.block_size[d] : L.block_size[std::size_t(s.block_map[d - n])];
  }
  return L;
}

}  // namespace

std::int64_t sparse_stored_count(const std::vector<std::int64_t>& shape, const TfliteSparsity& s,
                                 const SparseFail& fail) {
  const Layout L = layout_of(shape, s, fail);
  std::int64_t positions = 1;  // positions of the previous level
  for (std::size_t l = 0; l < L.level_size.size(); ++l) {
    const auto& m = s.dim_metadata[l];
    const std::int64_t size = L.level_size[l];
    if (!m.sparse_csr) {
      if (m.dense_size != size)
        raise(fail, "dense level " + std::to_string(l) + " has dense_size " + std::to_string(m.dense_size) +
                        ", the shape says " + std::to_string(size));
      positions *= size;  // ≤ the dense element count, which the caller bounded
      continue;
    }
    const auto& seg = m.array_segments;
    const auto& idx = m.array_indices;
    if (std::int64_t(seg.size()) != positions + 1)
      raise(fail, "sparse level " + std::to_string(l) + " has " + std::to_string(seg.size()) +
                      " array_segments, expected " + std::to_string(positions + 1));
    if (seg.front() != 0 || std::int64_t(seg.back()) != std::int64_t(idx.size()))
      raise(fail, "sparse level " + std::to_string(l) + ": array_segments must run from 0 to the number of indices");
    for (std::size_t p = 1; p < seg.size(); ++p)
      if (seg[p] < seg[p - 1]) raise(fail, "sparse level " + std::to_string(l) + ": array_segments decrease");
    for (auto i : idx)
      if (i < 0 || i >= size)
        raise(fail, "sparse level " + std::to_string(l) + ": index " + std::to_string(i) + " outside [0, " +
                        std::to_string(size) + ")");
    positions = std::int64_t(idx.size());
  }
  return positions;
}

std::vector<std::uint8_t> densify(const std::vector<std::int64_t>& shape, const TfliteSparsity& s,
                                  const std::uint8_t* values, std::size_t value_bytes,
                                  std::size_t elem_size, const SparseFail& fail) {
  const std::int64_t stored = sparse_stored_count(shape, s, fail);
  if (elem_size == 0 || value_bytes != std::size_t(stored) * elem_size)
    raise(fail, "sparse value buffer does not match its metadata");
  const Layout L = layout_of(shape, s, fail);
  const std::size_t n = shape.size(), levels = L.level_size.size();
  std::int64_t total = 1;
  for (auto d : shape) total *= d;
  std::vector<std::int64_t> stride(n, 1);
  for (std::size_t d = n; d-- > 1;) stride[d - 1] = stride[d] * shape[d];
  std::vector<std::uint8_t> dense(std::size_t(total) * elem_size, 0);

  // Depth-first walk over the levels; coord[l] is the coordinate at level l, pos[l] the
  // position index that the next level's segments are looked up with.
  std::vector<std::int64_t> coord(levels, 0), pos(levels + 1, 0), end(levels, 0);
  std::size_t next_value = 0;
  auto first = [&](std::size_t l) {  // starts level l under position pos[l]
    const auto& m = s.dim_metadata[l];
    if (m.sparse_csr) {
      coord[l] = m.array_segments[std::size_t(pos[l])];
      end[l] = m.array_segments[std::size_t(pos[l]) + 1];
    } else {
      coord[l] = 0;
      end[l] = L.level_size[l];
    }
  };
  auto child_pos = [&](std::size_t l) {  // position of the current entry of level l
    const auto& m = s.dim_metadata[l];
    return m.sparse_csr ? coord[l] : pos[l] * L.level_size[l] + coord[l];
  };
  auto level_coord = [&](std::size_t l) {
    const auto& m = s.dim_metadata[l];
    return m.sparse_csr ? std::int64_t(m.array_indices[std::size_t(coord[l])]) : coord[l];
  };
  auto store = [&] {
    std::int64_t linear = 0;
    for (std::size_t d = 0; d < n; ++d) {
      std::int64_t c = level_coord(std::size_t(L.dim_level[d]));
      if (L.block_level[d] >= 0) c = c * L.block_size[d] + level_coord(std::size_t(L.block_level[d]));
      linear += c * stride[d];
    }
    std::memcpy(dense.data() + std::size_t(linear) * elem_size, values + next_value * elem_size, elem_size);
    ++next_value;
  };

  if (levels == 0) {  // a scalar
    if (stored == 1) store();
    return dense;
  }
  std::size_t l = 0;
  first(0);
  while (true) {
    if (coord[l] < end[l]) {
      if (l + 1 == levels) {
        store();
        ++coord[l];
      } else {
        pos[l + 1] = child_pos(l);
        first(++l);
      }
      continue;
    }
    if (l == 0) break;
    ++coord[--l];
  }
  return dense;
}

}  // namespace oad2d::vision
