// PoseStream: the frame-by-frame API of `oad2d pose` (what the analyze pipeline calls). It
// must give exactly what run_pose_video records (one code path), expose the flow and the
// ROIs per frame, reject frames that break the stream, and keep the caller's thread count.
#include <gtest/gtest.h>

#include <thread>

#include "oad2d/core/error.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/vision/model_paths.hpp"
#include "oad2d/vision/pose_stream.hpp"
#include "oad2d/vision/tflite_executor.hpp"
#include "oad2d/vision/video_io.hpp"
#include "pose_models_required.hpp"
#include "support/test_support.hpp"
#include "video_test_util.hpp"

namespace ov = oad2d::vision;

namespace {

ov::PoseVideoOptions lite_options(const std::string& input) {
  ov::PoseVideoOptions o;
  o.input = input;
  o.model = ov::PoseModelComplexity::Lite;
  o.threads = 1;  // the same kernels and rounding in both runs; a shared machine likes 1
  o.progress = false;
  o.overlay_video = false;
  o.png_every = 0;
  return o;
}

void expect_same(const ov::PoseRecord& a, const ov::PoseRecord& b) {
  EXPECT_EQ(a.frame_index, b.frame_index);
  EXPECT_EQ(a.person_id, b.person_id);
  EXPECT_EQ(a.observed, b.observed);
  EXPECT_EQ(a.score, b.score);
  ASSERT_EQ(a.image.size(), b.image.size());
  for (std::size_t j = 0; j < a.image.size(); ++j) {
    EXPECT_EQ(a.image[j], b.image[j]) << "joint " << j;
    EXPECT_EQ(a.world[j], b.world[j]) << "joint " << j;
  }
  EXPECT_EQ(a.confidence, b.confidence);
  EXPECT_EQ(a.inferred, b.inferred);
}

cv::Mat gray_frame(cv::Size size, int value) { return cv::Mat(size, CV_8UC3, cv::Scalar::all(value)); }

}  // namespace

TEST(PoseStream, GivesWhatRunPoseVideoRecordsFrameByFrame) {
  OAD2D_REQUIRE_POSE_MODELS(0);
  oad2d::test::TempDir tmp;
  OAD2D_REQUIRE_VTEST(vtest, tmp.path());
  constexpr int kFrames = 12;
  ov::PoseVideoOptions o = lite_options(vtest);
  o.max_frames = kFrames;
  std::vector<ov::PoseRecord> expected;
  o.records_out = &expected;
  const ov::PoseVideoSummary summary = ov::run_pose_video(o);
  ASSERT_EQ(summary.frames, kFrames);
  ASSERT_GT(expected.size(), 0u) << "nobody found in vtest.avi";

  ov::PoseStream stream(o);
  EXPECT_EQ(stream.threads(), 1);
  EXPECT_EQ(oad2d::nn::torch_threads(), 1) << "loading the models reset the requested count";
  ov::VideoReader reader(vtest);
  ov::Frame f;
  std::vector<ov::PoseRecord> got;
  std::int64_t last_index = -1;
  for (int i = 0; i < kFrames && reader.next(f); ++i) {
    const ov::PoseFrameResult r = stream.push(f);
    EXPECT_EQ(r.frame_index, f.index);
    EXPECT_GT(r.frame_index, last_index);
    last_index = r.frame_index;
    EXPECT_DOUBLE_EQ(r.time_s, f.timestamp);
    EXPECT_EQ(r.frame_size, f.size());
    if (i == 0) {
      EXPECT_TRUE(r.flow.empty()) << "no previous frame, no flow";
    } else {
      ASSERT_FALSE(r.flow.empty());
      EXPECT_EQ(r.flow.flow.size(), f.size());
      EXPECT_EQ(r.flow.flow.type(), CV_32FC2);
    }
    for (std::size_t k = 0; k < r.people.size(); ++k) {
      const ov::TrackedPerson& p = r.people[k];
      if (k > 0) EXPECT_LT(r.people[k - 1].id, p.id) << "ids ascending";
      ASSERT_EQ(p.pose.image.size(), 33u);
      ASSERT_EQ(p.pose.world.size(), 33u);
      ASSERT_EQ(p.confidence.size(), 33u);
      ASSERT_EQ(p.inferred.size(), 33u);
      EXPECT_GT(p.box.area(), 0.f);
      if (p.observed) {
        const ov::RotatedRoi roi = ov::roi_pixels(p, r.frame_size);
        EXPECT_GT(roi.size.width, 10.f);
        // The hips the landmark model found lie inside the ROI it looked at.
        const cv::Point2f hip = {(p.pose.image[23].x + p.pose.image[24].x) / 2,
                                 (p.pose.image[23].y + p.pose.image[24].y) / 2};
        EXPECT_LT(cv::norm(hip - roi.center), roi.size.width) << "person " << p.id;
      }
    }
    for (auto& rec : r.records()) got.push_back(std::move(rec));
  }
  EXPECT_EQ(stream.frames(), kFrames);
  EXPECT_EQ(stream.proposals_enabled(), summary.proposals);
  EXPECT_EQ(stream.tracker_stats().landmark_runs, summary.tracker.landmark_runs);
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE("record " + std::to_string(i));
    expect_same(got[i], expected[i]);
  }
}

TEST(PoseStream, FlowComputedAheadOnAnotherThreadGivesTheSamePeople) {
  // analyze computes each frame's flow on its decoding thread (FlowAhead), ahead of push():
  // the people and the flow must be exactly those of push(frame) computing it itself.
  OAD2D_REQUIRE_POSE_MODELS(0);
  oad2d::test::TempDir tmp;
  OAD2D_REQUIRE_VTEST(vtest, tmp.path());
  constexpr int kFrames = 8;
  const ov::PoseVideoOptions o = lite_options(vtest);
  std::vector<ov::Frame> frames;
  {
    ov::VideoReader reader(vtest);
    ov::Frame f;
    while (static_cast<int>(frames.size()) < kFrames && reader.next(f)) {
      frames.push_back(f);
      f = ov::Frame{};
    }
  }
  ASSERT_EQ(static_cast<int>(frames.size()), kFrames);
  std::vector<ov::FlowField> ahead(kFrames);
  std::vector<double> seconds(kFrames, -1);
  std::thread producer([&] {
    ov::FlowAhead flow_ahead(o);
    for (int i = 0; i < kFrames; ++i) ahead[i] = flow_ahead.next(frames[i], seconds[i]);
  });
  producer.join();
  EXPECT_TRUE(ahead[0].empty());
  ov::PoseStream self(o), given(o);
  for (int i = 0; i < kFrames; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const ov::PoseFrameResult a = self.push(frames[i]);
    const ov::PoseFrameResult b = given.push(frames[i], ahead[i], seconds[i]);
    ASSERT_EQ(a.flow.empty(), b.flow.empty());
    if (!a.flow.empty()) {
      EXPECT_EQ(cv::norm(a.flow.flow, b.flow.flow, cv::NORM_INF), 0.0);
      EXPECT_DOUBLE_EQ(b.flow_seconds, seconds[i]);
    }
    const auto ra = a.records(), rb = b.records();
    ASSERT_EQ(ra.size(), rb.size());
    for (std::size_t k = 0; k < ra.size(); ++k) expect_same(ra[k], rb[k]);
  }
  // A field of the wrong size is not trusted: the stream computes its own.
  ov::PoseStream fresh(o);
  fresh.push(frames[0]);
  ov::FlowField wrong;
  wrong.flow = cv::Mat(10, 10, CV_32FC2, cv::Scalar::all(0));
  const ov::PoseFrameResult c = fresh.push(frames[1], wrong, 0.0);
  EXPECT_EQ(c.flow.flow.size(), frames[1].size());
  EXPECT_EQ(cv::norm(c.flow.flow, ahead[1].flow, cv::NORM_INF), 0.0);
}

TEST(PoseStream, FramesThatBreakTheStreamAreInputErrors) {
  OAD2D_REQUIRE_POSE_MODELS(0);
  ov::PoseVideoOptions o = lite_options("");
  ov::PoseStream stream(o);
  EXPECT_THROW(stream.push(ov::Frame{}), oad2d::InputError);
  const ov::PoseFrameResult first = stream.push(ov::Frame{gray_frame({160, 120}, 90), 0, 0.0});
  EXPECT_TRUE(first.people.empty());
  EXPECT_TRUE(first.flow.empty());
  try {
    stream.push(ov::Frame{gray_frame({200, 120}, 90), 7, 0.5});
    FAIL() << "a frame of another size was accepted";
  } catch (const oad2d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(stream.push(ov::Frame{gray_frame({160, 120}, 90), 8, 0.0}), oad2d::InputError)
      << "time stamps must increase";
  cv::Mat grey(120, 160, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(stream.push(ov::Frame{grey, 9, 1.0}), oad2d::InputError);
  // The stream is still usable after rejected frames.
  const ov::PoseFrameResult next = stream.push(ov::Frame{gray_frame({160, 120}, 95), 10, 1.0});
  EXPECT_FALSE(next.flow.empty());
  EXPECT_EQ(stream.frames(), 2);
}

TEST(PoseStream, LoadingAModelKeepsTheCallersThreadCount) {
  OAD2D_REQUIRE_POSE_MODELS(0);
  oad2d::nn::configure_torch_threads(1);
  const ov::TfliteExecutor exec(ov::load_pose_landmark_model(0));
  EXPECT_EQ(oad2d::nn::torch_threads(), 1);
  oad2d::nn::configure_torch_threads(2);
  const ov::TfliteExecutor exec2(ov::load_pose_detector_model());
  EXPECT_EQ(oad2d::nn::torch_threads(), 2);
  oad2d::nn::configure_torch_threads(1);
}
