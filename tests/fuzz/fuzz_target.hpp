#pragma once
// Shared by the libFuzzer harnesses (tests/fuzz/*.cpp, scripts/fuzz.sh): a parser given any
// bytes either returns or throws oad2d::Error (the CLI turns that into a message and an exit
// code). Anything else — another exception, a crash, a sanitizer report, a hang, an allocation
// past libFuzzer's -rss_limit_mb — is a bug, and its input becomes a regression test.
#include <cstddef>
#include <cstdint>
#include <string>

#include "oad2d/core/error.hpp"

#define OAD2D_FUZZ_TARGET(...)                                                  \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    const std::string bytes(reinterpret_cast<const char*>(data), size);         \
    try {                                                                        \
      __VA_ARGS__;                                                               \
    } catch (const oad2d::Error&) {                                              \
    }                                                                            \
    return 0;                                                                    \
  }
