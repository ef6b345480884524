#include "oad2d/motion/vertical_course.hpp"

#include <algorithm>
#include <string>

#include "oad2d/core/error.hpp"

namespace oad2d::motion {

namespace {

// HumanML3D-22 ankles and feet (7, 8, 10, 11); ric_data holds joints 1..21.
constexpr int kFootJoints[] = {7, 8, 10, 11};

}  // namespace

std::vector<double> pelvis_above_feet(const Features& f) {
  constexpr int W = 263;
  if (f.frames < 0 || f.data.size() != static_cast<std::size_t>(f.frames) * W)
    throw InputError("features", "expected " + std::to_string(f.frames) + " rows of 263 values, got " +
                                     std::to_string(f.data.size()) + " values");
  std::vector<double> h(static_cast<std::size_t>(f.frames));
  for (std::int64_t t = 0; t < f.frames; ++t) {
    const float* row = f.data.data() + t * W;
    double lowest = row[feature_layout::kRic + (kFootJoints[0] - 1) * 3 + 1];
    for (int j : kFootJoints) lowest = std::min<double>(lowest, row[feature_layout::kRic + (j - 1) * 3 + 1]);
    h[static_cast<std::size_t>(t)] = row[feature_layout::kRootY] - lowest;
  }
  return h;
}

VerticalCourse vertical_course(const std::vector<double>& heights) {
  VerticalCourse c;
  if (heights.empty()) return c;
  double highest = heights.front(), lowest = heights.front();
  for (double y : heights) {
    highest = std::max(highest, y);
    lowest = std::min(lowest, y);
    c.drop_m = std::max(c.drop_m, highest - y);
    c.rise_m = std::max(c.rise_m, y - lowest);
  }
  return c;
}

VerticalCourse vertical_course(const Features& f, std::int64_t begin, std::int64_t end) {
  const std::vector<double> h = pelvis_above_feet(f);
  begin = std::clamp<std::int64_t>(begin, 0, f.frames);
  end = std::clamp<std::int64_t>(end, begin, f.frames);
  return vertical_course(std::vector<double>(h.begin() + begin, h.begin() + end));
}

}  // namespace oad2d::motion
