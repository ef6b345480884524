#include "oad2d/core/runtime.hpp"

#include <unistd.h>

#include <filesystem>
#include <thread>

#include <spdlog/spdlog.h>

namespace fs = std::filesystem;

namespace oad2d {

namespace {

const char* kLibblasCandidates[] = {
    "/usr/lib/x86_64-linux-gnu/libblas.so.3",
    "/usr/lib/aarch64-linux-gnu/libblas.so.3",
    "/usr/lib/libblas.so.3",
};

std::string classify(const std::string& resolved) {
  auto has = [&](const char* s) { return resolved.find(s) != std::string::npos; };
  if (has("openblas")) return "openblas";
  if (has("blis")) return "blis";
  if (has("mkl")) return "mkl";
  if (has("atlas")) return "atlas";
  // Debian's reference implementation lives in .../blas/libblas.so.3 (package libblas3).
  if (has("/blas/libblas")) return "reference";
  return "unknown";
}

}  // namespace

BlasInfo detect_blas(const std::string& libblas_path) {
  BlasInfo info;
  std::error_code ec;
  std::string link = libblas_path;
  if (link.empty()) {
    for (const char* c : kLibblasCandidates)
      if (fs::exists(c, ec)) {
        link = c;
        break;
      }
  }
  if (link.empty() || !fs::exists(link, ec)) {
    info.backend = "absent";
    return info;
  }
  info.path = fs::canonical(link, ec).string();
  if (ec) info.path = link;
  info.backend = classify(info.path);
  return info;
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

int hardware_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

BlasInfo warn_if_reference_blas() {
  BlasInfo info = detect_blas();
  if (info.is_slow_reference())
    spdlog::warn(
        "libblas.so.3 is the reference BLAS ({}); networks will run ~20x slower. Install "
        "libopenblas0-pthread (scripts/setup.sh does) or select it with "
        "update-alternatives --config libblas.so.3-x86_64-linux-gnu",
        info.path);
  return info;
}

}  // namespace oad2d
