// Synthetic clip generator: determinism, every class, rigid bones, floor contact, no foot
// sliding, physically sensible falls, seated sit-downs, labels.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "oad2d/core/error.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/synth/generator.hpp"

namespace sy = oad2d::synth;
using sy::ActionId;
using Vec = Eigen::Vector3d;

namespace {

Vec P(const sy::SynthClip& c, std::int64_t t, int j) {
  const float* p = c.joints.joint(t, j);
  return Vec(p[0], p[1], p[2]);
}

// Every class once as a single action plus a handful of draws from the mixed corpus stream.
std::vector<sy::SynthClip> sample_clips(int per_class, std::uint64_t seed) {
  std::vector<sy::SynthClip> out;
  for (const auto& a : sy::action_catalogue())
    for (int k = 0; k < per_class; ++k) out.push_back(sy::generate_chain(seed, 1000 * k + static_cast<int>(a.id), {a.id}, 0));
  for (int i = 0; i < 3 * sy::kNumActions; ++i) out.push_back(sy::generate_clip(seed + 1, i));
  return out;
}

const std::vector<sy::SynthClip>& clips() {
  static const std::vector<sy::SynthClip> c = sample_clips(3, 11);
  return c;
}

}  // namespace

TEST(SynthGenerator, SameSeedSameClip) {
  const sy::SynthClip a = sy::generate_clip(5, 17), b = sy::generate_clip(5, 17);
  EXPECT_EQ(a.joints.positions, b.joints.positions);
  ASSERT_EQ(a.captions.size(), b.captions.size());
  for (std::size_t i = 0; i < a.captions.size(); ++i) EXPECT_EQ(a.captions[i].text, b.captions[i].text);
  const sy::SynthClip c = sy::generate_clip(6, 17);
  EXPECT_NE(a.joints.positions, c.joints.positions);
}

TEST(SynthGenerator, EveryClassGeneratesAndCorpusCyclesThroughAll) {
  std::set<int> seen;
  for (int i = 0; i < sy::kNumActions; ++i) seen.insert(static_cast<int>(sy::generate_clip(3, i).action));
  EXPECT_EQ(static_cast<int>(seen.size()), sy::kNumActions);
  for (const auto& a : sy::action_catalogue()) {
    const sy::SynthClip c = sy::generate_chain(1, 0, {a.id}, 0);
    EXPECT_EQ(c.action, a.id) << a.name;
    EXPECT_EQ(c.abnormal, a.abnormal) << a.name;
    EXPECT_GE(c.joints.frames(), 40) << a.name;
    EXPECT_LE(c.joints.frames(), 200) << a.name;
    EXPECT_GE(c.captions.size(), 3u) << a.name;
    for (float v : c.joints.positions) ASSERT_TRUE(std::isfinite(v)) << a.name;
  }
  int abnormal = 0;
  for (const auto& a : sy::action_catalogue()) abnormal += a.abnormal;
  EXPECT_EQ(abnormal, 12);
}

TEST(SynthGenerator, BoneLengthsConstantWithinEachClip) {
  const auto& par = sy::parents();
  for (const auto& c : clips()) {
    for (int j = 1; j < sy::kJoints; ++j) {
      const double L0 = (P(c, 0, j) - P(c, 0, par[j])).norm();
      for (std::int64_t t = 1; t < c.joints.frames(); ++t)
        ASSERT_NEAR((P(c, t, j) - P(c, t, par[j])).norm(), L0, 2e-5)
            << sy::action_info(c.action).name << " joint " << j << " frame " << t;
    }
  }
}

TEST(SynthGenerator, NothingBelowTheFloorAndNoFloorGuard) {
  for (const auto& c : clips()) {
    EXPECT_EQ(c.floor_fixes, 0) << sy::action_info(c.action).name << " index " << c.index;
    for (std::int64_t t = 0; t < c.joints.frames(); ++t)
      for (int j = 0; j < sy::kJoints; ++j)
        ASSERT_GT(P(c, t, j).y(), -0.02) << sy::action_info(c.action).name << " joint " << j << " frame " << t;
  }
}

TEST(SynthGenerator, PlantedFeetDoNotSlide) {
  // Flat: the whole sole is locked (ankle and toe still); Toe: the foot pivots on its toe.
  const double fps = 20.0;
  int checked = 0;
  for (const auto& c : clips()) {
    for (std::int64_t t = 0; t + 1 < c.joints.frames(); ++t)
      for (int s = 0; s < 2; ++s) {
        const auto a = c.contact[t][s], b = c.contact[t + 1][s];
        const int ankle = sy::kLAnkle + s, toe = sy::kLFoot + s;
        if (a == sy::FootContact::Flat && b == sy::FootContact::Flat) {
          ASSERT_LT((P(c, t + 1, ankle) - P(c, t, ankle)).norm() * fps, 0.02)
              << sy::action_info(c.action).name << " frame " << t;
          ASSERT_LT((P(c, t + 1, toe) - P(c, t, toe)).norm() * fps, 0.02);
          ++checked;
        }
        if (a == sy::FootContact::Toe && b == sy::FootContact::Toe) {
          ASSERT_LT((P(c, t + 1, toe) - P(c, t, toe)).norm() * fps, 0.02)
              << sy::action_info(c.action).name << " frame " << t;
          ++checked;
        }
        if (a != sy::FootContact::Swing) {
          // A foot touching the floor is on it.
          ASSERT_LT(std::min(P(c, t, ankle).y(), P(c, t, toe).y()), 0.09)
              << sy::action_info(c.action).name << " frame " << t;
        }
      }
  }
  EXPECT_GT(checked, 10000);
}

TEST(SynthGenerator, FallsAccelerateAtMostAtGAndEndLyingDown) {
  const double fps = 20.0, g = 9.81;
  for (int k = 0; k < 25; ++k) {
    const sy::SynthClip c = k < 15 ? sy::generate_chain(2, k, {ActionId::FallingDown}, 0)
                                   : sy::generate_chain(2, k, {ActionId::Walk, ActionId::FallingDown}, 1);
    const std::int64_t T = c.joints.frames();
    if (c.segments.back().slots.count("dir") && c.segments.back().slots.at("dir") == "knees") continue;
    EXPECT_LT(P(c, T - 1, sy::kPelvis).y(), 0.35) << "clip " << k;
    EXPECT_LT(P(c, T - 1, sy::kHead).y(), 0.45) << "clip " << k;
    const double start = c.segments.back().start;
    for (std::int64_t t = static_cast<std::int64_t>(start * fps) + 1; t + 1 < T; ++t) {
      const double acc = (P(c, t + 1, 0).y() - 2 * P(c, t, 0).y() + P(c, t - 1, 0).y()) * fps * fps;
      ASSERT_GT(acc, -1.05 * g) << "clip " << k << " frame " << t;
    }
  }
}

// Falls onto the knees (NTU RGB+D's A043): a drop of 0.4 s or more that ends on all fours:
// knees and hands on the floor, the trunk pitched forward, the pelvis above the knees.
TEST(SynthGenerator, FallsToTheKneesEndOnAllFours) {
  const double fps = 20.0;
  int seen = 0;
  sy::GeneratorOptions o;
  o.knee_fall_share = 0.4;
  for (int k = 0; k < 60 && seen < 8; ++k) {
    const sy::SynthClip c = sy::generate_chain(5, k, {ActionId::FallingDown}, 0, o);
    const auto& slots = c.segments.back().slots;
    if (!slots.count("dir") || slots.at("dir") != "knees") continue;
    ++seen;
    const std::int64_t T = c.joints.frames();
    for (int s = 0; s < 2; ++s) {
      EXPECT_LT(P(c, T - 1, sy::kLKnee + s).y(), 0.1) << "clip " << k;
      EXPECT_LT(P(c, T - 1, sy::kLWrist + s).y(), 0.12) << "clip " << k;
    }
    const Vec up = (P(c, T - 1, sy::kNeck) - P(c, T - 1, sy::kPelvis)).normalized();
    EXPECT_GT(std::acos(std::clamp(up.y(), -1.0, 1.0)) * 180 / M_PI, 50) << "clip " << k;
    const double pelvis_end = P(c, T - 1, sy::kPelvis).y();
    EXPECT_GT(pelvis_end, 0.35) << "clip " << k;
    EXPECT_LT(pelvis_end, 0.65) << "clip " << k;
    // From 90 % to 10 % of the drop takes longer than a topple's free fall.
    const double top = P(c, 0, sy::kPelvis).y(), drop = top - pelvis_end;
    double t90 = -1, t10 = -1;
    for (std::int64_t t = 0; t < T; ++t) {
      const double y = P(c, t, sy::kPelvis).y();
      if (t90 < 0 && y < top - 0.1 * drop) t90 = t / fps;
      if (t10 < 0 && y < top - 0.9 * drop) t10 = t / fps;
    }
    EXPECT_GT(t10 - t90, 0.25) << "clip " << k;
  }
  EXPECT_GE(seen, 8);
  // The default corpus has none (the shipped models' corpus), and a share leaves the other
  // falls as they were.
  for (int k = 0; k < 20; ++k) {
    const sy::SynthClip plain = sy::generate_chain(5, k, {ActionId::FallingDown}, 0);
    const sy::SynthClip mixed = sy::generate_chain(5, k, {ActionId::FallingDown}, 0, o);
    EXPECT_NE(plain.segments.back().slots.at("dir"), "knees") << k;
    if (mixed.segments.back().slots.at("dir") != "knees") EXPECT_EQ(plain.joints.positions, mixed.joints.positions) << k;
  }
}

TEST(SynthGenerator, SitDownsEndSeatedWithHipsFlexed) {
  for (int k = 0; k < 20; ++k) {
    const sy::SynthClip c = sy::generate_chain(4, k, {ActionId::SitDown}, 0);
    const std::int64_t t = c.joints.frames() - 1;
    const double y = P(c, t, sy::kPelvis).y();
    EXPECT_GT(y, 0.4) << k;
    EXPECT_LT(y, 0.6) << k;
    const Vec up = (P(c, t, sy::kNeck) - P(c, t, sy::kPelvis)).normalized();
    for (int s = 0; s < 2; ++s) {
      const Vec thigh = (P(c, t, sy::kLKnee + s) - P(c, t, sy::kLHip + s)).normalized();
      const double flex = std::acos(std::clamp(-thigh.dot(up), -1.0, 1.0)) * 180 / M_PI;
      EXPECT_GT(flex, 60) << k;
      EXPECT_LT(flex, 135) << k;  // low chairs put the knees above the hips
      EXPECT_LT(P(c, t, sy::kLFoot + s).y(), 0.05) << k;  // feet stay on the floor
    }
    // A sit-down is slow: no free fall onto the chair.
    EXPECT_GT(c.joints.frames(), 40);
  }
}

TEST(SynthGenerator, StandUpStartsSeatedAndEndsStanding) {
  for (int k = 0; k < 10; ++k) {
    const sy::SynthClip c = sy::generate_chain(4, k, {ActionId::StandUp}, 0);
    EXPECT_LT(P(c, 0, sy::kPelvis).y(), 0.6) << k;
    EXPECT_GT(P(c, c.joints.frames() - 1, sy::kPelvis).y(), 0.8) << k;
  }
}

TEST(SynthGenerator, ChainsAreLabelledConsistently) {
  int chained = 0;
  for (int i = 0; i < 120; ++i) {
    const sy::SynthClip c = sy::generate_clip(9, i);
    const double duration = (c.joints.frames() - 1) / c.joints.fps;
    int mains = 0;
    bool abnormal = false;
    double prev_end = 0;
    for (const auto& s : c.segments) {
      mains += s.main;
      if (s.main) EXPECT_EQ(s.action, c.action);
      abnormal = abnormal || sy::action_info(s.action).abnormal;
      EXPECT_NEAR(s.start, prev_end, 1e-9);
      EXPECT_GT(s.end, s.start);
      EXPECT_LE(s.end, duration + 1e-9);
      prev_end = s.end;
    }
    EXPECT_EQ(mains, 1);
    EXPECT_EQ(abnormal, c.abnormal);
    if (c.segments.size() > 1) {
      ++chained;
      int timed = 0;
      for (const auto& cap : c.captions) timed += !cap.whole_clip();
      EXPECT_GE(timed, static_cast<int>(c.segments.size()));
    }
  }
  EXPECT_GT(chained, 15);
  EXPECT_LT(chained, 70);
}

TEST(SynthGenerator, WalkThenFallChainJoinsWithoutAJump) {
  const sy::SynthClip c = sy::generate_chain(8, 3, {ActionId::Walk, ActionId::FallingDown}, 1);
  const double fps = c.joints.fps;
  for (std::int64_t t = 0; t + 1 < c.joints.frames(); ++t)
    for (int j = 0; j < sy::kJoints; ++j)
      ASSERT_LT((P(c, t + 1, j) - P(c, t, j)).norm() * fps, 8.0) << "frame " << t << " joint " << j;
}

TEST(SynthGenerator, BodyProportionsVaryBetweenClips) {
  std::set<long> heights;
  for (int i = 0; i < 10; ++i) {
    const sy::SynthClip c = sy::generate_chain(1, i, {ActionId::Wave}, 0);
    heights.insert(std::lround(1000 * (P(c, 0, sy::kHead) - P(c, 0, sy::kLAnkle)).y()));
  }
  EXPECT_GE(heights.size(), 8u);
}

TEST(SynthGenerator, ChainOptionsAreChecked) {
  EXPECT_THROW(sy::generate_chain(1, 0, {}, 0), oad2d::UsageError);
  EXPECT_THROW(sy::generate_chain(1, 0, {ActionId::Walk}, 1), oad2d::UsageError);
  // Lying after a fall cannot start another action.
  EXPECT_THROW(sy::generate_chain(1, 0, {ActionId::FallingDown, ActionId::Walk}, 0), oad2d::Error);
}

TEST(SynthGenerator, HumanML3DConventionsHoldAfterProcessing) {
  // A straight walk, canonicalised by the HumanML3D processing, walks towards +Z with its left
  // side at +X: the generator's facing and handedness match the reference convention.
  for (int i = 0, found = 0; found < 3 && i < 60; ++i) {
    const sy::SynthClip c = sy::generate_chain(13, i, {ActionId::Walk}, 0);
    if (c.segments[0].slots.at("dir") != "forward") continue;
    ++found;
    const oad2d::Motion m = oad2d::motion::process_motion(c.joints).positions;
    const std::int64_t T = m.frames();
    EXPECT_GT(m.joint(T - 1, 0)[2], 1.5) << i;
    EXPECT_LT(std::abs(m.joint(T - 1, 0)[0]), 0.6) << i;
    EXPECT_GT(m.joint(0, sy::kLHip)[0], m.joint(0, sy::kRHip)[0]) << i;
    EXPECT_GT(m.joint(0, sy::kLShoulder)[0], m.joint(0, sy::kRShoulder)[0]) << i;
    EXPECT_NEAR(m.joint(0, 0)[0], 0.0, 1e-5);
  }
}

TEST(SynthGenerator, SegmentBoundariesAreWholeFrames) {
  for (int i = 0; i < 60; ++i) {
    const sy::SynthClip c = sy::generate_clip(31, i);
    for (const auto& s : c.segments) {
      EXPECT_NEAR(s.start * 20, std::round(s.start * 20), 1e-9);
      EXPECT_NEAR(s.end * 20, std::round(s.end * 20), 1e-9);
    }
  }
}
