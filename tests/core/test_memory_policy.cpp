// core/memory_policy.hpp: after keep_freed_memory(), a large block comes from the heap (and
// is kept for reuse when freed) instead of a fresh mmap().
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "oad2d/core/memory_policy.hpp"

namespace {

#if defined(__GLIBC__)
// How many more bytes are in mmap()ed blocks while an 8 MiB block is held.
std::size_t mapped_by_8_mib() {
  const std::size_t before = mallinfo2().hblkhd;
  void* volatile p = std::malloc(8 << 20);  // volatile: the compiler may not drop the pair
  static_cast<char* volatile>(p)[0] = 1;
  const std::size_t mapped = mallinfo2().hblkhd - before;
  std::free(p);
  return mapped;
}
#endif

TEST(MemoryPolicy, LargeBlocksComeFromTheHeapAfterKeepFreedMemory) {
#if defined(__GLIBC__)
  EXPECT_GE(mapped_by_8_mib(), 8u << 20) << "glibc's default maps an 8 MiB block";
  oad2d::keep_freed_memory();
  EXPECT_EQ(mapped_by_8_mib(), 0u);
#else
  GTEST_SKIP() << "not glibc";
#endif
}

}  // namespace
