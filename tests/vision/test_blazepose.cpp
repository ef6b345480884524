// BlazePose pure maths: SSD anchors, box decoding, weighted NMS, letterbox, ROIs, heatmap
// refinement, landmark projection. Expected values are worked out by hand from MediaPipe's
// definitions (quoted in the headers), not by re-running our code.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "oad2d/core/error.hpp"

#include "oad2d/vision/blazepose_detector.hpp"
#include "oad2d/vision/blazepose_landmarks.hpp"
#include "oad2d/vision/blazepose_roi.hpp"

namespace ov = oad2d::vision;

namespace {

constexpr float kPi = static_cast<float>(M_PI);

}  // namespace

// ---- anchors -----------------------------------------------------------------------------

TEST(SsdAnchors, PoseDetectionHas2254Anchors) {
  const auto a = ov::ssd_anchors();
  // strides 8, 16 → 28×28 and 14×14 cells with 2 anchors (aspect 1 + interpolated);
  // the three stride-32 layers share one 7×7 map with 3 × 2 anchors per cell.
  ASSERT_EQ(a.size(), 28u * 28 * 2 + 14 * 14 * 2 + 7 * 7 * 6);
  ASSERT_EQ(a.size(), 2254u);
  EXPECT_FLOAT_EQ(a.front().x_center, 0.5f / 28);
  EXPECT_FLOAT_EQ(a.front().y_center, 0.5f / 28);
  EXPECT_FLOAT_EQ(a[1].x_center, 0.5f / 28);  // second anchor of the first cell
  EXPECT_FLOAT_EQ(a[2].x_center, 1.5f / 28);
  EXPECT_FLOAT_EQ(a[1567].x_center, 27.5f / 28);
  EXPECT_FLOAT_EQ(a[1567].y_center, 27.5f / 28);
  EXPECT_FLOAT_EQ(a[1568].x_center, 0.5f / 14);  // first stride-16 anchor
  EXPECT_FLOAT_EQ(a[1960].x_center, 0.5f / 7);   // first stride-32 anchor
  EXPECT_FLOAT_EQ(a[1965].x_center, 0.5f / 7);   // 6 anchors share the cell
  EXPECT_FLOAT_EQ(a[1966].x_center, 1.5f / 7);
  EXPECT_FLOAT_EQ(a.back().x_center, 6.5f / 7);
  EXPECT_FLOAT_EQ(a.back().y_center, 6.5f / 7);
  for (const auto& x : a) {
    EXPECT_EQ(x.w, 1.0f);  // fixed_anchor_size
    EXPECT_EQ(x.h, 1.0f);
  }
}

TEST(SsdAnchors, RowMajorCellOrder) {
  const auto a = ov::ssd_anchors();
  // Cell (x=0, y=1) of the 28×28 map starts at anchor 2·28.
  EXPECT_FLOAT_EQ(a[56].x_center, 0.5f / 28);
  EXPECT_FLOAT_EQ(a[56].y_center, 1.5f / 28);
}

TEST(SsdAnchors, NotFixedSizeUsesScales) {
  ov::SsdAnchorOptions o;
  o.fixed_anchor_size = false;
  const auto a = ov::ssd_anchors(o);
  // Layer 0: scale = min_scale; the interpolated anchor sqrt(s0 · s1), s1 = min + (max−min)/4.
  const float s0 = 0.1484375f, s1 = s0 + (0.75f - s0) / 4;
  EXPECT_FLOAT_EQ(a[0].w, s0);
  EXPECT_FLOAT_EQ(a[0].h, s0);
  EXPECT_NEAR(a[1].w, std::sqrt(s0 * s1), 1e-6);
  // Last layer: its interpolated partner uses scale 1.
  EXPECT_NEAR(a.back().w, std::sqrt(0.75f * 1.0f), 1e-6);
}

TEST(SsdAnchors, RejectsMismatchedStrides) {
  ov::SsdAnchorOptions o;
  o.num_layers = 4;
  EXPECT_THROW(ov::ssd_anchors(o), oad2d::UsageError);
}

// ---- decoding ----------------------------------------------------------------------------

TEST(DecodeDetections, BoxAndKeypointsRelativeToAnchor) {
  const auto anchors = ov::ssd_anchors();
  std::vector<float> boxes(2254 * 12, 0.0f), scores(2254, -50.0f);
  // Anchor 1966 sits at (1.5/7, 0.5/7).
  const int i = 1966;
  const float raw[12] = {22.4f, -11.2f, 44.8f, 67.2f, 0, 0, 2.24f, 4.48f, -22.4f, 0, 0, 112};
  std::copy(raw, raw + 12, boxes.begin() + i * 12);
  scores[i] = 0.0f;  // sigmoid 0.5: exactly at the threshold, kept
  const auto d = ov::decode_detections(boxes.data(), scores.data(), anchors);
  ASSERT_EQ(d.size(), 1u);
  const float ax = 1.5f / 7, ay = 0.5f / 7;
  const float xc = ax + 0.1f, yc = ay - 0.05f, w = 0.2f, h = 0.3f;
  EXPECT_NEAR(d[0].xmin, xc - w / 2, 1e-6);
  EXPECT_NEAR(d[0].ymin, yc - h / 2, 1e-6);
  EXPECT_NEAR(d[0].width, w, 1e-6);
  EXPECT_NEAR(d[0].height, h, 1e-6);
  EXPECT_FLOAT_EQ(d[0].score, 0.5f);
  ASSERT_EQ(d[0].keypoints.size(), 4u);
  EXPECT_NEAR(d[0].keypoints[0].x, ax, 1e-6);
  EXPECT_NEAR(d[0].keypoints[1].x, ax + 0.01f, 1e-6);
  EXPECT_NEAR(d[0].keypoints[1].y, ay + 0.02f, 1e-6);
  EXPECT_NEAR(d[0].keypoints[2].x, ax - 0.1f, 1e-6);
  EXPECT_NEAR(d[0].keypoints[3].y, ay + 0.5f, 1e-6);
}

TEST(DecodeDetections, ScoreSigmoidClippingAndThreshold) {
  const auto anchors = ov::ssd_anchors();
  std::vector<float> boxes(2254 * 12, 0.0f), scores(2254, -50.0f);
  scores[0] = 1e6f;     // clipped to 100 → sigmoid 1
  scores[1] = -0.01f;   // 0.4975 < 0.5 → dropped
  scores[2] = 2.0f;     // 0.8808
  const auto d = ov::decode_detections(boxes.data(), scores.data(), anchors);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_FLOAT_EQ(d[0].score, 1.0f);
  EXPECT_NEAR(d[1].score, 1.0f / (1.0f + std::exp(-2.0f)), 1e-6);
  // A zero box decodes to a zero-size box at its anchor.
  EXPECT_NEAR(d[1].xmin, 1.5f / 28, 1e-6);
  EXPECT_EQ(d[1].width, 0.0f);
}

TEST(DecodeDetections, AnchorCountMustMatch) {
  std::vector<float> boxes(12), scores(1);
  EXPECT_THROW(ov::decode_detections(boxes.data(), scores.data(), {}, {}), oad2d::Error);
}

// ---- weighted NMS ------------------------------------------------------------------------

namespace {
ov::Detection det(float x, float y, float w, float h, float s, cv::Point2f kp = {0, 0}) {
  ov::Detection d;
  d.xmin = x;
  d.ymin = y;
  d.width = w;
  d.height = h;
  d.score = s;
  d.keypoints = {kp};
  return d;
}
}  // namespace

TEST(WeightedNms, MergesOverlapsByScore) {
  // A and B overlap (IoU 0.9/1.1 = 0.818); C is far away.
  const std::vector<ov::Detection> in = {det(0.1f, 0, 1, 1, 0.6f, {1, 1}), det(5, 5, 1, 1, 0.8f, {7, 7}),
                                         det(0, 0, 1, 1, 0.9f, {0, 0})};
  const auto out = ov::weighted_nms(in, 0.3f);
  ASSERT_EQ(out.size(), 2u);
  // Best first: A (0.9) with B folded in; weights 0.9 and 0.6 (total 1.5).
  EXPECT_FLOAT_EQ(out[0].score, 0.9f);
  EXPECT_NEAR(out[0].xmin, (0 * 0.9f + 0.1f * 0.6f) / 1.5f, 1e-6);  // 0.04
  EXPECT_NEAR(out[0].ymin, 0.0f, 1e-6);
  EXPECT_NEAR(out[0].width, (1 * 0.9f + 1.1f * 0.6f) / 1.5f - 0.04f, 1e-6);  // 1.0
  EXPECT_NEAR(out[0].height, 1.0f, 1e-6);
  EXPECT_NEAR(out[0].keypoints[0].x, 0.6f / 1.5f, 1e-6);  // 0.4
  // C untouched.
  EXPECT_FLOAT_EQ(out[1].score, 0.8f);
  EXPECT_FLOAT_EQ(out[1].xmin, 5.0f);
  EXPECT_FLOAT_EQ(out[1].keypoints[0].x, 7.0f);
}

TEST(WeightedNms, ThresholdIsStrict) {
  // IoU exactly 1/3 (boxes offset by half a width): 0.5 / 1.5. Above 0.3 → merged; with
  // threshold 0.34 → both kept.
  const std::vector<ov::Detection> in = {det(0, 0, 1, 1, 0.9f), det(0.5f, 0, 1, 1, 0.8f)};
  EXPECT_NEAR(ov::box_iou(in[0], in[1]), 1.0f / 3, 1e-6);
  EXPECT_EQ(ov::weighted_nms(in, 0.3f).size(), 1u);
  EXPECT_EQ(ov::weighted_nms(in, 0.34f).size(), 2u);
}

TEST(WeightedNms, MaxDetectionsAndEmpty) {
  EXPECT_TRUE(ov::weighted_nms({}, 0.3f).empty());
  const std::vector<ov::Detection> in = {det(0, 0, 1, 1, 0.5f), det(3, 0, 1, 1, 0.7f),
                                         det(6, 0, 1, 1, 0.6f)};
  const auto out = ov::weighted_nms(in, 0.3f, 2);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FLOAT_EQ(out[0].score, 0.7f);
  EXPECT_FLOAT_EQ(out[1].score, 0.6f);
}

TEST(WeightedNms, DegenerateBoxDoesNotLoop) {
  const std::vector<ov::Detection> in = {det(0, 0, 0, 0, 0.9f), det(0, 0, 1, 1, 0.8f)};
  EXPECT_EQ(ov::weighted_nms(in, 0.3f).size(), 2u);
}

// ---- letterbox ---------------------------------------------------------------------------

TEST(Letterbox, PaddingAndRemoval) {
  // 640×480 into 224×224: the image fills the width; 480/640 of the height → 1/8 pad each side.
  const auto p = ov::letterbox_padding(640, 480, 224, 224);
  EXPECT_FLOAT_EQ(p.left, 0.0f);
  EXPECT_FLOAT_EQ(p.top, 0.125f);
  EXPECT_FLOAT_EQ(p.bottom, 0.125f);
  const auto q = ov::letterbox_padding(480, 640, 224, 224);
  EXPECT_FLOAT_EQ(q.left, 0.125f);
  EXPECT_FLOAT_EQ(q.top, 0.0f);
  std::vector<ov::Detection> d = {det(0.25f, 0.125f, 0.5f, 0.375f, 1, {0.5f, 0.875f})};
  ov::remove_letterbox(d, p);
  EXPECT_NEAR(d[0].xmin, 0.25f, 1e-6);
  EXPECT_NEAR(d[0].ymin, 0.0f, 1e-6);
  EXPECT_NEAR(d[0].height, 0.5f, 1e-6);
  EXPECT_NEAR(d[0].keypoints[0].y, 1.0f, 1e-6);
}

// ---- ROI ---------------------------------------------------------------------------------

TEST(PoseRoi, UprightPersonHasNoRotation) {
  // 200×100 image; hip centre (100, 50) px, scale point 25 px above.
  ov::Detection d = det(0, 0, 0.1f, 0.1f, 1);
  d.keypoints = {{0.5f, 0.5f}, {0.5f, 0.25f}};
  const ov::Roi r = ov::roi_from_detection(d, 200, 100);
  EXPECT_NEAR(r.rotation, 0.0f, 1e-6);
  EXPECT_NEAR(r.x_center, 0.5f, 1e-6);
  EXPECT_NEAR(r.y_center, 0.5f, 1e-6);
  // side = 2 · 25 px · 1.25 = 62.5 px, normalised per axis.
  EXPECT_NEAR(r.width, 62.5f / 200, 1e-6);
  EXPECT_NEAR(r.height, 62.5f / 100, 1e-6);
  EXPECT_NEAR(ov::roi_object_scale_px(r, 200, 100), 62.5f, 1e-4);
}

TEST(PoseRoi, RotationTowardsTheScalePoint) {
  // Scale point to the right of the hips: the body lies along +x, the crop's "up" (−v) must
  // point along +x, i.e. rotation +90° (clockwise on screen).
  const ov::Roi r = ov::roi_from_alignment_landmarks({0.5f, 0.5f}, {0.75f, 0.5f}, 200, 100);
  EXPECT_NEAR(r.rotation, kPi / 2, 1e-6);
  EXPECT_NEAR(r.width * 200, 2 * 50 * 1.25f, 1e-3);
  const cv::Point2f top = ov::roi_to_image(r, {0.5f, 0.0f}, 200, 100);
  EXPECT_NEAR(top.x * 200, 100 + 62.5f, 1e-3);
  EXPECT_NEAR(top.y * 100, 50, 1e-3);
  // Scale point below → 180°, normalised into [−π, π).
  const ov::Roi down = ov::roi_from_alignment_landmarks({0.5f, 0.5f}, {0.5f, 0.9f}, 200, 100);
  EXPECT_NEAR(std::fabs(down.rotation), kPi, 1e-5);
  // Scale point to the left → −90°.
  const ov::Roi left = ov::roi_from_alignment_landmarks({0.5f, 0.5f}, {0.25f, 0.5f}, 200, 100);
  EXPECT_NEAR(left.rotation, -kPi / 2, 1e-6);
}

TEST(PoseRoi, NormalizeRadians) {
  EXPECT_NEAR(ov::normalize_radians(3 * kPi / 2), -kPi / 2, 1e-6);
  EXPECT_NEAR(ov::normalize_radians(-3 * kPi / 2), kPi / 2, 1e-6);
  EXPECT_NEAR(ov::normalize_radians(0.25f), 0.25f, 1e-7);
  EXPECT_NEAR(ov::normalize_radians(kPi), -kPi, 1e-6);  // [−π, π)
}

TEST(PoseRoi, SquareLongAndShift) {
  ov::Roi r;
  r.x_center = 0.5f;
  r.y_center = 0.5f;
  r.width = 0.1f;   // 20 px of 200
  r.height = 0.5f;  // 50 px of 100
  const ov::Roi s = ov::transform_roi(r, 200, 100, 1.5f, 1.5f, true);
  EXPECT_NEAR(s.width * 200, 75.0f, 1e-4);
  EXPECT_NEAR(s.height * 100, 75.0f, 1e-4);
  // Shift along the rotated axes: rotation 90°, shift_y = 0.5 of the height moves the centre
  // by −0.5·h along x (the rect's y axis is (−sin θ, cos θ) = (−1, 0)).
  r.rotation = kPi / 2;
  const ov::Roi t = ov::transform_roi(r, 200, 100, 1, 1, false, 0, 0.5f);
  EXPECT_NEAR(t.x_center * 200, 100 - 25, 1e-3);
  EXPECT_NEAR(t.y_center * 100, 50, 1e-3);
}

TEST(PoseRoi, RoundTripAndCorners) {
  const ov::Roi r = ov::roi_from_alignment_landmarks({0.4f, 0.6f}, {0.55f, 0.3f}, 640, 480);
  for (cv::Point2f uv : {cv::Point2f(0.1f, 0.2f), cv::Point2f(0.9f, 0.5f), cv::Point2f(0.5f, 0.5f)}) {
    const cv::Point2f back = ov::image_to_roi(r, ov::roi_to_image(r, uv, 640, 480), 640, 480);
    EXPECT_NEAR(back.x, uv.x, 1e-5);
    EXPECT_NEAR(back.y, uv.y, 1e-5);
  }
  const auto c = ov::roi_corners_px(r, 640, 480);
  const float side = r.width * 640;
  EXPECT_NEAR(std::hypot(c[1].x - c[0].x, c[1].y - c[0].y), side, 1e-2);
  EXPECT_NEAR(std::hypot(c[2].x - c[1].x, c[2].y - c[1].y), side, 1e-2);
  EXPECT_GT(ov::roi_box_iou(r, r, 640, 480), 0.999f);
}

// ---- landmarks ---------------------------------------------------------------------------

TEST(PoseLandmarks, DecodeDividesAndSigmoids) {
  std::vector<float> raw(39 * 5, 0.0f);
  raw[0] = 128;
  raw[1] = 64;
  raw[2] = -25.6f;
  raw[3] = 0;      // visibility 0.5
  raw[4] = 100;    // presence ~1
  const auto lm = ov::decode_landmarks(raw.data());
  ASSERT_EQ(lm.size(), 39u);
  EXPECT_FLOAT_EQ(lm[0].x, 0.5f);
  EXPECT_FLOAT_EQ(lm[0].y, 0.25f);
  EXPECT_FLOAT_EQ(lm[0].z, -0.1f);
  EXPECT_FLOAT_EQ(lm[0].visibility, 0.5f);
  EXPECT_NEAR(lm[0].presence, 1.0f, 1e-6);
}

namespace {
// HWC heatmap of logits, one channel per landmark, all `base`.
std::vector<float> heatmap(int h, int w, int c, float base) { return std::vector<float>(h * w * c, base); }
}  // namespace

TEST(HeatmapRefinement, WeightedMeanInsideKernel) {
  const int H = 64, W = 64, C = 2;
  auto hm = heatmap(H, W, C, -20.0f);  // σ ≈ 2e-9: no weight
  // Channel 0: a confident 3×3 block centred on (col 20, row 30).
  for (int r = 29; r <= 31; ++r)
    for (int c = 19; c <= 21; ++c) hm[(r * W + c) * C + 0] = 10.0f;
  std::vector<ov::Landmark> lms(2);
  lms[0].x = 22.5f / W;  // heatmap cell (22, 31): the 7×7 window covers the block
  lms[0].y = 31.2f / H;
  lms[1].x = 0.5f;       // channel 1 has no confident cell: unchanged
  lms[1].y = 0.5f;
  ov::refine_landmarks_from_heatmap(lms, hm.data(), H, W, C, 7, 0.5f);
  // MediaPipe's formula: Σ col·σ / Σ σ / W (no half-pixel offset).
  EXPECT_NEAR(lms[0].x, 20.0f / W, 1e-6);
  EXPECT_NEAR(lms[0].y, 30.0f / H, 1e-6);
  EXPECT_FLOAT_EQ(lms[1].x, 0.5f);
  EXPECT_FLOAT_EQ(lms[1].y, 0.5f);
}

TEST(HeatmapRefinement, AsymmetricWeightsAndClippedWindow) {
  const int H = 64, W = 64, C = 1;
  auto hm = heatmap(H, W, C, -30.0f);
  // Near the left border: cells (0, 10) with σ = 1 and (1, 10) with σ(0) = 0.5.
  hm[(10 * W + 0) * C] = 30.0f;
  hm[(10 * W + 1) * C] = 0.0f;
  std::vector<ov::Landmark> lms(1);
  lms[0].x = 1.5f / W;  // cell col 1; window cols 0..4 (clipped)
  lms[0].y = 10.5f / H;
  ov::refine_landmarks_from_heatmap(lms, hm.data(), H, W, C, 7, 0.5f);
  EXPECT_NEAR(lms[0].x, (0 * 1.0f + 1 * 0.5f) / 1.5f / W, 1e-6);
  EXPECT_NEAR(lms[0].y, 10.0f / H, 1e-6);
}

TEST(HeatmapRefinement, OutsideAndLowConfidenceUnchanged) {
  const int H = 8, W = 8, C = 2;
  auto hm = heatmap(H, W, C, 10.0f);
  std::vector<ov::Landmark> lms(2);
  lms[0].x = 1.2f;  // outside
  lms[0].y = 0.5f;
  lms[1].x = 0.5f;
  lms[1].y = -0.3f;  // outside
  ov::refine_landmarks_from_heatmap(lms, hm.data(), H, W, C, 7, 0.5f);
  EXPECT_FLOAT_EQ(lms[0].x, 1.2f);
  EXPECT_FLOAT_EQ(lms[1].y, -0.3f);
  auto low = heatmap(H, W, C, -1.0f);  // σ = 0.27 < 0.5
  std::vector<ov::Landmark> l2(2);
  l2[0].x = l2[0].y = l2[1].x = l2[1].y = 0.3f;
  ov::refine_landmarks_from_heatmap(l2, low.data(), H, W, C, 7, 0.5f);
  EXPECT_FLOAT_EQ(l2[0].x, 0.3f);
  EXPECT_THROW(ov::refine_landmarks_from_heatmap(l2, low.data(), H, W, 3, 7, 0.5f), oad2d::Error);
}

TEST(PoseLandmarks, ProjectionThroughRotatedRoi) {
  ov::Roi roi;
  roi.x_center = 0.5f;
  roi.y_center = 0.5f;
  roi.width = 0.5f;   // 100 px of 200
  roi.height = 1.0f;  // 100 px of 100
  roi.rotation = kPi / 2;
  std::vector<ov::Landmark> crop(2);
  crop[0].x = 0.5f;
  crop[0].y = 0.0f;  // top centre of the crop
  crop[0].z = 0.1f;
  crop[1].x = 1.0f;  // right centre
  crop[1].y = 0.5f;
  const auto img = ov::project_landmarks(crop, roi);
  // Rotated 90° clockwise: the crop's top lies to the right of the centre, its right below.
  EXPECT_NEAR(img[0].x * 200, 150, 1e-3);
  EXPECT_NEAR(img[0].y * 100, 50, 1e-3);
  EXPECT_NEAR(img[0].z, 0.1f * 0.5f, 1e-6);
  EXPECT_NEAR(img[1].x * 200, 100, 1e-3);
  EXPECT_NEAR(img[1].y * 100, 100, 1e-3);
}

TEST(PoseLandmarks, WorldRotationAndAssembly) {
  const float raw[6] = {1, 0, 0.5f, 0, 2, -1};
  const auto w = ov::project_world_landmarks(raw, 2, kPi / 2);
  EXPECT_NEAR(w[0].x, 0, 1e-6);
  EXPECT_NEAR(w[0].y, 1, 1e-6);
  EXPECT_FLOAT_EQ(w[0].z, 0.5f);
  EXPECT_NEAR(w[1].x, -2, 1e-6);
  EXPECT_NEAR(w[1].y, 0, 1e-6);

  // A full assembly with an axis-aligned ROI covering a 256×256 image exactly: crop pixels
  // are image pixels, and the pixel-centre convention shifts by half a pixel.
  std::vector<float> lm(39 * 5, 0.0f), world(39 * 3, 0.0f);
  lm[0] = 100.5f;
  lm[1] = 50.5f;
  lm[33 * 5] = 128;
  lm[33 * 5 + 1] = 128;
  lm[34 * 5] = 128;
  lm[34 * 5 + 1] = 64;
  world[0] = 0.25f;
  ov::Roi roi;
  roi.x_center = roi.y_center = 0.5f;
  roi.width = roi.height = 1.0f;
  const ov::PoseLandmarks p =
      ov::assemble_pose_landmarks(lm.data(), nullptr, 0, 0, world.data(), 0.9f, roi, 256, 256);
  ASSERT_EQ(p.image.size(), 33u);
  EXPECT_NEAR(p.image[0].x, 100.0f, 1e-4);
  EXPECT_NEAR(p.image[0].y, 50.0f, 1e-4);
  EXPECT_FLOAT_EQ(p.world[0].x, 0.25f);
  EXPECT_TRUE(p.present());
  const ov::Roi next = p.next_roi(256, 256);
  EXPECT_NEAR(next.rotation, 0, 1e-6);
  EXPECT_NEAR(next.width * 256, 2 * 64 * 1.25f, 1e-3);
}

TEST(PoseLandmarks, ComplexityNames) {
  EXPECT_EQ(ov::parse_pose_model_complexity("Lite"), ov::PoseModelComplexity::Lite);
  EXPECT_EQ(ov::parse_pose_model_complexity("2"), ov::PoseModelComplexity::Heavy);
  EXPECT_STREQ(ov::pose_model_complexity_name(ov::PoseModelComplexity::Full), "full");
  EXPECT_THROW(ov::parse_pose_model_complexity("medium"), oad2d::UsageError);
}
