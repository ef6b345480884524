// Lifting BlazePose world landmarks to HumanML3D-22 motion (lift/lift.hpp), on
// hand-made landmark sequences: a body standing and turning with swinging arms, seen by a camera
// that looks down, with gaps and unreliable joints.
#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "oad2d/core/error.hpp"
#include "oad2d/lift/lift.hpp"
#include "oad2d/skeleton/joint_maps.hpp"
#include "skeleton/smpl_rest_pose.hpp"

namespace pl = oad2d::lift;
namespace sk = oad2d::skeleton;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Hand-made landmarks as flat arrays (easy to write and to corrupt in a test), turned into the
// tracker's vision::PersonTrack that the lifting takes.
struct TestFrame {
  double time_s = 0;
  std::int64_t frame_index = 0;
  std::array<float, 99> world{};
  std::array<float, 33> confidence{};
  std::array<std::uint8_t, 33> inferred{};
  bool has_image = false;
  std::array<float, 99> image{};
};
struct TestTrack {
  double fps = 30;  // only documents how the frames were made: the lifting reads the time stamps
  int image_width = 0, image_height = 0;
  std::vector<TestFrame> frames;
};

oad2d::vision::PersonTrack person_track(const TestTrack& t) {
  oad2d::vision::PersonTrack track;
  track.id = 0;
  for (const auto& f : t.frames) {
    oad2d::vision::TrackedFrame out;
    out.time_s = f.time_s;
    out.frame_index = f.frame_index;
    for (int j = 0; j < 33; ++j) {
      out.person.pose.world.emplace_back(f.world[3 * j], f.world[3 * j + 1], f.world[3 * j + 2]);
      if (f.has_image) out.person.pose.image.emplace_back(f.image[3 * j], f.image[3 * j + 1], 0.0f);
    }
    out.person.confidence.assign(f.confidence.begin(), f.confidence.end());
    out.person.inferred.assign(f.inferred.begin(), f.inferred.end());
    track.frames.push_back(std::move(out));
  }
  return track;
}

// These tests were written for the steps at σ = 40 ms (the lifting's smoothing before analyze's
// 80 ms became its default); they check the steps, not the default.
pl::LiftOptions test_options() {
  pl::LiftOptions o;
  o.smooth_sigma_s = 0.04;
  return o;
}

pl::LiftResult lift(const TestTrack& t, const pl::LiftOptions& o = test_options()) {
  return pl::lift_person(person_track(t), cv::Size(t.image_width, t.image_height), o);
}
using V3 = std::array<double, 3>;

V3 add(V3 a, V3 b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 sub(V3 a, V3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 scale(V3 a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(V3 a, V3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// BlazePose-33 landmarks of a standing body in the motion frame (Y up, facing +Z = towards the
// camera, left at +X), hip-centred, at time s: yaw ψ(s) about the vertical and arms swinging.
std::array<V3, 33> body(double s, double yaw_amp = 0.6) {
  static const std::vector<float> rest = oad2d::test::smpl_rest_pose();
  auto J = [&](int j) { return V3{rest[j * 3], rest[j * 3 + 1], rest[j * 3 + 2]}; };
  std::array<V3, 33> b{};
  const V3 head = J(15);
  b[0] = add(head, {0, 0.0, 0.10});
  b[1] = add(head, {0.02, 0.03, 0.08});
  b[2] = add(head, {0.035, 0.03, 0.08});
  b[3] = add(head, {0.05, 0.03, 0.075});
  b[4] = add(head, {-0.02, 0.03, 0.08});
  b[5] = add(head, {-0.035, 0.03, 0.08});
  b[6] = add(head, {-0.05, 0.03, 0.075});
  b[7] = add(head, {0.07, 0.01, 0.0});
  b[8] = add(head, {-0.07, 0.01, 0.0});
  b[9] = add(head, {0.02, -0.04, 0.09});
  b[10] = add(head, {-0.02, -0.04, 0.09});
  b[11] = J(16);
  b[12] = J(17);
  b[23] = J(1);
  b[24] = J(2);
  b[25] = J(4);
  b[26] = J(5);
  b[27] = J(7);
  b[28] = J(8);
  b[29] = add(J(7), {0, -0.05, -0.05});
  b[30] = add(J(8), {0, -0.05, -0.05});
  b[31] = add(J(10), {0, -0.02, 0.08});
  b[32] = add(J(11), {0, -0.02, 0.08});
  // Arms: elbow, wrist and hand points rotated about the shoulder's x axis (forward swing).
  for (int side = 0; side < 2; ++side) {
    const int sh = side == 0 ? 16 : 17;
    const double a = (side == 0 ? 1 : -1) * 0.5 * std::sin(2.0 * s);
    auto swing = [&](V3 p) {
      const V3 d = sub(p, J(sh));
      return add(J(sh), V3{d[0], std::cos(a) * d[1] - std::sin(a) * d[2], std::sin(a) * d[1] + std::cos(a) * d[2]});
    };
    const V3 elbow = J(side == 0 ? 18 : 19), wrist = J(side == 0 ? 20 : 21);
    const V3 dir = sub(wrist, elbow);
    b[13 + side] = swing(elbow);
    b[15 + side] = swing(wrist);
    b[17 + side] = swing(add(wrist, scale(dir, 0.35)));                    // pinky
    b[19 + side] = swing(add(wrist, add(scale(dir, 0.40), {0, 0, 0.02})));  // index
    b[21 + side] = swing(add(wrist, add(scale(dir, 0.2), {0, 0, 0.04})));   // thumb
  }
  // Hip-centred, then the yaw.
  const V3 mid = scale(add(b[23], b[24]), 0.5);
  const double psi = yaw_amp * std::sin(0.5 * s), c = std::cos(psi), sn = std::sin(psi);
  for (auto& p : b) {
    p = sub(p, mid);
    p = {c * p[0] + sn * p[2], p[1], -sn * p[0] + c * p[2]};
  }
  return b;
}

// The camera's axes in the motion frame for a camera pitched down by `pitch` and rolled by
// `roll` (about its optical axis; > 0 dips its right side): written out independently of the
// code under test.
struct Cam {
  V3 x, y, z;
};
Cam camera(double pitch, double roll) {
  const double c = std::cos(pitch), s = std::sin(pitch);
  const V3 x0{1, 0, 0}, y0{0, -c, s}, z0{0, -s, -c};
  const double cr = std::cos(roll), sr = std::sin(roll);
  return {add(scale(x0, cr), scale(y0, sr)), add(scale(y0, cr), scale(x0, -sr)), z0};
}

TestTrack make_track(double fps, double seconds, const Cam& cam, double yaw_amp = 0.6) {
  TestTrack tr;
  tr.fps = fps;
  const int n = static_cast<int>(std::lround(seconds * fps));
  for (int i = 0; i < n; ++i) {
    TestFrame f;
    f.time_s = 10.0 + i / fps;  // the track's time base need not start at 0
    f.frame_index = 300 + i;
    const auto b = body(i / fps, yaw_amp);
    for (int j = 0; j < 33; ++j) {
      f.world[3 * j] = static_cast<float>(dot(b[j], cam.x));
      f.world[3 * j + 1] = static_cast<float>(dot(b[j], cam.y));
      f.world[3 * j + 2] = static_cast<float>(dot(b[j], cam.z));
      f.confidence[j] = 0.95f;
    }
    tr.frames.push_back(f);
  }
  return tr;
}

// Expected HumanML3D-22 root-relative joints at time s (the map applied in the motion frame).
std::vector<float> expected(double s) {
  const auto b = body(s);
  std::vector<float> src(99);
  for (int j = 0; j < 33; ++j)
    for (int k = 0; k < 3; ++k) src[3 * j + k] = static_cast<float>(b[j][k]);
  const auto& m = sk::joint_map(sk::JointSetId::BlazePose33, sk::JointSetId::HumanML3D22);
  std::vector<float> out = sk::apply_joint_map(m, src);
  const float r0 = out[0], r1 = out[1], r2 = out[2];
  for (int j = 0; j < 22; ++j) {
    out[3 * j] -= r0;
    out[3 * j + 1] -= r1;
    out[3 * j + 2] -= r2;
  }
  return out;
}

double max_error(const oad2d::Motion& m, std::int64_t t, double s) {
  const auto e = expected(s);
  double worst = 0;
  for (int j = 0; j < 22; ++j) {
    const float* p = m.joint(t, j);
    const double d = std::sqrt(std::pow(p[0] - e[3 * j], 2) + std::pow(p[1] - e[3 * j + 1], 2) + std::pow(p[2] - e[3 * j + 2], 2));
    worst = std::max(worst, d);
  }
  return worst;
}

}  // namespace

TEST(LiftLandmarks, EstimatesTheCameraPitchAndRollFromStandingFrames) {
  for (double pitch_deg : {0.0, 15.0, 35.0}) {
    for (double roll_deg : {0.0, 8.0}) {
      const auto tr = make_track(30, 2.0, camera(pitch_deg * kPi / 180, roll_deg * kPi / 180));
      std::vector<std::array<float, 99>> w;
      std::vector<std::array<float, 33>> c;
      for (const auto& f : tr.frames) {
        w.push_back(f.world);
        c.push_back(f.confidence);
      }
      const pl::CameraUp up = pl::estimate_up(w, c);
      EXPECT_EQ(up.method, "standing");
      EXPECT_EQ(up.frames_used, 60);
      // The body axis (mid-ankle → mid-shoulder) of the SMPL rest pose leans ~1° from vertical.
      EXPECT_NEAR(up.pitch_deg, pitch_deg, 2.5) << pitch_deg << " " << roll_deg;
      EXPECT_NEAR(up.roll_deg, roll_deg, 1.5) << pitch_deg << " " << roll_deg;
    }
  }
}

TEST(LiftLandmarks, FallsBackToTheTrunkAndThenToALevelCamera) {
  auto tr = make_track(30, 1.0, camera(0.3, 0));
  std::vector<std::array<float, 99>> w;
  std::vector<std::array<float, 33>> c;
  for (auto& f : tr.frames) {
    f.confidence[27] = f.confidence[28] = 0.1f;  // ankles unreliable: no standing frame
    w.push_back(f.world);
    c.push_back(f.confidence);
  }
  EXPECT_EQ(pl::estimate_up(w, c).method, "trunk");
  for (auto& cc : c) cc.fill(0.1f);
  const pl::CameraUp level = pl::estimate_up(w, c);
  EXPECT_EQ(level.method, "level");
  EXPECT_NEAR(level.pitch_deg, 0.0, 1e-9);
}

TEST(LiftLandmarks, RecoversTheMotionUnderATiltedCameraAt20Fps) {
  const auto track = make_track(30, 3.0, camera(25 * kPi / 180, 0.05));
  const pl::LiftResult r = lift(track);
  ASSERT_EQ(r.segments.size(), 1u);
  const auto& seg = r.segments[0];
  const oad2d::Motion& m = seg.motion.motion;
  EXPECT_EQ(m.joint_set, "humanml3d22");
  EXPECT_DOUBLE_EQ(m.fps, 20.0);
  // 90 frames at 30 fps span 89/30 s → floor(89/30 · 20) + 1 = 60 frames at 20 fps.
  EXPECT_EQ(m.frames(), 60);
  EXPECT_DOUBLE_EQ(seg.start_time_s, 10.0);
  EXPECT_EQ(seg.motion.frame_confidence.size(), 60u);
  for (std::int64_t t = 0; t < m.frames(); ++t) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.joint(t, 0)[k], 0.0f);  // root-relative
    EXPECT_LT(max_error(m, t, t / 20.0), 0.03) << t;
    EXPECT_EQ(seg.bridged[t], 0);
  }
  // Y is up: the head is above the pelvis, the ankles below.
  EXPECT_GT(m.joint(30, 15)[1], 0.4f);
  EXPECT_LT(m.joint(30, 7)[1], -0.7f);
}

TEST(LiftLandmarks, BridgesShortGapsAndReportsThem) {
  auto track = make_track(30, 3.0, camera(0.2, 0));
  // Frames 30..37 (0.27 s) are missing.
  track.frames.erase(track.frames.begin() + 30, track.frames.begin() + 38);
  const pl::LiftResult r = lift(track);
  ASSERT_EQ(r.segments.size(), 1u);
  const auto& seg = r.segments[0];
  EXPECT_EQ(seg.motion.motion.frames(), 60);
  std::vector<std::int64_t> want;
  for (int i = 30; i < 38; ++i) want.push_back(300 + i);
  EXPECT_EQ(seg.bridged_source_frames, want);
  // Output frames whose time falls inside (29/30 s, 38/30 s) are bridged, the others not.
  for (std::int64_t t = 0; t < 60; ++t) {
    const double s = t / 20.0;
    const bool inside = s > 29.0 / 30 + 1e-9 && s < 38.0 / 30 - 1e-9;
    EXPECT_EQ(seg.bridged[t] != 0, inside) << t;
    // The body moves slowly; linear bridging stays within a few cm of the truth.
    EXPECT_LT(max_error(seg.motion.motion, t, s), inside ? 0.06 : 0.03) << t;
  }
}

TEST(LiftLandmarks, UpsideDownFramesAreBridgedAndAFlippedTrackIsDropped) {
  auto track = make_track(30, 3.0, camera(0.2, 0));
  // Frames 30..37: the body flipped head over heels (world landmarks are hip-centred, so
  // negating y turns it upside down), as BlazePose returns for some small people from above.
  auto flip = [](TestFrame& f) {
    for (int j = 0; j < 33; ++j) f.world[3 * j + 1] = -f.world[3 * j + 1];
  };
  for (int i = 30; i < 38; ++i) flip(track.frames[i]);
  const pl::LiftResult r = lift(track);
  ASSERT_EQ(r.segments.size(), 1u);
  const auto& seg = r.segments[0];
  EXPECT_EQ(seg.flipped_frames, 8);
  EXPECT_EQ(seg.bridged_source_frames.size(), 8u);
  for (std::int64_t t = 0; t < seg.motion.motion.frames(); ++t) {
    const double s = t / 20.0;
    // Bridged like a gap: the lifted body stays upright and close to the truth.
    EXPECT_LT(max_error(seg.motion.motion, t, s), 0.06) << t;
  }
  // A track flipped in most frames is not readable: dropped, not lifted upside down.
  auto upside_down = make_track(30, 3.0, camera(0.2, 0));
  for (auto& f : upside_down.frames) flip(f);
  const pl::LiftResult d = lift(upside_down);
  EXPECT_TRUE(d.segments.empty());
  EXPECT_EQ(d.dropped.size(), 1u);
}

TEST(LiftLandmarks, LongGapsSplitTheTrack) {
  auto track = make_track(30, 4.0, camera(0.2, 0));
  track.frames.erase(track.frames.begin() + 40, track.frames.begin() + 70);  // 1 s missing
  const pl::LiftResult r = lift(track);
  ASSERT_EQ(r.segments.size(), 2u);
  EXPECT_EQ(r.segments[0].first_source, 0);
  EXPECT_EQ(r.segments[0].last_source, 39);
  EXPECT_EQ(r.segments[1].first_source, 40);
  EXPECT_NEAR(r.segments[1].start_time_s, 10.0 + 70 / 30.0, 1e-9);
  // A too-short piece is dropped and reported.
  auto t2 = make_track(30, 3.0, camera(0.2, 0));
  t2.frames.erase(t2.frames.begin() + 5, t2.frames.begin() + 40);  // first piece: 5 frames
  const pl::LiftResult r2 = lift(t2);
  ASSERT_EQ(r2.segments.size(), 1u);
  ASSERT_EQ(r2.dropped.size(), 1u);
  EXPECT_NEAR(r2.dropped[0].first, 10.0, 1e-9);
}

TEST(LiftLandmarks, UnreliableJointsAreReplacedByConfidenceWeightedInterpolation) {
  auto track = make_track(30, 3.0, camera(0.2, 0));
  for (int i = 40; i < 46; ++i) {
    auto& f = track.frames[i];
    for (int j : {15, 17, 19, 21}) {  // the left wrist and hand points jump 1 m with low confidence
      f.world[3 * j] += 1.0f;
      f.confidence[j] = 0.05f;
    }
  }
  const pl::LiftResult r = lift(track);
  ASSERT_EQ(r.segments.size(), 1u);
  const oad2d::Motion& m = r.segments[0].motion.motion;
  for (std::int64_t t = 24; t < 34; ++t) {
    const auto e = expected(t / 20.0);
    const float* p = m.joint(t, 20);  // left wrist
    EXPECT_NEAR(p[0], e[60], 0.06) << t;
    // Output frames 27..30 (1.35–1.5 s) lie inside the unreliable stretch (source 40..45).
    if (t >= 27 && t <= 30) EXPECT_LT(m.confidence[t * 22 + 20], 0.5f) << t;
    else EXPECT_GT(m.confidence[t * 22 + 20], 0.9f) << t;
  }
}

TEST(LiftLandmarks, BoneLengthsAreMadeConsistent) {
  auto track = make_track(30, 2.0, camera(0.2, 0));
  std::mt19937_64 rng(4);
  std::normal_distribution<float> n(0.0f, 0.01f);
  for (auto& f : track.frames)
    for (auto& v : f.world) v += n(rng);
  pl::LiftOptions o;
  o.smooth_sigma_s = 0;
  const pl::LiftResult r = lift(track, o);
  const oad2d::Motion& m = r.segments.at(0).motion.motion;
  const int parents[22] = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19};
  for (int j = 1; j < 22; ++j) {
    double lo = 1e9, hi = 0;
    for (std::int64_t t = 0; t < m.frames(); ++t) {
      const float* a = m.joint(t, j);
      const float* b = m.joint(t, parents[j]);
      const double d = std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) + std::pow(a[2] - b[2], 2));
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    EXPECT_LT(hi - lo, 1e-5) << j;
  }
}

TEST(LiftLandmarks, ImageLandmarksGiveBoxCues) {
  auto track = make_track(30, 1.5, camera(0.2, 0));
  track.image_width = 640;
  track.image_height = 480;
  for (auto& f : track.frames) {
    f.has_image = true;
    for (int j = 0; j < 33; ++j) {
      f.image[3 * j] = 320 + 200 * f.world[3 * j];
      f.image[3 * j + 1] = 240 + 200 * f.world[3 * j + 1];
    }
  }
  const pl::LiftResult r = lift(track);
  const auto& cues = r.segments.at(0).cues;
  ASSERT_EQ(cues.frames.size(), static_cast<std::size_t>(r.segments[0].motion.motion.frames()));
  EXPECT_EQ(cues.image_width, 640);
  EXPECT_EQ(cues.world_from_camera, r.camera.world_from_camera);
  for (const auto& c : cues.frames) {
    EXPECT_TRUE(c.valid);
    // A ~1.5 m tall body at 200 px/m (HumanML3D joints: ankles to head ≈ 1.4 m).
    EXPECT_NEAR(c.bbox_h, 200 * 1.45, 40);
  }
}

// Foot contacts from the image: a foot whose ankle and toe stand still in the picture is
// planted; one that moves faster than contact_speed_diag_per_s box diagonals a second is not.
TEST(LiftLandmarks, StillFeetInTheImageArePlanted) {
  auto track = make_track(40, 2.0, camera(0.2, 0), 0.0);  // no yaw: the body stands still
  track.image_width = 640;
  track.image_height = 480;
  for (std::size_t i = 0; i < track.frames.size(); ++i) {
    auto& f = track.frames[i];
    f.has_image = true;
    for (int j = 0; j < 33; ++j) {
      f.image[3 * j] = 320 + 200 * f.world[3 * j];
      f.image[3 * j + 1] = 240 + 200 * f.world[3 * j + 1];
    }
    // BlazePose 28/30/32: right ankle, heel, foot index — slide them 1 box diagonal per second.
    const double since = f.time_s - track.frames[0].time_s;
    const float dx = static_cast<float>(since * std::hypot(200 * 0.5, 200 * 1.45));
    for (int j : {28, 30, 32}) f.image[3 * j] += dx;
  }
  pl::LiftOptions on = test_options();
  on.contact_speed_diag_per_s = 0.15;
  const pl::LiftResult r = lift(track, on);
  const auto& frames = r.segments.at(0).cues.frames;
  ASSERT_GT(frames.size(), 20u);
  int left = 0, right = 0, judged = 0;
  for (std::size_t t = 3; t + 3 < frames.size(); ++t) {
    ++judged;
    left += frames[t].contact_left == 1;
    right += frames[t].contact_right == 1;
  }
  EXPECT_EQ(left, judged);
  EXPECT_EQ(right, 0);
  for (const auto& c : lift(track).segments.at(0).cues.frames) EXPECT_EQ(c.contact_left, -1);  // off by default
}

TEST(LiftLandmarks, BadInputNamesTheFrame) {
  auto track = make_track(30, 1.0, camera(0.2, 0));
  track.frames[5].time_s = track.frames[4].time_s;
  try {
    lift(track);
    FAIL();
  } catch (const oad2d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 305"), std::string::npos) << e.what();
  }
  auto t2 = make_track(30, 1.0, camera(0.2, 0));
  t2.frames[3].world[7] = std::nanf("");
  EXPECT_THROW(lift(t2), oad2d::InputError);
  TestTrack empty;
  EXPECT_TRUE(lift(empty).segments.empty());
}
