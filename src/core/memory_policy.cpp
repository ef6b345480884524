// Freed-memory policy for bulk work (contract: memory_policy.hpp).
#include "oad2d/core/memory_policy.hpp"

#include <cstdlib>  // defines __GLIBC__ on glibc systems

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace oad2d {

void keep_freed_memory() {
#if defined(__GLIBC__)
  // glibc refuses a threshold above half its heap size (32 MiB on 64-bit): that much, then.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace oad2d
