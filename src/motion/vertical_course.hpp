#pragma once
// Which way a body goes vertically over a stretch of HumanML3D features: how far the pelvis
// drops and how far it rises, measured above the lowest foot joint so that a floating floor
// estimate (the trajectory of a short real clip, docs/benchmark.md) does not count as motion.
//
// The pelvis height of row t is root_y − min(y of the ankles and feet in ric_data): ric_data
// keeps the joints' heights as they are, so both come from the same frame.
// drop_m is the largest h(t1) − h(t2) and rise_m the largest h(t2) − h(t1) over t1 < t2 in the
// rows; a descent is a stretch whose drop is large and whose rise is small. The describer uses
// it so that a descent is never put in words of rising (language/describer.hpp).
//
//   auto c = oad2d::motion::vertical_course(features, 0, features.frames);
//   if (c.drop_m >= 0.25 && c.rise_m <= 0.10) { /* the body only goes down */ }
#include <cstdint>
#include <vector>

#include "oad2d/motion/humanml3d_features.hpp"

namespace oad2d::motion {

struct VerticalCourse {
  double drop_m = 0;  // metres, the largest fall of the pelvis (earlier row minus later row)
  double rise_m = 0;  // metres, the largest climb (later row minus earlier row)
};

// Pelvis height above the lowest foot joint, per row. InputError when data.size() ≠ frames × 263.
std::vector<double> pelvis_above_feet(const Features& f);

// Over rows [begin, end), clamped to the motion; an empty range gives zeros.
VerticalCourse vertical_course(const Features& f, std::int64_t begin, std::int64_t end);
VerticalCourse vertical_course(const std::vector<double>& heights);

}  // namespace oad2d::motion
