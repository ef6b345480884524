// Identity tracking without models: Hungarian assignment, crossing tracks, brief losses.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "oad2d/core/error.hpp"

#include "oad2d/vision/pose_tracker.hpp"

namespace ov = oad2d::vision;

TEST(Hungarian, SquareOptimum) {
  // Greedy would take (0,0)=1 then (1,1)=9 → 10; the optimum is (0,1)+(1,0) = 2+3 = 5.
  const std::vector<double> c = {1, 2, 3, 9};
  const auto m = ov::hungarian_assign(c, 2, 2);
  EXPECT_EQ(m, (std::vector<int>{1, 0}));
  // 3×3 textbook case, optimum 0→1, 1→0, 2→2 (cost 1 + 2 + 2 = 5).
  const std::vector<double> d = {4, 1, 3, 2, 0, 5, 3, 2, 2};
  EXPECT_EQ(ov::hungarian_assign(d, 3, 3), (std::vector<int>{1, 0, 2}));
}

TEST(Hungarian, RectangularAndInfeasible) {
  // 3 rows, 2 columns: one row stays unassigned.
  const std::vector<double> c = {5, 1, 1, 5, 0.5, 0.6};
  const auto m = ov::hungarian_assign(c, 3, 2);
  // Best: row 2 → col 0 (0.5) + row 0 → col 1 (1) = 1.5.
  EXPECT_EQ(m, (std::vector<int>{1, -1, 0}));
  // Infeasible entries are never used, even if that leaves rows unassigned.
  const double X = 1e9;
  const std::vector<double> e = {X, X, 1, X};
  EXPECT_EQ(ov::hungarian_assign(e, 2, 2, X), (std::vector<int>{-1, 0}));
  EXPECT_EQ(ov::hungarian_assign({}, 0, 3), std::vector<int>{});
  EXPECT_EQ(ov::hungarian_assign({}, 2, 0), (std::vector<int>{-1, -1}));
  EXPECT_THROW(ov::hungarian_assign({1, 2, 3}, 2, 2), oad2d::Error);
}

TEST(Hungarian, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 10);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 4;
    std::vector<double> c(n * n);
    for (auto& x : c) x = u(rng);
    std::vector<int> perm = {0, 1, 2, 3}, best;
    double best_cost = 1e18;
    do {
      double s = 0;
      for (int i = 0; i < n; ++i) s += c[i * n + perm[i]];
      if (s < best_cost) {
        best_cost = s;
        best = perm;
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
    const auto m = ov::hungarian_assign(c, n, n);
    double got = 0;
    for (int i = 0; i < n; ++i) got += c[i * n + m[i]];
    EXPECT_NEAR(got, best_cost, 1e-9);
  }
}

namespace {
cv::Rect2f box_at(float cx, float cy) { return {cx - 20, cy - 40, 40, 80}; }
}  // namespace

TEST(IdentityTracker, CrossingTracksKeepTheirIds) {
  // A walks right, B walks left along the same line; they coincide at frame 15.
  ov::IdentityTracker tracker;
  std::mt19937 rng(5);
  int id_a = -1, id_b = -1;
  for (int f = 0; f <= 30; ++f) {
    const double t = f / 30.0;
    const cv::Rect2f a = box_at(50 + 10.0f * f, 200), b = box_at(350 - 10.0f * f, 200);
    std::vector<ov::IdentityObservation> obs = {{a, -1}, {b, -1}};
    const bool swap = rng() % 2;  // the order of observations carries no identity
    if (swap) std::swap(obs[0], obs[1]);
    const auto ids = tracker.update(obs, t);
    const int ia = swap ? ids[1] : ids[0], ib = swap ? ids[0] : ids[1];
    if (f == 0) {
      id_a = ia;
      id_b = ib;
      EXPECT_NE(id_a, id_b);
    } else if (f != 15) {  // at f = 15 the two boxes are identical: no identity to check
      EXPECT_EQ(ia, id_a) << "frame " << f;
      EXPECT_EQ(ib, id_b) << "frame " << f;
    }
  }
  EXPECT_EQ(tracker.next_id(), 2);
}

TEST(IdentityTracker, CrossingWithOcclusionOfOne) {
  // Around the crossing only the front person is seen; the hidden one comes back on the
  // far side and must get its old id from the constant-velocity prediction.
  ov::IdentityTracker tracker;
  int id_a = -1, id_b = -1;
  for (int f = 0; f <= 30; ++f) {
    const double t = f / 30.0;
    const cv::Rect2f a = box_at(50 + 10.0f * f, 200), b = box_at(350 - 10.0f * f, 205);
    std::vector<ov::IdentityObservation> obs = {{a, -1}};
    const bool b_hidden = f >= 12 && f <= 18;
    if (!b_hidden) obs.push_back({b, -1});
    const auto ids = tracker.update(obs, t);
    if (f == 0) {
      id_a = ids[0];
      id_b = ids[1];
      continue;
    }
    EXPECT_EQ(ids[0], id_a) << "frame " << f;
    if (!b_hidden) EXPECT_EQ(ids[1], id_b) << "frame " << f;
    if (b_hidden) EXPECT_EQ(tracker.lost_frames(id_b), f - 11);
  }
  EXPECT_EQ(tracker.next_id(), 2);
}

TEST(IdentityTracker, HintWinsAmbiguityAndFarObservationIsNew) {
  ov::IdentityTracker tracker;
  const auto first = tracker.update({{box_at(100, 100), -1}, {box_at(130, 100), -1}}, 0.0);
  // Both move onto the midpoint-ish; hints say which ROI produced which pose.
  const auto second =
      tracker.update({{box_at(116, 100), first[0]}, {box_at(114, 100), first[1]}}, 1 / 30.0);
  EXPECT_EQ(second[0], first[0]);
  EXPECT_EQ(second[1], first[1]);
  // Someone appears far away: a new id.
  const auto third = tracker.update(
      {{box_at(116, 100), first[0]}, {box_at(114, 100), first[1]}, {box_at(600, 400), -1}}, 2 / 30.0);
  EXPECT_EQ(third[2], 2);
}

TEST(IdentityTracker, ClosesAfterMaxLostFrames) {
  ov::IdentityTrackerOptions o;
  o.max_lost_frames = 3;
  ov::IdentityTracker tracker(o);
  const int id = tracker.update({{box_at(100, 100), -1}}, 0.0)[0];
  for (int f = 1; f <= 3; ++f) {
    tracker.update({}, f / 30.0);
    EXPECT_EQ(tracker.lost_frames(id), f);
    ASSERT_TRUE(tracker.predict(id, f / 30.0).has_value());
  }
  tracker.update({}, 4 / 30.0);
  EXPECT_EQ(tracker.lost_frames(id), -1);
  EXPECT_FALSE(tracker.predict(id, 4 / 30.0).has_value());
  // The same place again is a new person now.
  EXPECT_EQ(tracker.update({{box_at(100, 100), -1}}, 5 / 30.0)[0], 1);
}

TEST(IdentityTracker, PredictionFollowsVelocity) {
  ov::IdentityTracker tracker;
  const int id = tracker.update({{box_at(100, 100), -1}}, 0.0)[0];
  tracker.update({{box_at(110, 100), -1}}, 0.1);  // 100 px/s
  const auto p = tracker.predict(id, 0.3);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x + p->width / 2, 130.0f, 1e-3);
}

TEST(LandmarkBox, UsesVisibleJoints) {
  std::vector<cv::Point3f> pts = {{0, 0, 0}, {10, 20, 0}, {5, 5, 0}, {100, 100, 0}};
  std::vector<float> vis = {0.9f, 0.9f, 0.9f, 0.1f};
  const cv::Rect2f b = ov::landmark_box(pts, vis, 0.5f);
  EXPECT_FLOAT_EQ(b.width, 10);
  EXPECT_FLOAT_EQ(b.height, 20);
  // Fewer than 3 visible: all points.
  vis = {0.9f, 0.1f, 0.1f, 0.1f};
  EXPECT_FLOAT_EQ(ov::landmark_box(pts, vis, 0.5f).width, 100);
}

TEST(PoseDistance, SamePersonVersusNeighbour) {
  std::vector<cv::Point3f> a(33), b(33), c(33);
  for (int j = 0; j < 33; ++j) {
    a[j] = {100.0f + j % 3 * 10, 50.0f + 3.0f * j, 0};
    b[j] = a[j] + cv::Point3f(2, 1, 0);   // the same person, re-estimated
    c[j] = a[j] + cv::Point3f(30, 0, 0);  // someone standing beside them
  }
  const cv::Rect2f box(100, 50, 20, 100);
  EXPECT_NEAR(ov::pose_distance(a, box, b, box), std::hypot(2.0f, 1.0f) / 100, 1e-6);
  EXPECT_NEAR(ov::pose_distance(a, box, c, box), 0.3f, 1e-6);
  EXPECT_TRUE(std::isinf(ov::pose_distance(a, cv::Rect2f(), b, cv::Rect2f())));
}

// ---- person proposals ----------------------------------------------------------------------

TEST(PersonProposals, BlobsMergeAndSortBySize) {
  cv::Mat mask = cv::Mat::zeros(200, 300, CV_8UC1);
  cv::rectangle(mask, cv::Rect(10, 10, 20, 40), cv::Scalar(255), cv::FILLED);   // torso
  cv::rectangle(mask, cv::Rect(25, 45, 20, 30), cv::Scalar(255), cv::FILLED);   // legs, touching
  cv::rectangle(mask, cv::Rect(200, 100, 30, 30), cv::Scalar(255), cv::FILLED); // someone else
  cv::rectangle(mask, cv::Rect(150, 180, 2, 2), cv::Scalar(255), cv::FILLED);   // noise
  const auto blobs = ov::mask_blobs(mask, 20);
  ASSERT_EQ(blobs.size(), 2u);
  EXPECT_EQ(blobs[0], cv::Rect(10, 10, 35, 65));  // the two parts as one person, largest first
  EXPECT_EQ(blobs[1], cv::Rect(200, 100, 30, 30));
}

TEST(PersonProposals, CropIsSquareEnlargedAndInsideTheFrame) {
  const cv::Size frame(640, 480);
  // A 30×60 person in the middle: side max(60·2.2, 128) = 132, centred on the box.
  const cv::Rect c = ov::proposal_crop({300, 200, 30, 60}, frame, 2.2f, 128);
  EXPECT_EQ(c.width, 132);
  EXPECT_EQ(c.height, 132);
  EXPECT_EQ(c.x, 315 - 66);
  EXPECT_EQ(c.y, 230 - 66);
  // Near the corner the crop is shifted in, keeping its size.
  const cv::Rect d = ov::proposal_crop({0, 0, 20, 20}, frame, 2.2f, 128);
  EXPECT_EQ(d, cv::Rect(0, 0, 128, 128));
  // A crop larger than the frame is clipped to it.
  const cv::Rect e = ov::proposal_crop({0, 0, 600, 400}, frame, 2.2f, 128);
  EXPECT_EQ(e, cv::Rect(0, 0, 640, 480));
}

TEST(PersonProposals, MovingSquareIsProposed) {
  ov::PersonProposer prop;
  std::vector<cv::Rect> crops;
  for (int i = 0; i < 12; ++i) {
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar(60, 60, 60));
    cv::rectangle(img, cv::Rect(40 + 6 * i, 100, 16, 40), cv::Scalar(220, 220, 220), cv::FILLED);
    crops = prop.propose(img, nullptr);
  }
  ASSERT_FALSE(crops.empty());
  const cv::Point centre(40 + 6 * 11 + 8, 120);
  EXPECT_TRUE(std::any_of(crops.begin(), crops.end(), [&](const cv::Rect& c) {
    return c.contains(centre) && c.width >= 128;
  }));
}
