// vertical_course (motion/vertical_course.hpp): the pelvis's drop and rise above the lowest
// foot joint, independent of where the floor is.
#include <gtest/gtest.h>

#include "oad2d/core/error.hpp"
#include "oad2d/motion/vertical_course.hpp"

namespace m = oad2d::motion;

namespace {

// Rows whose root is at `pelvis[t]` + lift and whose lowest foot joint is at `foot[t]` + lift.
m::Features rows(const std::vector<double>& pelvis, const std::vector<double>& foot, double lift) {
  m::Features f;
  f.frames = static_cast<std::int64_t>(pelvis.size());
  f.data.assign(f.data.size() + pelvis.size() * 263, 0.0f);
  for (std::size_t t = 0; t < pelvis.size(); ++t) {
    float* r = f.data.data() + t * 263;
    r[m::feature_layout::kRootY] = static_cast<float>(pelvis[t] + lift);
    for (int j = 1; j < 22; ++j) r[m::feature_layout::kRic + (j - 1) * 3 + 1] = static_cast<float>(1.0 + lift);
    r[m::feature_layout::kRic + (10 - 1) * 3 + 1] = static_cast<float>(foot[t] + lift);  // left foot lowest
  }
  return f;
}

}  // namespace

TEST(VerticalCourse, DropAndRiseAboveTheFeetWhateverTheFloor) {
  const std::vector<double> pelvis = {0.9, 0.92, 0.7, 0.5, 0.55, 0.45}, foot = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  for (double lift : {0.0, 0.3, -0.2}) {
    const auto c = m::vertical_course(rows(pelvis, foot, lift), 0, 6);
    EXPECT_NEAR(c.drop_m, 0.92 - 0.45, 1e-6) << lift;
    EXPECT_NEAR(c.rise_m, 0.05, 1e-6) << lift;  // 0.5 → 0.55 (0.9 → 0.92 is smaller)
  }
  // A body carried down with its feet (a floating floor estimate) does not move.
  const auto carried = m::vertical_course(rows({0.9, 0.7, 0.5}, {0.0, -0.2, -0.4}, 0), 0, 3);
  EXPECT_NEAR(carried.drop_m, 0.0, 1e-6);
  EXPECT_NEAR(carried.rise_m, 0.0, 1e-6);
  // Sub-ranges, clamping, empty ranges.
  const auto f = rows(pelvis, foot, 0);
  EXPECT_NEAR(m::vertical_course(f, 3, 5).rise_m, 0.05, 1e-6);
  EXPECT_NEAR(m::vertical_course(f, 3, 5).drop_m, 0.0, 1e-6);
  EXPECT_NEAR(m::vertical_course(f, -5, 100).drop_m, 0.47, 1e-6);
  EXPECT_EQ(m::vertical_course(f, 4, 4).drop_m, 0.0);
  EXPECT_EQ(m::vertical_course(std::vector<double>{}).rise_m, 0.0);
}

TEST(VerticalCourse, BadFeaturesAreAnInputError) {
  m::Features f;
  f.frames = 2;
  f.data.assign(263, 0.0f);
  EXPECT_THROW(m::pelvis_above_feet(f), oad2d::InputError);
}
