#pragma once
// Shared data for the trajectory tests: a small synthetic corpus made once per test process with
// the real CLI (`oad2d synth-motion`, so falls, sits and walks are the corpus' own), and a
// hand-made walking motion.
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "oad2d/core/motion.hpp"
#include "skeleton/smpl_rest_pose.hpp"
#include "support/test_support.hpp"

namespace oad2d::test {

// DIR with new_joints/, splits and labels.jsonl: 48 clips of walks, falls, sits, turns, jogs.
inline const std::string& trajectory_corpus() {
  static std::unique_ptr<TempDir> dir;
  static std::string path;
  if (!dir) {
    dir = std::make_unique<TempDir>();
    path = dir->file("corpus");
    const CommandResult r = run_cli({"synth-motion", "--out", path, "--clips", "48", "--seed", "11",
                                     "--classes", "walk,falling_down,sit_down,turn_around,jog,staggering",
                                     "--threads", "1"});
    if (r.exit_code != 0) ADD_FAILURE() << "synth-motion failed: " << r.err;
  }
  return path;
}

// A walk along heading `heading` (rad) at `speed` m/frame with a yaw rate (rad/frame): SMPL rest
// pose, legs swinging; (frames, 22, 3), Y up.
inline Motion turning_walk(std::int64_t frames, double heading, double speed, double yaw_rate) {
  const std::vector<float> rest = smpl_rest_pose();
  Motion m;
  m.fps = 20;
  m.joint_set = "humanml3d22";
  m.num_joints = 22;
  m.positions.resize(static_cast<std::size_t>(frames) * 66);
  double x = 0.3, z = -0.2, th = heading;
  for (std::int64_t t = 0; t < frames; ++t) {
    if (t > 0) {
      th += yaw_rate;
      x += speed * std::sin(th);
      z += speed * std::cos(th);
    }
    const double c = std::cos(th), s = std::sin(th), w = std::sin(0.5 * t);
    for (int j = 0; j < 22; ++j) {
      double px = rest[j * 3], py = rest[j * 3 + 1] + 0.92 + 0.02 * std::cos(t), pz = rest[j * 3 + 2];
      const bool left = j == 4 || j == 7 || j == 10, right = j == 5 || j == 8 || j == 11;
      if (left) pz += 0.15 * w;
      if (right) pz -= 0.15 * w;
      m.positions[(t * 22 + j) * 3 + 0] = static_cast<float>(c * px + s * pz + x);
      m.positions[(t * 22 + j) * 3 + 1] = static_cast<float>(py);
      m.positions[(t * 22 + j) * 3 + 2] = static_cast<float>(-s * px + c * pz + z);
    }
  }
  return m;
}

}  // namespace oad2d::test
