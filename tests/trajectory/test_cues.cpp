// Image cues: smoothing, the root from a box, fusion, simulated cameras (trajectory/cues.hpp).
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "oad2d/core/error.hpp"
#include "oad2d/trajectory/cues.hpp"
#include "oad2d/trajectory/trajectory.hpp"
#include "traj_fixture.hpp"

namespace tr = oad2d::trajectory;

TEST(Cues, GaussianSmoothingIsZeroPhaseAndFillsGaps) {
  std::vector<double> x(50), w(50, 1.0);
  for (int t = 0; t < 50; ++t) x[t] = 0.3 * t - 2;
  // A linear ramp passes unchanged away from the ends (a centred kernel has no lag).
  const auto s = tr::weighted_gaussian_smooth(x, w, 2.0);
  for (int t = 8; t < 42; ++t) EXPECT_NEAR(s[t], x[t], 1e-9);
  // A long hole (weights 0) is bridged linearly between its defined sides.
  for (int t = 15; t < 35; ++t) {
    w[t] = 0;
    x[t] = 1e6;  // must not leak in
  }
  const auto g = tr::weighted_gaussian_smooth(x, w, 1.0);
  for (int t = 0; t < 50; ++t) EXPECT_NEAR(g[t], 0.3 * t - 2, 0.05) << t;
  // A spike with low weight hardly moves the result.
  std::vector<double> y(21, 1.0), wy(21, 1.0);
  y[10] = 100;
  wy[10] = 1e-4;
  EXPECT_NEAR(tr::weighted_gaussian_smooth(y, wy, 1.5)[10], 1.0, 0.05);
}

TEST(Cues, RootFromNoiselessBoxesMatchesTheCamera) {
  const oad2d::Motion g = oad2d::test::turning_walk(60, 0.4, 0.03, 0.01);
  const tr::VirtualCamera cam = tr::camera_for(g, 4.0, 1.8);
  std::mt19937_64 rng(1);
  const tr::ImageCues cues = tr::simulate_cues(g, cam, 0.0, 0.0, rng, false);
  const tr::RootRelativeMotion rr = tr::root_relative(g);
  const tr::CueRoots roots = tr::cue_root_positions(rr.motion, cues);
  // Positions are camera-centred: add the camera position back and compare with the truth.
  for (int t = 0; t < 60; ++t) {
    ASSERT_GT(roots.weight[t], 0);
    const float* p = g.joint(t, 0);
    // The box ignores perspective within the body (head nearer than feet under a tilted camera):
    // depth is off by a few per cent, and lateral / vertical positions with it.
    EXPECT_NEAR(roots.root[t][0] + cam.position[0], p[0], 0.10) << t;
    EXPECT_NEAR(roots.root[t][1] + cam.position[1], p[1], 0.10) << t;
    EXPECT_NEAR(roots.root[t][2] + cam.position[2], p[2], 0.30) << t;
  }
}

TEST(Cues, FusionRemovesDriftOfTheCvaeTrajectory) {
  const oad2d::Motion g = oad2d::test::turning_walk(80, 0.0, 0.03, 0.0);
  const tr::VirtualCamera cam = tr::camera_for(g, 4.5, 1.6);
  std::mt19937_64 rng(2);
  const tr::ImageCues cues = tr::simulate_cues(g, cam, 1.0, 0.01, rng, false);
  const tr::RootRelativeMotion rr = tr::root_relative(g);
  // A drifting "CVAE" trajectory: lateral drift growing 1 cm per frame, height right.
  std::vector<std::array<double, 3>> cvae(80), truth(80);
  for (int t = 0; t < 80; ++t) {
    const float* p = g.joint(t, 0);
    truth[t] = {p[0] - g.joint(0, 0)[0], p[1], p[2] - g.joint(0, 0)[2]};
    cvae[t] = {truth[t][0] + 0.01 * t, truth[t][1], truth[t][2]};
  }
  tr::PredictOptions o;
  std::int64_t used = 0;
  const auto fused = tr::fuse_cues(cvae, rr.motion, cues, o, &used);
  EXPECT_EQ(used, 80);
  double err_before = 0, err_after = 0;
  for (int t = 0; t < 80; ++t) {
    // Compare shapes (both relative to frame 0), as the offset is free.
    err_before += std::abs((cvae[t][0] - cvae[0][0]) - truth[t][0]);
    err_after += std::abs((fused[t][0] - fused[0][0]) - truth[t][0]);
  }
  EXPECT_LT(err_after, 0.3 * err_before) << err_before / 80 << " → " << err_after / 80;
}

TEST(Cues, PlantedFeetLockTheRootSteps) {
  // A straight walk whose left foot stays where it is planted (the root moves 3 cm per frame
  // over it, and the pelvis sinks 1 mm per frame); the "CVAE" trajectory stands still.
  oad2d::Motion g = oad2d::test::turning_walk(30, 0.0, 0.03, 0.0);
  for (std::int64_t t = 0; t < 30; ++t) {
    for (int j = 0; j < 22; ++j) g.joint(t, j)[1] -= 0.001f * t;
    for (int j : {7, 10})
      for (int k = 0; k < 3; ++k) g.joint(t, j)[k] = g.joint(0, j)[k];
  }
  const tr::RootRelativeMotion rr = tr::root_relative(g);
  tr::ImageCues cues;  // no image size either: contacts need no camera
  cues.frames.resize(30);
  for (auto& c : cues.frames) {
    c.contact_left = 1;  // no boxes: contacts only
    c.contact_right = 0;
  }
  std::vector<std::array<double, 3>> still(30, {0.0, 0.9, 0.0});
  const auto fused = tr::fuse_cues(still, rr.motion, cues, tr::PredictOptions{});
  for (int t = 0; t < 30; ++t)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(fused[t][k] - fused[0][k], g.joint(t, 0)[k] - g.joint(0, 0)[k], 1e-5) << t << " " << k;
  // Without the lock the steps stay the CVAE's.
  tr::PredictOptions off;
  off.lock_planted_feet = false;
  EXPECT_NEAR(tr::fuse_cues(still, rr.motion, cues, off)[29][2], 0.0, 1e-12);
}

// A camera pitched 20° down sees a standing person whose box says "further away" more and
// more: the depth correction moves the root along the ground, never up or down, while the
// height cue weight is 0 (issue #20: NTU RGB+D's pitched views made standing people sink).
TEST(Cues, TheDepthCueNeverMovesTheHeight) {
  const oad2d::Motion g = oad2d::test::turning_walk(60, 0.0, 0.0, 0.0);  // standing in place
  tr::VirtualCamera cam = tr::camera_for(g, 4.0, 2.5);
  cam.pitch_rad = 20 * M_PI / 180;
  std::mt19937_64 rng(3);
  tr::ImageCues cues = tr::simulate_cues(g, cam, 0.0, 0.0, rng, false);
  for (std::size_t t = 0; t < cues.frames.size(); ++t) cues.frames[t].bbox_h *= 1.0 - 0.004 * t;  // receding
  const tr::RootRelativeMotion rr = tr::root_relative(g);
  std::vector<std::array<double, 3>> still(60, {0.0, 0.9, 0.0});
  tr::PredictOptions o;
  ASSERT_EQ(o.cue_weight_height, 0.0);
  const auto fused = tr::fuse_cues(still, rr.motion, cues, o);
  double moved = 0;
  for (int t = 0; t < 60; ++t) {
    EXPECT_NEAR(fused[t][1], fused[0][1], 1e-9) << t;
    moved = std::max(moved, std::hypot(fused[t][0] - fused[0][0], fused[t][2] - fused[0][2]));
  }
  EXPECT_GT(moved, 0.05);  // the depth cue did act, along the ground
}

TEST(Cues, WrongCueCountIsAnInputError) {
  const oad2d::Motion g = oad2d::test::turning_walk(10, 0.0, 0.0, 0.0);
  tr::ImageCues cues;
  cues.image_width = 640;
  cues.frames.resize(9);
  EXPECT_THROW(tr::cue_root_positions(tr::root_relative(g).motion, cues), oad2d::InputError);
  // Boxes without an image size cannot be placed.
  tr::ImageCues no_size;
  no_size.frames.resize(10);
  no_size.frames[3].valid = true;
  no_size.frames[3].bbox_h = 100;
  EXPECT_THROW(tr::cue_root_positions(tr::root_relative(g).motion, no_size), oad2d::InputError);
}
