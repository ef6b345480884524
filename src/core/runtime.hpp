#pragma once
// Facts about the machine that decide how fast the networks run, checked at start-up.
//
// Debian's libtorch links the generic libblas.so.3, which the alternatives system points at
// either the slow reference BLAS or OpenBLAS (measured here: matmul 5 → 141 GFLOP/s). We read
// where that link resolves instead of linking BLAS ourselves, so this check stays torch-free.
#include <string>

namespace oad2d {

struct BlasInfo {
  std::string path;     // resolved file behind libblas.so.3, "" if not found
  std::string backend;  // "openblas", "reference", "blis", "mkl", "atlas", "unknown", "absent"
  bool is_slow_reference() const { return backend == "reference"; }
};

// `libblas_path` overrides the looked-up file (tests).
BlasInfo detect_blas(const std::string& libblas_path = "");
int hardware_threads();  // ≥ 1
std::string host_name();  // this machine's name (gethostname), "" when it cannot be read
// Logs a warning through spdlog when the reference BLAS is in use; returns the info.
BlasInfo warn_if_reference_blas();

}  // namespace oad2d
