// BlazePose with the real models (npm @mediapipe/pose, installed by scripts/setup.sh) on real
// pictures from Debian's opencv-doc: a single person (messi5.jpg) and the surveillance clip
// vtest.avi (several small people). Skipped when the models or the data are absent.
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "oad2d/core/error.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/vision/blazepose_detector.hpp"
#include "oad2d/vision/blazepose_landmarks.hpp"
#include "oad2d/vision/model_paths.hpp"
#include "oad2d/vision/optical_flow.hpp"
#include "oad2d/vision/pose_tracker.hpp"
#include "oad2d/vision/video_io.hpp"
#include "pose_models_required.hpp"
#include "support/test_support.hpp"
#include "video_test_util.hpp"

namespace ov = oad2d::vision;

namespace {

const char* kMessi = "/usr/share/doc/opencv-doc/examples/data/messi5.jpg";

cv::Mat messi() { return std::filesystem::exists(kMessi) ? cv::imread(kMessi) : cv::Mat(); }

// The landmark ROI of the first detection in img; nullopt when nobody is detected.
std::optional<ov::Roi> first_person_roi(const cv::Mat& img) {
  const auto d = ov::PoseDetector().detect(img);
  if (d.empty()) return std::nullopt;
  return ov::roi_from_detection(d[0], img.cols, img.rows);
}

}  // namespace

TEST(BlazePoseModels, DetectorFindsThePlayer) {
  OAD2D_REQUIRE_POSE_MODELS(0, 1);
  const cv::Mat img = messi();
  if (img.empty()) GTEST_SKIP() << "messi5.jpg (opencv-doc) not installed";
  ov::PoseDetector det;
  const auto d = det.detect(img);
  ASSERT_GE(d.size(), 1u);
  EXPECT_GE(d[0].score, 0.5f);
  ASSERT_EQ(d[0].keypoints.size(), 4u);
  // The player stands in the right half of the picture; hips below the shoulders.
  const cv::Point2f hip = d[0].keypoints[0], shoulder = d[0].keypoints[2];
  EXPECT_GT(hip.x, 0.4f);
  EXPECT_LT(hip.x, 1.0f);
  EXPECT_GT(hip.y, shoulder.y);
  // The face box lies above the shoulders.
  EXPECT_LT(d[0].ymin + d[0].height / 2, shoulder.y);
}

TEST(BlazePoseModels, LandmarksOnTheDetectedRoi) {
  OAD2D_REQUIRE_POSE_MODELS(0, 1);
  const cv::Mat img = messi();
  if (img.empty()) GTEST_SKIP() << "messi5.jpg (opencv-doc) not installed";
  const auto found = first_person_roi(img);
  ASSERT_TRUE(found.has_value());
  const ov::Roi roi = *found;
  for (auto c : {ov::PoseModelComplexity::Lite, ov::PoseModelComplexity::Full}) {
    ov::PoseLandmarkModelOptions o;
    o.complexity = c;
    ov::PoseLandmarkModel model(o);
    const ov::PoseLandmarks p = model.run(img, roi);
    EXPECT_TRUE(p.present()) << ov::pose_model_complexity_name(c) << " score " << p.score;
    ASSERT_EQ(p.image.size(), 33u);
    ASSERT_EQ(p.world.size(), 33u);
    const cv::Rect2f box = ov::roi_bounding_box_px(roi, img.cols, img.rows);
    int inside = 0;
    for (const auto& q : p.image) inside += box.contains({q.x, q.y});
    EXPECT_GE(inside, 30);
    // Anatomy: nose above the hips, shoulders above the knees (the player is upright).
    EXPECT_LT(p.image[0].y, p.image[23].y);
    EXPECT_LT(p.image[11].y, p.image[25].y);
    // World landmarks in metres around the hips: hip centre near the origin, limb bones of
    // an adult's length whatever the pose.
    const cv::Point3f hc = 0.5f * (p.world[23] + p.world[24]);
    EXPECT_LT(cv::norm(hc), 0.05);
    for (const auto& [a, b] : std::vector<std::pair<int, int>>{{23, 25}, {24, 26}, {25, 27}, {26, 28}, {11, 13}, {12, 14}}) {
      const double len = cv::norm(p.world[a] - p.world[b]);
      EXPECT_GT(len, 0.2) << a << "-" << b;
      EXPECT_LT(len, 0.6) << a << "-" << b;
    }
    for (float v : p.visibility) {
      EXPECT_GE(v, 0.0f);
      EXPECT_LE(v, 1.0f);
    }
    // Tracking: the ROI from the landmarks overlaps the detector's.
    EXPECT_GT(ov::roi_box_iou(p.next_roi(img.cols, img.rows), roi, img.cols, img.rows), 0.4f);
  }
}

TEST(BlazePoseModels, WrongModelKindIsAnInputError) {
  OAD2D_REQUIRE_POSE_MODELS(0, 1);
  ov::PoseDetectorOptions o;
  o.model_path = ov::pose_landmark_model_path(0);
  try {
    ov::PoseDetector det(o);
    FAIL() << "a landmark model accepted as detector";
  } catch (const oad2d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a BlazePose detector"), std::string::npos) << e.what();
  }
  ov::PoseLandmarkModelOptions l;
  l.model_path = ov::pose_detector_model_path();
  EXPECT_THROW(ov::PoseLandmarkModel{l}, oad2d::InputError);
}

TEST(BlazePoseModels, TrackerFindsSeveralPeopleInVtest) {
  OAD2D_REQUIRE_POSE_MODELS(0, 1);
  oad2d::test::TempDir tmp;
  OAD2D_REQUIRE_VTEST(path, tmp.path());
  ov::PoseDetector det;
  ov::PoseLandmarkModelOptions lo;
  lo.complexity = ov::PoseModelComplexity::Lite;
  ov::PoseLandmarkModel lm(lo);
  // One network thread: on a shared machine two threads wait on each other at every op.
  oad2d::nn::configure_torch_threads(1);
  ov::PoseTrackerOptions to;
  to.use_proposals = true;  // the people are 50–100 px tall
  ov::PoseTracker tracker(det, lm, to);
  ov::FlowEstimator flow;
  ov::VideoReader reader(path);
  ov::Frame f, prev;
  std::set<int> ids;
  std::size_t most = 0;
  for (int i = 0; i < 40 && reader.next(f); ++i) {
    ov::FlowField fl;
    if (!prev.empty()) fl = flow.backward(f.image, prev.image);
    const auto people = tracker.process(f, fl.empty() ? nullptr : &fl);
    for (const auto& p : people) {
      ids.insert(p.id);
      ASSERT_EQ(p.pose.image.size(), 33u);
      ASSERT_EQ(p.inferred.size(), 33u);
      ASSERT_EQ(p.confidence.size(), 33u);
    }
    most = std::max(most, people.size());
    prev = f;
  }
  EXPECT_GE(most, 2u);
  EXPECT_GE(ids.size(), 2u);
  EXPECT_GT(tracker.stats().landmark_runs, 40);
}

// The batched, shared paths give exactly what one run at a time gives (same kernels per item,
// one intra-op thread in every worker).
TEST(BlazePoseModels, BatchedLandmarksEqualSingleRunsBitForBit) {
  OAD2D_REQUIRE_POSE_MODELS(0, 1);
  const cv::Mat img = messi();
  if (img.empty()) GTEST_SKIP() << "messi5.jpg (opencv-doc) not installed";
  const auto found = first_person_roi(img);
  ASSERT_TRUE(found.has_value());
  const ov::Roi base = *found;
  std::vector<ov::Roi> rois;
  for (int k = 0; k < 7; ++k) {  // 7 crops: two workers, batches of 4 and 3
    ov::Roi r = base;
    r.x_center += 0.01f * float(k);
    r.rotation += 0.05f * float(k);
    rois.push_back(r);
  }
  ov::PoseLandmarkModelOptions o;
  o.workers = 2;
  const ov::PoseLandmarkModel shared(o);
  const ov::PoseLandmarkModel single;
  const auto batch = shared.run_batch(img, rois);
  ASSERT_EQ(batch.size(), rois.size());
  for (std::size_t k = 0; k < rois.size(); ++k) {
    const ov::PoseLandmarks one = single.run(img, rois[k]);
    EXPECT_EQ(batch[k].score, one.score) << k;
    ASSERT_EQ(batch[k].image.size(), one.image.size());
    for (std::size_t j = 0; j < one.image.size(); ++j) {
      EXPECT_EQ(batch[k].image[j], one.image[j]) << "crop " << k << " joint " << j;
      EXPECT_EQ(batch[k].world[j], one.world[j]) << "crop " << k << " joint " << j;
      EXPECT_EQ(batch[k].visibility[j], one.visibility[j]) << "crop " << k << " joint " << j;
    }
  }
  EXPECT_TRUE(shared.run_batch(img, {}).empty());
}

TEST(BlazePoseModels, DetectionsWithRegionsEqualTheLooksOneByOne) {
  OAD2D_REQUIRE_POSE_MODELS(0, 1);
  const cv::Mat img = messi();
  if (img.empty()) GTEST_SKIP() << "messi5.jpg (opencv-doc) not installed";
  ov::PoseDetectorOptions o;
  o.workers = 2;
  const ov::PoseDetector shared(o);
  const ov::PoseDetector single;
  const std::vector<cv::Rect> regions{{100, 0, 300, 288}, {0, 50, 200, 200}, {250, 20, 290, 260}};
  std::vector<ov::Detection> expected = single.detect(img);
  for (const auto& r : regions) {
    const auto more = single.detect_in_region(img, r);
    expected.insert(expected.end(), more.begin(), more.end());
  }
  const auto got = shared.detect_with_regions(img, regions);
  ASSERT_EQ(got.size(), expected.size());
  ASSERT_FALSE(got.empty());
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].score, expected[k].score) << k;
    EXPECT_EQ(got[k].xmin, expected[k].xmin) << k;
    EXPECT_EQ(got[k].ymin, expected[k].ymin) << k;
    EXPECT_EQ(got[k].width, expected[k].width) << k;
  }
}
