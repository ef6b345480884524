#pragma once
// Tests that run BlazePose need the MediaPipe models scripts/setup.sh installs; without them
// they skip with a message instead of failing.
#include <exception>
#include <initializer_list>

#include <gtest/gtest.h>

#include "oad2d/vision/model_paths.hpp"

namespace oad2d::test {

// The detector and the landmark models of the given complexities (0 lite, 1 full, 2 heavy).
inline bool have_pose_models(std::initializer_list<int> complexities) {
  try {
    vision::pose_detector_model_path();
    for (int c : complexities) vision::pose_landmark_model_path(c);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace oad2d::test

#define OAD2D_REQUIRE_POSE_MODELS(...)                                      \
  if (!::oad2d::test::have_pose_models({__VA_ARGS__})) GTEST_SKIP() \
      << "MediaPipe pose models not installed (scripts/setup.sh)"
