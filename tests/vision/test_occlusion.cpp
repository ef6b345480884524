// Occlusion completion on synthetic flow fields with known motion.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "oad2d/core/error.hpp"

#include "oad2d/vision/occlusion.hpp"
#include "oad2d/vision/occlusion_eval.hpp"

namespace ov = oad2d::vision;

namespace {

constexpr int J = 33;
const cv::Size kImage(400, 400);

// A standing stick figure (arbitrary but with every joint distinct), pixels.
std::vector<cv::Point3f> figure(cv::Point2f offset) {
  std::vector<cv::Point3f> p(J);
  for (int j = 0; j < J; ++j) {
    const float x = 150 + 8.0f * (j % 7), y = 80 + 7.0f * j;
    p[j] = {x + offset.x, y + offset.y, 0.0f};
  }
  return p;
}

// Backward flow: the scene moved by `motion` between t−1 and t, so F = −motion everywhere;
// inside `other` (an occluder moving its own way) F = −other_motion.
ov::FlowField flow(cv::Point2f motion, cv::Rect other = {}, cv::Point2f other_motion = {}) {
  ov::FlowField f;
  f.roi = cv::Rect(0, 0, kImage.width, kImage.height);
  f.flow = cv::Mat(kImage, CV_32FC2, cv::Scalar(-motion.x, -motion.y));
  if (other.area() > 0) f.flow(other).setTo(cv::Scalar(-other_motion.x, -other_motion.y));
  return f;
}

float dist(const cv::Point3f& a, const cv::Point3f& b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace

TEST(Occlusion, FirstFramePassesThrough) {
  ov::OcclusionCompleter c;
  auto pts = figure({0, 0});
  std::vector<float> vis(J, 0.9f), pres(J, 0.9f);
  vis[5] = 0.1f;
  std::vector<std::uint8_t> inf;
  std::vector<float> conf;
  c.complete(pts, vis, pres, nullptr, kImage, inf, conf);
  EXPECT_EQ(pts[5].x, figure({0, 0})[5].x);
  EXPECT_EQ(inf, std::vector<std::uint8_t>(J, 0));
  EXPECT_FLOAT_EQ(conf[5], 0.1f);
  EXPECT_TRUE(c.has_state());
}

TEST(Occlusion, KnownTranslationFlowCarriesHiddenJoints) {
  ov::OcclusionOptions o;
  o.model_keep = 1.0f;  // trust the propagation only, to see it alone
  ov::OcclusionCompleter c(o);
  const cv::Point2f step(3.0f, -2.0f);
  std::vector<float> vis(J, 0.95f), pres(J, 0.95f);
  std::vector<std::uint8_t> inf;
  std::vector<float> conf;
  auto p0 = figure({0, 0});
  c.complete(p0, vis, pres, nullptr, kImage, inf, conf);
  const auto f = flow(step);
  for (int t = 1; t <= 5; ++t) {
    const auto truth = figure(step * static_cast<float>(t));
    auto model = truth;
    std::vector<float> v = vis;
    for (int j : {13, 15, 17, 19, 21}) {  // left arm hidden; the model guesses garbage
      v[j] = 0.05f;
      model[j] = {0, 0, 0};
    }
    c.complete(model, v, pres, &f, kImage, inf, conf);
    for (int j : {13, 15, 17, 19, 21}) {
      EXPECT_TRUE(inf[j]);
      EXPECT_LT(dist(model[j], truth[j]), 0.05f) << "joint " << j << " frame " << t;
      EXPECT_NEAR(conf[j], 0.95f * std::pow(0.9f, static_cast<float>(t)), 1e-5);
    }
    EXPECT_FALSE(inf[0]);
    EXPECT_EQ(model[0].x, truth[0].x);  // observed joints pass through
  }
}

TEST(Occlusion, FlowOfAMovingOccluderIsOverruled) {
  ov::OcclusionOptions o;
  o.model_keep = 1.0f;
  ov::OcclusionCompleter c(o);
  const cv::Point2f step(4.0f, 0.0f);
  std::vector<float> vis(J, 0.9f), pres(J, 0.9f);
  std::vector<std::uint8_t> inf;
  std::vector<float> conf;
  auto p0 = figure({0, 0});
  c.complete(p0, vis, pres, nullptr, kImage, inf, conf);
  // A grey box over the legs moving left at 10 px/frame: the flow there is the box's.
  const cv::Rect box(100, 240, 200, 160);
  const auto f = flow(step, box, {-10.0f, 0.0f});
  const auto truth = figure(step);
  auto model = truth;
  std::vector<float> v = vis;
  std::vector<int> hidden;
  for (int j = 0; j < J; ++j)
    if (p0[j].y >= 240) {
      hidden.push_back(j);
      v[j] = 0.0f;
      model[j] = {-100, -100, 0};
    }
  ASSERT_FALSE(hidden.empty());
  c.complete(model, v, pres, &f, kImage, inf, conf);
  for (int j : hidden) {
    EXPECT_TRUE(inf[j]);
    // The body moved +4 px; following the occluder's flow would be 14 px off.
    EXPECT_LT(dist(model[j], truth[j]), 0.5f) << "joint " << j;
  }
}

TEST(Occlusion, WholePersonPropagatedByFlow) {
  ov::OcclusionCompleter c;
  const cv::Point2f step(-2.0f, 1.5f);
  std::vector<float> vis(J, 0.9f), pres(J, 0.9f);
  std::vector<std::uint8_t> inf;
  std::vector<float> conf;
  std::vector<cv::Point3f> pts;
  EXPECT_FALSE(c.propagate_all(nullptr, kImage, pts, inf, conf));  // no state yet
  auto p0 = figure({0, 0});
  c.complete(p0, vis, pres, nullptr, kImage, inf, conf);
  const auto f = flow(step);
  for (int t = 1; t <= 3; ++t) {
    ASSERT_TRUE(c.propagate_all(&f, kImage, pts, inf, conf));
    const auto truth = figure(step * static_cast<float>(t));
    for (int j = 0; j < J; ++j) {
      EXPECT_LT(dist(pts[j], truth[j]), 0.05f);
      EXPECT_TRUE(inf[j]);
    }
    EXPECT_NEAR(conf[0], 0.9f * std::pow(0.9f, static_cast<float>(t)), 1e-5);
  }
}

TEST(Occlusion, PropagationStopsAfterMaxFrames) {
  ov::OcclusionOptions o;
  o.max_inferred_frames = 2;
  ov::OcclusionCompleter c(o);
  std::vector<float> vis(J, 0.9f), pres(J, 0.9f);
  std::vector<std::uint8_t> inf;
  std::vector<float> conf;
  std::vector<cv::Point3f> pts;
  auto p0 = figure({0, 0});
  c.complete(p0, vis, pres, nullptr, kImage, inf, conf);
  EXPECT_TRUE(c.propagate_all(nullptr, kImage, pts, inf, conf));
  EXPECT_TRUE(c.propagate_all(nullptr, kImage, pts, inf, conf));
  EXPECT_FALSE(c.propagate_all(nullptr, kImage, pts, inf, conf));
}

TEST(Occlusion, BoneLengthIsKept) {
  ov::OcclusionOptions o;
  o.model_keep = 1.0f;
  o.flow_sigma = 100.0f;  // trust the (static) flow completely
  ov::OcclusionCompleter c(o);
  std::vector<float> vis(J, 0.9f), pres(J, 0.9f);
  std::vector<std::uint8_t> inf;
  std::vector<float> conf;
  auto p0 = figure({0, 0});
  p0[13] = {100, 100, 0};  // left elbow
  p0[15] = {100, 110, 0};  // left wrist, forearm 10 px
  c.complete(p0, vis, pres, nullptr, kImage, inf, conf);
  // The elbow jumps 20 px right, the wrist is hidden and the flow says it stayed.
  auto p1 = p0;
  p1[13] = {120, 100, 0};
  std::vector<float> v = vis;
  for (int j : {15, 17, 19, 21}) v[j] = 0.0f;
  const auto f = flow({0, 0});
  c.complete(p1, v, pres, &f, kImage, inf, conf);
  EXPECT_TRUE(inf[15]);
  // Without the constraint the wrist would stay at (100, 110): 22.4 px from the elbow.
  EXPECT_NEAR(dist(p1[15], p1[13]), 10.0f * 1.25f, 1e-3);
}

TEST(Occlusion, OutOfFrameJointsAreInferred) {
  ov::OcclusionOptions o;
  o.model_keep = 1.0f;
  ov::OcclusionCompleter c(o);
  std::vector<float> vis(J, 0.9f), pres(J, 0.9f);
  std::vector<std::uint8_t> inf;
  std::vector<float> conf;
  auto p0 = figure({0, 0});
  p0[0] = {395, 10, 0};
  c.complete(p0, vis, pres, nullptr, kImage, inf, conf);
  // Everything moves +10 px in x; joint 0 leaves the frame (its flow is unavailable there).
  auto p1 = p0;
  for (auto& p : p1) p.x += 10;
  c.complete(p1, vis, pres, nullptr, kImage, inf, conf);
  EXPECT_TRUE(inf[0]);
  EXPECT_NEAR(p1[0].x, 405, 1e-3);  // carried with the body
  EXPECT_FALSE(inf[1]);
}

TEST(Occlusion, ModelEstimateReturnsAsOcclusionLasts) {
  ov::OcclusionOptions o;  // model_keep 0.85
  o.bone_slack = 10.0f;    // no bone clamp here: the blend alone
  ov::OcclusionCompleter c(o);
  std::vector<float> vis(J, 0.9f), pres(J, 0.9f);
  std::vector<std::uint8_t> inf;
  std::vector<float> conf;
  auto p0 = figure({0, 0});
  c.complete(p0, vis, pres, nullptr, kImage, inf, conf);
  // Nothing moves; the model insists that joint 20 sits 20 px to the right.
  const auto f = flow({0, 0});
  float prev_offset = 0;
  for (int t = 1; t <= 10; ++t) {
    auto m = figure({0, 0});
    m[20].x += 20;
    std::vector<float> v = vis;
    v[20] = 0.1f;
    c.complete(m, v, pres, &f, kImage, inf, conf);
    const float offset = m[20].x - p0[20].x;
    EXPECT_GT(offset, prev_offset);  // drifts towards the model's guess
    EXPECT_LT(offset, 20.0f);
    prev_offset = offset;
  }
}

// ---- the synthetic-occlusion benchmark's bookkeeping ----------------------------------------

namespace {
ov::PoseRecord walker(std::int64_t f, int id, float x0) {
  ov::PoseRecord r;
  r.frame_index = f;
  r.person_id = id;
  r.image = figure({x0 + 2.0f * f, 0});
  r.world.assign(J, {0, 0, 0});
  r.visibility.assign(J, 0.9f);
  r.presence.assign(J, 0.9f);
  r.confidence.assign(J, 0.9f);
  r.inferred.assign(J, 0);
  return r;
}
}  // namespace

TEST(OcclusionEval, PlanCoversLongTracksAndScoresHiddenJoints) {
  std::vector<ov::PoseRecord> clean;
  for (int f = 0; f < 40; ++f) clean.push_back(walker(f, 0, 0));
  for (int f = 0; f < 10; ++f) clean.push_back(walker(f, 1, 150));  // too short a track
  ov::OccluderOptions o;
  o.min_track_frames = 20;
  const ov::OccluderPlan plan = ov::plan_occluders(clean, o);
  EXPECT_EQ(plan.rects.size(), 40u);  // one occluder per frame of person 0 only
  for (const auto& [f, rects] : plan.rects) EXPECT_EQ(rects.size(), 1u);
  cv::Mat img(kImage, CV_8UC3, cv::Scalar(0, 0, 0));
  ov::paste_occluders(img, plan, 3);
  EXPECT_GT(cv::countNonZero(img.reshape(1) == 128), 0);

  // A perfect occluded run scores 0 px; one shifted by 3 px scores 3 px; none is all missed.
  const auto perfect = ov::occlusion_error(clean, clean, plan);
  EXPECT_GT(perfect.joints, 0);
  EXPECT_EQ(perfect.persons, 40);
  EXPECT_EQ(perfect.missed, 0);
  EXPECT_NEAR(perfect.mean_px, 0.0, 1e-9);
  EXPECT_NEAR(perfect.pck10, 1.0, 1e-9);
  auto shifted = clean;
  for (auto& r : shifted)
    for (auto& p : r.image) p.y += 3;
  const auto s = ov::occlusion_error(clean, shifted, plan);
  EXPECT_NEAR(s.mean_px, 3.0, 1e-4);
  EXPECT_NEAR(s.median_px, 3.0, 1e-4);
  const auto none = ov::occlusion_error(clean, {}, plan);
  EXPECT_EQ(none.missed, 40);
  EXPECT_EQ(none.pck10, 0.0);
}

TEST(Occlusion, AppearanceChangeHidesAJointTheModelCallsVisible) {
  ov::OcclusionOptions o;
  o.model_keep = 1.0f;
  ov::OcclusionCompleter c(o);
  std::vector<float> vis(J, 0.95f), pres(J, 0.95f);
  std::vector<std::uint8_t> inf;
  std::vector<float> conf;
  // A textured frame: every joint sits on its own pattern.
  cv::Mat gray(kImage, CV_8UC1);
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x) gray.at<uchar>(y, x) = static_cast<uchar>((x * 7 + y * 13) % 97 + 60);
  auto p0 = figure({0, 0});
  c.complete(p0, vis, pres, nullptr, kImage, inf, conf, &gray);
  auto p1 = figure({0, 0});
  c.complete(p1, vis, pres, nullptr, kImage, inf, conf, &gray);  // unchanged: all observed
  EXPECT_EQ(inf, std::vector<std::uint8_t>(J, 0));
  // A flat grey box slides over joints 25..32 (the legs); the model still says "visible" and
  // guesses them 15 px off.
  cv::Mat covered = gray.clone();
  cv::Rect box(100, 250, 200, 150);
  covered(box).setTo(200);
  auto p2 = figure({0, 0});
  for (int j = 25; j < J; ++j) p2[j].x += 15;
  c.complete(p2, vis, pres, nullptr, kImage, inf, conf, &covered);
  const auto truth = figure({0, 0});
  // Joints within a patch radius (3 % of the 229 px figure ≈ 7 px) of the box edge may go
  // either way; the others must be classified right.
  const cv::Rect inner(box.x + 8, box.y + 8, box.width - 16, box.height - 16);
  const cv::Rect outer(box.x - 8, box.y - 8, box.width + 16, box.height + 16);
  int hidden = 0;
  for (int j = 0; j < J; ++j) {
    const cv::Point q(static_cast<int>(truth[j].x), static_cast<int>(truth[j].y));
    if (inner.contains(q)) {
      ++hidden;
      EXPECT_TRUE(inf[j]) << "joint " << j;
      EXPECT_LT(dist(p2[j], truth[j]), 0.05f) << "joint " << j;  // carried, not guessed
    } else if (!outer.contains(q)) {
      EXPECT_FALSE(inf[j]) << "joint " << j;
    }
  }
  EXPECT_GE(hidden, 6);
  // The box stays: still hidden (the template is not the box).
  auto p3 = figure({0, 0});
  c.complete(p3, vis, pres, nullptr, kImage, inf, conf, &covered);
  EXPECT_TRUE(inf[30]);
  // It leaves: observed again.
  auto p4 = figure({0, 0});
  c.complete(p4, vis, pres, nullptr, kImage, inf, conf, &gray);
  EXPECT_FALSE(inf[30]);
}
