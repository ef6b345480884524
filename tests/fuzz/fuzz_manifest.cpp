// eval-videos manifests (eval/video_manifest.hpp). The reader takes a path, so each input is
// written to one scratch file first.
#include <unistd.h>

#include <fstream>

#include "fuzz_target.hpp"
#include "oad2d/eval/video_manifest.hpp"

namespace {
const std::string& scratch() {
  static const std::string path = "/tmp/oad2d-fuzz-manifest-" + std::to_string(::getpid()) + ".tsv";
  return path;
}
}  // namespace

OAD2D_FUZZ_TARGET({
  std::ofstream(scratch(), std::ios::binary | std::ios::trunc) << bytes;
  oad2d::eval::read_video_manifest(scratch(), "/nonexistent-clips");
})
