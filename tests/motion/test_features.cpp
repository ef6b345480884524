// HumanML3D 263-d features: agreement with the reference's own outputs (fixtures, per feature
// group), recover_from_ric, invariance to yaw / translation / scale, the meaning of each group
// on motions whose features are known in closed form, the reference kinematics (IK/FK, the
// Gaussian smoothing against scipy), input errors, and the `features` / `recover` CLI.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "oad2d/core/error.hpp"
#include "oad2d/core/npy.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/motion/humanml3d_io.hpp"
#include "oad2d/motion/humanml3d_kinematics.hpp"
#include "support/test_support.hpp"

using namespace oad2d;
namespace hml3d = oad2d::motion::hml3d;
using hml3d::Quat;
using hml3d::Vec3;

namespace {

struct Group {
  const char* name;
  int offset, size;
};
const std::vector<Group>& groups() {
  static const std::vector<Group> g = {{"root_rot_velocity", 0, 1}, {"root_linear_velocity", 1, 2},
                                       {"root_y", 3, 1},            {"ric_data", 4, 63},
                                       {"rot_data", 67, 126},       {"local_velocity", 193, 66},
                                       {"foot_contact", 259, 4}};
  return g;
}

// Max |a − b| per feature group over rows [0, rows).
std::vector<double> group_errors(const motion::Features& a, const motion::Features& b,
                                 std::int64_t rows) {
  std::vector<double> err(groups().size(), 0.0);
  for (std::int64_t t = 0; t < rows; ++t)
    for (std::size_t g = 0; g < groups().size(); ++g)
      for (int k = 0; k < groups()[g].size; ++k) {
        const std::size_t i = t * motion::kFeatureDim + groups()[g].offset + k;
        err[g] = std::max(err[g], static_cast<double>(std::abs(a.data[i] - b.data[i])));
      }
  return err;
}

void expect_groups_match(const motion::Features& got, const motion::Features& want,
                         std::int64_t rows, double tol, const std::string& what) {
  const std::vector<double> err = group_errors(got, want, rows);
  for (std::size_t g = 0; g < groups().size(); ++g) {
    std::cout << "[ " << what << " ] max |err| " << groups()[g].name << " = " << err[g] << "\n";
    const double limit = std::string(groups()[g].name) == "foot_contact" ? 0.0 : tol;
    EXPECT_LE(err[g], limit) << what << ": group " << groups()[g].name;
  }
}

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    m = std::max(m, static_cast<double>(std::abs(a[i] - b[i])));
  return m;
}

Quat yaw_quat(double angle) { return {std::cos(angle / 2), 0, std::sin(angle / 2), 0}; }
Quat axis_quat(const Vec3& axis, double angle) {
  const Vec3 a = axis.normalized() * std::sin(angle / 2);
  return {std::cos(angle / 2), a.x(), a.y(), a.z()};
}

// A procedural walk built by forward kinematics on the target skeleton scaled by `body_scale`:
// the root turns slowly and moves along its heading, legs and arms swing in opposite phase.
Motion synthetic_walk(int frames, double body_scale = 0.9) {
  std::array<Vec3, hml3d::kJoints> offsets = hml3d::target_offsets();
  for (Vec3& o : offsets) o *= body_scale;
  std::vector<Quat> q(static_cast<std::size_t>(frames) * hml3d::kJoints);
  std::vector<Vec3> root(frames);
  Vec3 pos(0.4, 0.95 * body_scale, -0.7);
  for (int t = 0; t < frames; ++t) {
    const double s = t / 20.0, phase = 2 * M_PI * 1.1 * s;
    const double yaw = 0.4 + 0.35 * s;
    Quat* qt = &q[static_cast<std::size_t>(t) * hml3d::kJoints];
    qt[0] = hml3d::qmul(yaw_quat(yaw), axis_quat(Vec3::UnitX(), 0.05 * std::sin(2 * phase)));
    const Vec3 x = Vec3::UnitX();
    qt[5] = axis_quat(x, 0.45 * std::sin(phase));                 // right thigh
    qt[8] = axis_quat(x, -0.35 * (1 + std::sin(phase + 1.2)));    // right knee bend
    qt[4] = axis_quat(x, -0.45 * std::sin(phase));                // left thigh
    qt[7] = axis_quat(x, -0.35 * (1 - std::sin(phase + 1.2)));    // left knee bend
    qt[11] = axis_quat(x, 0.2 * std::sin(phase));
    qt[10] = axis_quat(x, -0.2 * std::sin(phase));
    qt[6] = axis_quat(Vec3::UnitY(), 0.1 * std::sin(phase));      // spine twist
    qt[19] = axis_quat(x, -0.4 * std::sin(phase));                // right upper arm
    qt[18] = axis_quat(x, 0.4 * std::sin(phase));                 // left upper arm
    qt[21] = axis_quat(x, -0.3);
    qt[20] = axis_quat(x, -0.3);
    qt[15] = axis_quat(Vec3::UnitZ(), 0.1 * std::cos(phase));
    pos += hml3d::qrot(yaw_quat(yaw), Vec3(0, 0, 1.2 / 20.0));
    root[t] = pos + Vec3(0, 0.02 * std::sin(2 * phase), 0);
  }
  const std::vector<Vec3> p = hml3d::forward_kinematics(q, root, frames, offsets);
  Motion m;
  m.joint_set = "humanml3d22";
  m.num_joints = hml3d::kJoints;
  for (const Vec3& v : p)
    m.positions.insert(m.positions.end(),
                       {static_cast<float>(v.x()), static_cast<float>(v.y()),
                        static_cast<float>(v.z())});
  return m;
}

// x' = s · R_yaw(angle) · x + shift for every joint of every frame.
Motion transformed(const Motion& m, double yaw, const Vec3& shift, double scale) {
  Motion out = m;
  const Quat r = yaw_quat(yaw);
  for (std::size_t i = 0; i + 2 < out.positions.size(); i += 3) {
    const Vec3 v(m.positions[i], m.positions[i + 1], m.positions[i + 2]);
    const Vec3 w = scale * hml3d::qrot(r, v) + shift;
    for (int c = 0; c < 3; ++c) out.positions[i + c] = static_cast<float>(w[c]);
  }
  return out;
}

std::vector<Vec3> points(const Motion& m) {
  std::vector<Vec3> p;
  for (std::size_t i = 0; i + 2 < m.positions.size(); i += 3)
    p.emplace_back(m.positions[i], m.positions[i + 1], m.positions[i + 2]);
  return p;
}

void expect_invariant(const Motion& base, const std::string& what) {
  const motion::Features ref = motion::compute_features(base);
  struct Case {
    const char* name;
    double yaw;
    Vec3 shift;
    double scale;
  };
  const Case cases[] = {{"yaw", 2.3, Vec3::Zero(), 1.0},
                        {"yaw_pi", M_PI, Vec3::Zero(), 1.0},
                        {"translation", 0.0, Vec3(3.0, -0.6, -2.5), 1.0},
                        {"scale", 0.0, Vec3::Zero(), 1.35},
                        {"all", -1.1, Vec3(-1.5, 0.8, 4.0), 0.7}};
  for (const Case& c : cases) {
    const motion::Features f = motion::compute_features(transformed(base, c.yaw, c.shift, c.scale));
    ASSERT_EQ(f.frames, ref.frames);
    expect_groups_match(f, ref, f.frames, 1e-4, what + " " + c.name);
  }
}

motion::Features load_features(const std::string& path) { return motion::load_features_npy(path); }

Motion motion_with_joints(int joints, int frames) {
  Motion m;
  m.num_joints = joints;
  m.positions.assign(static_cast<std::size_t>(joints) * frames * 3, 0.0f);
  return m;
}

}  // namespace

// ---- against the reference's outputs ------------------------------------------------------

TEST(FeaturesReference, MatchesNewJointVecsOn171Frames) {
  OAD2D_REQUIRE_FIXTURES(dir, "humanml3d");
  const Motion joints = motion::load_joints_npy(dir + "/new_joints_012314_171.npy");
  const motion::Features want = load_features(dir + "/new_joint_vecs_012314.npy");
  ASSERT_EQ(joints.frames(), 171);
  const motion::Features got = motion::compute_features(joints);
  ASSERT_EQ(got.frames, 170);
  ASSERT_EQ(want.frames, 170);
  expect_groups_match(got, want, got.frames, 1e-4, "012314_171");
}

TEST(FeaturesReference, MissingLastFrameOnlyMovesLateRows) {
  // On the 170-frame clip the σ = 20 smoothing of the heading sees one frame less, which per the
  // fixture README leaves rows 0–89 as the reference computed them.
  OAD2D_REQUIRE_FIXTURES(dir, "humanml3d");
  const Motion joints = motion::load_joints_npy(dir + "/new_joints_012314.npy");
  const motion::Features want = load_features(dir + "/new_joint_vecs_012314.npy");
  const motion::Features got = motion::compute_features(joints);
  ASSERT_EQ(got.frames, 169);
  expect_groups_match(got, want, 90, 1e-4, "012314_170 rows 0-89");
}

TEST(FeaturesReference, RecoverFromRicReproducesNewJoints) {
  OAD2D_REQUIRE_FIXTURES(dir, "humanml3d");
  const motion::Features f = load_features(dir + "/new_joint_vecs_012314.npy");
  const Motion want = motion::load_joints_npy(dir + "/new_joints_012314.npy");
  const Motion got = motion::recover_from_ric(f);
  EXPECT_EQ(got.num_joints, 22);
  EXPECT_EQ(got.joint_set, "humanml3d22");
  ASSERT_EQ(got.frames(), want.frames());
  const double err = max_abs_diff(got.positions, want.positions);
  std::cout << "[ recover_from_ric ] max |err| vs new_joints = " << err << " m\n";
  EXPECT_LE(err, 1e-5);
}

TEST(FeaturesReference, ProcessMotionGivesNewJoints) {
  OAD2D_REQUIRE_FIXTURES(dir, "humanml3d");
  const Motion joints = motion::load_joints_npy(dir + "/new_joints_012314_171.npy");
  const Motion want = motion::load_joints_npy(dir + "/new_joints_012314.npy");
  const motion::ProcessedMotion p = motion::process_motion(joints);
  EXPECT_EQ(p.features.frames, 170);
  ASSERT_EQ(p.positions.frames(), 170);
  const double err = max_abs_diff(p.positions.positions, want.positions);
  std::cout << "[ process_motion ] max |err| vs new_joints = " << err << " m\n";
  EXPECT_LE(err, 1e-5);
}

TEST(FeaturesReference, ProcessedClipHasTheTargetBoneLengths) {
  // Every processed clip carries the target skeleton, so uniform_skeleton leaves 012314 as it is.
  OAD2D_REQUIRE_FIXTURES(dir, "humanml3d");
  const Motion joints = motion::load_joints_npy(dir + "/new_joints_012314_171.npy");
  const std::vector<Vec3> p = points(joints);
  const std::vector<Vec3> u = hml3d::uniform_skeleton(p, joints.frames());
  double err = 0;
  for (std::size_t i = 0; i < p.size(); ++i) err = std::max(err, (u[i] - p[i]).cwiseAbs().maxCoeff());
  EXPECT_LE(err, 1e-5);
}

TEST(FeaturesReference, InvariantOnTheReferenceClip) {
  OAD2D_REQUIRE_FIXTURES(dir, "humanml3d");
  expect_invariant(motion::load_joints_npy(dir + "/new_joints_012314_171.npy"), "012314");
}

// ---- invariance and meaning of the groups -------------------------------------------------

TEST(Features, InvariantToYawTranslationAndScale) {
  expect_invariant(synthetic_walk(120), "synthetic walk");
}

TEST(Features, ShapeAndProcessedClipIsCanonical) {
  const Motion walk = transformed(synthetic_walk(80, 1.2), 0.8, Vec3(2, 0.3, -1), 1.0);
  const motion::ProcessedMotion p = motion::process_motion(walk);
  EXPECT_EQ(p.features.frames, 79);
  EXPECT_EQ(p.features.data.size(), 79u * 263u);
  const std::vector<Vec3> g = points(p.positions);
  ASSERT_EQ(g.size(), 79u * 22u);
  double min_y = 1e9;
  for (const Vec3& v : g) min_y = std::min(min_y, v.y());
  EXPECT_NEAR(min_y, 0.0, 1e-6);                       // on the floor
  EXPECT_NEAR(g[0].x(), 0.0, 1e-6);                    // frame 0 root at the origin in xz
  EXPECT_NEAR(g[0].z(), 0.0, 1e-6);
  const Vec3 across = (g[2] - g[1]) + (g[17] - g[16]);  // frame 0 faces +Z: across is −X
  EXPECT_NEAR(across.z(), 0.0, 1e-6);
  EXPECT_LT(across.x(), 0.0);
  for (std::int64_t t : {0, 40, 78})                   // re-targeted bone lengths
    for (int j = 1; j < 22; ++j)
      EXPECT_NEAR((g[t * 22 + j] - g[t * 22 + hml3d::parents()[j]]).norm(),
                  hml3d::target_bone_lengths()[j], 1e-5)
          << "frame " << t << " joint " << j;
}

TEST(Features, StraightWalkHasClosedFormRootFeatures) {
  // The whole body glides at 1.5 m/s along its facing direction (+X after a −90° yaw) with a
  // fixed pose: no yaw velocity, root velocity (0, 1.5/20) in the body frame, feet moving.
  Motion pose = synthetic_walk(1, 1.0);  // target bone lengths: uniform_skeleton scales by 1
  Motion m = transformed(pose, M_PI / 2, Vec3::Zero(), 1.0);
  const std::vector<float> frame0 = m.positions;
  m.positions.clear();
  const int T = 30;
  const double speed = 1.5 / 20.0;
  // The synthetic pose faces yaw 0.4 + π/2 in the world; move it along that heading.
  const Vec3 dir = hml3d::qrot(yaw_quat(0.4 + M_PI / 2), Vec3::UnitZ());
  for (int t = 0; t < T; ++t)
    for (std::size_t i = 0; i < frame0.size(); i += 3)
      for (int c = 0; c < 3; ++c)
        m.positions.push_back(frame0[i + c] + static_cast<float>(t * speed * dir[c]));
  const motion::Features f = motion::compute_features(m);
  ASSERT_EQ(f.frames, T - 1);
  for (std::int64_t t = 0; t < f.frames; ++t) {
    const float* row = &f.data[t * 263];
    EXPECT_NEAR(row[0], 0.0, 1e-6);
    EXPECT_NEAR(row[1], 0.0, 1e-5) << t;
    EXPECT_NEAR(row[2], speed, 1e-5) << t;
    for (int j = 0; j < 22; ++j) {  // every joint moves by the root velocity
      EXPECT_NEAR(row[193 + 3 * j + 0], 0.0, 1e-5);
      EXPECT_NEAR(row[193 + 3 * j + 1], 0.0, 1e-5);
      EXPECT_NEAR(row[193 + 3 * j + 2], speed, 1e-5);
    }
    for (int k = 0; k < 4; ++k) EXPECT_EQ(row[259 + k], 0.0f);  // 0.075² m² > 0.002 m²
  }
  // Standing still instead: every foot in contact, all velocities zero.
  Motion still = m;
  for (int t = 0; t < T; ++t)
    std::copy(frame0.begin(), frame0.end(), still.positions.begin() + t * frame0.size());
  const motion::Features s = motion::compute_features(still);
  for (std::int64_t t = 0; t < s.frames; ++t) {
    for (int k = 0; k < 4; ++k) EXPECT_EQ(s.data[t * 263 + 259 + k], 1.0f);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.data[t * 263 + k], 0.0, 1e-6);  // float32 input
  }
}

TEST(Features, ProcessingIsIdempotent) {
  // The processed clip (new_joints) is already canonical, so processing it again gives the same
  // rows, except the last ~80 whose σ = 20 heading smoothing misses the dropped last frame.
  const int T = 200;
  const motion::ProcessedMotion p = motion::process_motion(synthetic_walk(T));
  double min_y = 1e9;  // precondition: the clip's lowest point is not in its dropped last frame
  for (std::size_t i = 1; i < p.positions.positions.size(); i += 3)
    min_y = std::min(min_y, double(p.positions.positions[i]));
  ASSERT_NEAR(min_y, 0.0, 1e-6);
  const motion::Features f2 = motion::compute_features(p.positions);
  ASSERT_EQ(f2.frames, T - 2);
  expect_groups_match(f2, p.features, T - 1 - 90, 1e-4, "reprocessed");
}

TEST(Features, RotDataIsIdentityForTheRestPose) {
  // A clip of the rest pose (all bones along their raw offsets) facing +Z: every local rotation
  // is the identity, so each cont6d block is (1,0,0, 0,1,0).
  std::vector<Quat> q(2 * 22);
  std::vector<Vec3> root = {Vec3(0, 1, 0), Vec3(0, 1, 0)};
  const std::vector<Vec3> p = hml3d::forward_kinematics(q, root, 2, hml3d::target_offsets());
  Motion m;
  m.num_joints = 22;
  for (const Vec3& v : p)
    m.positions.insert(m.positions.end(), {float(v.x()), float(v.y()), float(v.z())});
  const motion::Features f = motion::compute_features(m);
  const float ident[6] = {1, 0, 0, 0, 1, 0};
  for (int j = 0; j < 21; ++j)
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(f.data[67 + 6 * j + c], ident[c], 1e-6) << j;
}

// ---- reference kinematics -----------------------------------------------------------------

TEST(Hml3dKinematics, ForwardInvertsInverseWithSourceOffsets) {
  const Motion walk = synthetic_walk(50);
  const std::vector<Vec3> p = points(walk);
  const std::vector<Quat> q = hml3d::inverse_kinematics(p, 50, /*smooth_forward=*/true);
  std::vector<Vec3> root;
  for (int t = 0; t < 50; ++t) root.push_back(p[t * 22]);
  const std::vector<Vec3> back = hml3d::forward_kinematics(q, root, 50, hml3d::bone_offsets(&p[0]));
  double err = 0;
  for (std::size_t i = 0; i < p.size(); ++i) err = std::max(err, (back[i] - p[i]).norm());
  EXPECT_LE(err, 1e-6);
  // Frame 0's root rotation is the identity by construction.
  EXPECT_DOUBLE_EQ(q[0].w, 1.0);
  EXPECT_EQ(q[0].y, 0.0);
}

TEST(Hml3dKinematics, QbetweenOppositeVectorsIsAHalfTurn) {
  const Quat q = hml3d::qbetween(Vec3(0, 0, -1), Vec3(0, 0, 1));
  const Vec3 r = hml3d::qrot(q, Vec3(0, 0, -1));
  EXPECT_NEAR((r - Vec3(0, 0, 1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(q.y), 1.0, 1e-12);  // about the vertical
}

TEST(Hml3dKinematics, GaussianFilterKeepsConstantsAndMass) {
  const int n = 50;
  std::vector<double> x(n * 2);
  for (int i = 0; i < n; ++i) {
    x[2 * i] = 3.0;
    x[2 * i + 1] = i == 25 ? 1.0 : 0.0;
  }
  const std::vector<double> y = hml3d::gaussian_filter1d_nearest(x, n, 2, 3.0);
  double mass = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(y[2 * i], 3.0, 1e-12);
    mass += y[2 * i + 1];
  }
  EXPECT_NEAR(mass, 1.0, 1e-12);
  EXPECT_NEAR(y[2 * 25 + 1], 1.0 / (3.0 * std::sqrt(2 * M_PI)), 1e-3);
}

TEST(Hml3dKinematics, RenormalizedGaussianHasNoPullAtTheEnds) {
  // A ramp: 'nearest' padding bends its ends towards the edge value; renormalised weights keep a
  // symmetric window's mean in the interior and stay inside the data at the ends.
  const std::int64_t n = 20;
  std::vector<double> ramp(n), impulse(5, 0.0);
  for (std::int64_t i = 0; i < n; ++i) ramp[i] = static_cast<double>(i);
  const auto y = hml3d::gaussian_filter1d_renormalized(ramp, n, 1, 1.0);
  for (std::int64_t i = 3; i < n - 3; ++i) EXPECT_NEAR(y[i], ramp[i], 1e-12) << i;
  EXPECT_GT(y[0], 0.0);        // only later samples in reach: pulled up, not held at 0
  EXPECT_LT(y[n - 1], n - 1.0);
  // The centre of a 5-sample impulse: 1 / (1 + 2 e^-1/2 + 2 e^-2) — only the samples inside.
  impulse[2] = 1.0;
  const auto z = hml3d::gaussian_filter1d_renormalized(impulse, 5, 1, 1.0);
  EXPECT_NEAR(z[2], 1.0 / (1.0 + 2 * std::exp(-0.5) + 2 * std::exp(-2.0)), 1e-12);
  // Channels are independent; σ ≤ 0 is the identity.
  std::vector<double> two{1, 5, 1, 5, 1, 5};
  const auto w = hml3d::gaussian_filter1d_renormalized(two, 3, 2, 2.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(w[2 * i], 1.0, 1e-12);
    EXPECT_NEAR(w[2 * i + 1], 5.0, 1e-12);
  }
  EXPECT_EQ(hml3d::gaussian_filter1d_renormalized(ramp, n, 1, 0.0), ramp);
}

TEST(Hml3dKinematics, GaussianFilterMatchesScipy) {
  OAD2D_REQUIRE_PYTHON("scipy");
  // A clip shorter than the radius (80), so 'nearest' padding dominates, and a longer one.
  for (int n : {37, 200}) {
    std::vector<double> x(n * 3);
    for (int i = 0; i < n * 3; ++i) x[i] = std::sin(0.37 * i) + 0.01 * i;
    const std::vector<double> y = hml3d::gaussian_filter1d_nearest(x, n, 3, 20.0);
    const auto r = test::run_python(
        "import sys, numpy as np\n"
        "from scipy.ndimage import gaussian_filter1d\n"
        "n = int(sys.argv[1]); x = np.sin(0.37 * np.arange(n * 3)) + 0.01 * np.arange(n * 3)\n"
        "y = gaussian_filter1d(x.reshape(n, 3), 20, axis=0, mode='nearest')\n"
        "print(' '.join(repr(v) for v in y.ravel()))\n",
        {std::to_string(n)});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::istringstream in(r.out);
    double v, err = 0;
    std::size_t k = 0;
    while (in >> v) err = std::max(err, std::abs(v - y[k++]));
    EXPECT_EQ(k, y.size());
    EXPECT_LE(err, 1e-12) << "n = " << n;
  }
}

// ---- input errors -------------------------------------------------------------------------

TEST(FeaturesErrors, WrongJointCount) {
  EXPECT_THROW(motion::compute_features(motion_with_joints(24, 10)), InputError);
  EXPECT_THROW(motion::compute_features(motion_with_joints(0, 10)), InputError);
}

TEST(FeaturesErrors, TooFewFrames) {
  EXPECT_THROW(motion::compute_features(synthetic_walk(1)), InputError);
  Motion empty = synthetic_walk(1);
  empty.positions.clear();
  EXPECT_THROW(motion::compute_features(empty), InputError);
}

TEST(FeaturesErrors, NonFiniteValues) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    Motion m = synthetic_walk(10);
    m.positions[5 * 66 + 7] = bad;
    EXPECT_THROW(motion::compute_features(m), InputError);
  }
}

TEST(FeaturesErrors, WrongJointSetAndRaggedData) {
  Motion m = synthetic_walk(10);
  m.joint_set = "smpl24";
  EXPECT_THROW(motion::compute_features(m), InputError);
  m = synthetic_walk(10);
  m.positions.pop_back();
  EXPECT_THROW(motion::compute_features(m), InputError);
}

TEST(FeaturesErrors, DegeneratePoses) {
  EXPECT_THROW(motion::compute_features(motion_with_joints(22, 10)), InputError);  // all at 0
  Motion m = synthetic_walk(10);
  for (int j = 0; j < 22; ++j) m.joint(4, j)[0] = m.joint(4, j)[2] = 0.0f;  // a vertical stick
  EXPECT_THROW(motion::compute_features(m), InputError);
}

TEST(FeaturesErrors, BadFeetThresholdIsAUsageError) {
  const Motion m = synthetic_walk(5);
  EXPECT_THROW(motion::compute_features(m, -0.1), UsageError);
  EXPECT_THROW(motion::compute_features(m, std::numeric_limits<double>::quiet_NaN()), UsageError);
  // A zero threshold is valid: no foot is ever in contact.
  const motion::Features f = motion::compute_features(m, 0.0);
  for (std::int64_t t = 0; t < f.frames; ++t)
    for (int k = 0; k < 4; ++k) EXPECT_EQ(f.data[t * 263 + 259 + k], 0.0f);
}

TEST(FeaturesErrors, RecoverChecksShapeAndValues) {
  motion::Features f;
  EXPECT_THROW(motion::recover_from_ric(f), InputError);
  f.frames = 2;
  f.data.assign(2 * 263 - 1, 0.0f);
  EXPECT_THROW(motion::recover_from_ric(f), InputError);
  f.data.assign(2 * 263, 0.0f);
  EXPECT_NO_THROW(motion::recover_from_ric(f));
  f.data[300] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(motion::recover_from_ric(f), InputError);
}

TEST(FeaturesErrors, ArrayShapesNameTheFile) {
  try {
    motion::joints_from_array(Array(DType::Float32, {5, 24, 3}), "clip.npy");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("clip.npy"), std::string::npos) << e.what();
  }
  EXPECT_THROW(motion::features_from_array(Array(DType::Float32, {5, 262}), "f.npy"), InputError);
  EXPECT_THROW(motion::features_from_array(Array(DType::Float32, {263}), "f.npy"), InputError);
}

// ---- CLI ------------------------------------------------------------------------------------

namespace {
bool cli_built() {
  const std::string cli = test::cli_path();
  return !cli.empty() && std::ifstream(cli).good();
}
}  // namespace

TEST(FeaturesCli, FeaturesAndRecoverOnTheReferenceClip) {
  OAD2D_REQUIRE_FIXTURES(dir, "humanml3d");
  if (!cli_built()) GTEST_SKIP() << "oad2d CLI not built";
  test::TempDir tmp;
  const auto r = test::run_cli({"features", "--in", dir + "/new_joints_012314_171.npy", "--out",
                                tmp.file("f.npy")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  const Array fa = npy::load(tmp.file("f.npy"));
  EXPECT_EQ(fa.dtype(), DType::Float32);
  ASSERT_EQ(fa.shape(), (std::vector<std::int64_t>{170, 263}));
  expect_groups_match(motion::features_from_array(fa, "f.npy"),
                      load_features(dir + "/new_joint_vecs_012314.npy"), 170, 1e-4, "cli");

  const auto r2 = test::run_cli({"recover", "--in", dir + "/new_joint_vecs_012314.npy", "--out",
                                 tmp.file("j.npy")});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const Array ja = npy::load(tmp.file("j.npy"));
  EXPECT_EQ(ja.dtype(), DType::Float32);
  ASSERT_EQ(ja.shape(), (std::vector<std::int64_t>{170, 22, 3}));
  EXPECT_LE(max_abs_diff(ja.to_vector<float>(),
                         npy::load(dir + "/new_joints_012314.npy").to_vector<float>()),
            1e-5);
}

TEST(FeaturesCli, ShapeErrorsExitThreeNamingTheFile) {
  if (!cli_built()) GTEST_SKIP() << "oad2d CLI not built";
  test::TempDir tmp;
  const std::string feats = tmp.file("feats.npy"), joints = tmp.file("joints.npy");
  npy::save(feats, Array(DType::Float32, {4, 263}));
  npy::save(joints, Array(DType::Float32, {4, 22, 3}));
  const std::string one = tmp.file("one_frame.npy");
  npy::save(one, motion::joints_to_array(synthetic_walk(1)));

  const auto a = test::run_cli({"features", "--in", feats, "--out", tmp.file("x.npy")});
  EXPECT_EQ(a.exit_code, 3) << a.err;
  EXPECT_NE(a.err.find(feats), std::string::npos) << a.err;
  const auto b = test::run_cli({"recover", "--in", joints, "--out", tmp.file("y.npy")});
  EXPECT_EQ(b.exit_code, 3) << b.err;
  EXPECT_NE(b.err.find(joints), std::string::npos) << b.err;
  const auto c = test::run_cli({"features", "--in", one, "--out", tmp.file("z.npy")});
  EXPECT_EQ(c.exit_code, 3) << c.err;
  EXPECT_NE(c.err.find(one), std::string::npos) << c.err;
  // Nothing is written on failure.
  for (const char* name : {"x.npy", "y.npy", "z.npy"})
    EXPECT_FALSE(std::ifstream(tmp.file(name)).good()) << name;
  const auto d = test::run_cli({"features", "--in", tmp.file("missing.npy"), "--out",
                                tmp.file("w.npy")});
  EXPECT_NE(d.exit_code, 0);
}
