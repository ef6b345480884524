// The pure parts of `watch`: event rules, judging windows, lying, camera configs, the media
// ring, and a live source that cannot be reached.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "oad2d/core/error.hpp"
#include "oad2d/pipeline/camera_source.hpp"
#include "oad2d/pipeline/event_media.hpp"
#include "oad2d/pipeline/stream_judge.hpp"
#include "oad2d/pipeline/watch.hpp"
#include "oad2d/pipeline/watch_events.hpp"
#include "support/test_support.hpp"

namespace oad2d::pipeline {
namespace {

using test::TempDir;

Judgement judgement(int person, double t, bool abnormal, bool lying = false) {
  Judgement j;
  j.person = person;
  j.time_s = t;
  j.abnormal = abnormal;
  j.lying = lying;
  j.condition = abnormal ? "falling_down" : "";
  j.event_start_s = t - 2;
  j.event_end_s = t - 1;
  return j;
}

// Rules other than the confirmation, with one abnormal judgement enough to open.
EventParams one_shot() {
  EventParams p;
  p.close_normal_s = 10.0;
  p.confirmations = 1;
  return p;
}

TEST(WatchEvents, AnEventIsRaisedOnceAndClosesAfterBeingNormalForAWhile) {
  WatchEvents ev(one_shot());
  EXPECT_TRUE(ev.judged(judgement(0, 1, false)).empty());
  auto a = ev.judged(judgement(0, 2, true));
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, EventAction::Kind::Open);
  EXPECT_EQ(a[0].event_no, 1);
  EXPECT_EQ(ev.open_events(), 1);
  ASSERT_TRUE(ev.open_since(0));
  EXPECT_DOUBLE_EQ(*ev.open_since(0), 0.0);
  EXPECT_TRUE(ev.judged(judgement(0, 3, true)).empty());  // raised once
  EXPECT_TRUE(ev.judged(judgement(0, 8, false)).empty());
  EXPECT_TRUE(ev.judged(judgement(0, 12.9, false)).empty());  // 9.9 s after the last abnormal
  a = ev.judged(judgement(0, 13, false));
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, EventAction::Kind::Close);
  EXPECT_EQ(a[0].reason, "normal again");
  EXPECT_EQ(ev.open_events(), 0);
  a = ev.judged(judgement(0, 20, true));  // a new event, a new number
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].event_no, 2);
}

TEST(WatchEvents, TheDefaultWantsTwoInARow) {
  WatchEvents ev;
  EXPECT_TRUE(ev.judged(judgement(0, 1, true)).empty());
  EXPECT_EQ(ev.judged(judgement(0, 2, true)).size(), 1u);
}

TEST(WatchEvents, WordsAloneNeedConfirmationsAFallSeenInTheMotionDoesNot) {
  EventParams p;
  p.confirmations = 3;
  WatchEvents ev(p);
  EXPECT_TRUE(ev.judged(judgement(0, 1, true)).empty());
  EXPECT_TRUE(ev.judged(judgement(0, 2, true)).empty());
  EXPECT_TRUE(ev.judged(judgement(0, 3, false)).empty());  // the streak is broken
  EXPECT_TRUE(ev.judged(judgement(0, 4, true)).empty());
  EXPECT_TRUE(ev.judged(judgement(0, 5, true)).empty());
  EXPECT_EQ(ev.judged(judgement(0, 6, true)).size(), 1u);  // the third in a row
  Judgement fall = judgement(1, 6, true);
  fall.seen_in_motion = true;
  EXPECT_EQ(ev.judged(fall).size(), 1u);  // at once
  // A final verdict counts as one more in the streak...
  ev.judged(judgement(2, 7, false));
  EXPECT_TRUE(ev.person_closed(2, judgement(2, 8, true)).empty());
  ev.judged(judgement(3, 7, true));
  ev.judged(judgement(3, 8, true));
  EXPECT_EQ(ev.person_closed(3, judgement(3, 9, true)).size(), 2u);  // opened and closed
  // ...and a track never judged in view has nothing to confirm it with: its verdict raises.
  EXPECT_EQ(ev.person_closed(4, judgement(4, 2, true)).size(), 2u);
  EXPECT_TRUE(ev.person_closed(5, judgement(5, 2, false)).empty());
}

TEST(WatchEvents, APersonLyingStillStaysInTheOpenEvent) {
  WatchEvents ev(one_shot());
  ev.judged(judgement(0, 5, true));
  for (double t = 6; t < 100; t += 1) EXPECT_TRUE(ev.judged(judgement(0, t, false, /*lying=*/true)).empty()) << t;
  EXPECT_EQ(ev.open_events(), 1);
  EXPECT_TRUE(ev.judged(judgement(0, 105, false)).empty());  // got up: 10 s of normal needed
  EXPECT_EQ(ev.judged(judgement(0, 109, false)).size(), 1u);
}

TEST(WatchEvents, PeopleAreIndependentAndTrackEndsClose) {
  WatchEvents ev(one_shot());
  ev.judged(judgement(0, 5, true));
  ev.judged(judgement(1, 5, true));
  EXPECT_EQ(ev.open_events(), 2);
  auto a = ev.person_closed(0, judgement(0, 6, true));
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].reason, "person lost");
  // A fall seen only in the final verdict: opened and closed at once, never lost.
  a = ev.person_closed(2, judgement(2, 9, true), "stream ended");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].kind, EventAction::Kind::Open);
  EXPECT_EQ(a[1].kind, EventAction::Kind::Close);
  EXPECT_EQ(a[1].reason, "stream ended");
  EXPECT_TRUE(ev.person_closed(3, std::nullopt).empty());
  EXPECT_TRUE(ev.person_closed(4, judgement(4, 9, false)).empty());
  a = ev.close_all("shutdown");
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].person, 1);
  EXPECT_EQ(a[0].reason, "shutdown");
}

TEST(StreamJudge, WindowStartsReachBackToTheOpenEventWithinTheCap) {
  StreamJudgeParams p;
  p.window_s = 6;
  p.max_window_s = 30;
  EXPECT_DOUBLE_EQ(judge_window_start(100, std::nullopt, p), 94);
  EXPECT_DOUBLE_EQ(judge_window_start(100, 90.0, p), 89);
  EXPECT_DOUBLE_EQ(judge_window_start(100, 50.0, p), 70);
  EXPECT_DOUBLE_EQ(judge_window_start(100, 98.0, p), 94);
}

TEST(StreamJudge, TrackSinceKeepsTheFramesFromT0) {
  vision::PersonTrack t;
  t.id = 3;
  for (int i = 0; i < 10; ++i) t.frames.push_back({i, i * 0.5, {}});
  const auto s = track_since(t, 2.0);
  EXPECT_EQ(s.id, 3);
  ASSERT_EQ(s.frames.size(), 6u);
  EXPECT_DOUBLE_EQ(s.first_s(), 2.0);
  EXPECT_EQ(track_since(t, -5).frames.size(), 10u);
  EXPECT_TRUE(track_since(t, 99).frames.empty());
}

// A body whose torso leans `deg` from the vertical, for `rows` rows.
PersonResult leaning_person(double deg, int rows) {
  PersonResult r;
  r.media.fps = 20;
  const double a = deg * M_PI / 180;
  for (int t = 0; t < rows; ++t)
    for (int j = 0; j < 22; ++j) {
      const double up = j == 12 ? 0.5 : 0.0;  // the neck 0.5 m from the pelvis along the torso
      r.media.joints.push_back(static_cast<float>(up * std::sin(a)));
      r.media.joints.push_back(static_cast<float>(0.9 + up * std::cos(a)));
      r.media.joints.push_back(0.f);
    }
  return r;
}

TEST(StreamJudge, LyingIsATorsoFarFromUpright) {
  EXPECT_FALSE(person_is_lying(leaning_person(5, 40)));   // standing
  EXPECT_FALSE(person_is_lying(leaning_person(35, 40)));  // leaning forward on a chair
  EXPECT_TRUE(person_is_lying(leaning_person(85, 40)));   // on the floor
  EXPECT_FALSE(person_is_lying(PersonResult{}));          // nothing judged
}

TEST(StreamJudge, AJudgementCarriesTheVerdictAndItsSpan) {
  PersonResult r = leaning_person(80, 30);
  r.id = 4;
  EXPECT_FALSE(judgement_of(r, 3.0));  // not judged
  r.verdict.judged = true;
  r.verdict.verdict.label = "abnormal";
  r.verdict.verdict.condition = "falling_down";
  r.verdict.start_s = 1;
  r.verdict.end_s = 4;
  r.verdict.event = detect::FallMoment{2.0, 2.6, 0.5};
  const auto j = judgement_of(r, 5.0);
  ASSERT_TRUE(j);
  EXPECT_TRUE(j->abnormal);
  EXPECT_TRUE(j->lying);
  EXPECT_EQ(j->person, 4);
  EXPECT_DOUBLE_EQ(j->event_start_s, 2.0);
  EXPECT_DOUBLE_EQ(j->event_end_s, 2.6);
  EXPECT_DOUBLE_EQ(j->time_s, 5.0);
}

TEST(WatchConfig, JsonAndYamlGiveTheSameCameras) {
  TempDir tmp;
  test::write_text(tmp.file("c.json"),
                   R"({"cameras": [{"name": "door", "source": "rtsp://x/1"}, {"source": "a.mp4", "realtime": true}]})");
  test::write_text(tmp.file("c.yaml"), "cameras:\n  - name: door\n    source: rtsp://x/1\n  - source: a.mp4\n    realtime: true\n");
  for (const std::string f : {"c.json", "c.yaml"}) {
    const auto cams = read_camera_config(tmp.file(f));
    ASSERT_EQ(cams.size(), 2u) << f;
    EXPECT_EQ(cams[0].name, "door");
    EXPECT_EQ(cams[0].source, "rtsp://x/1");
    EXPECT_FALSE(cams[0].realtime);
    EXPECT_EQ(cams[1].name, "cam1");
    EXPECT_TRUE(cams[1].realtime);
  }
}

TEST(WatchConfig, BadConfigsNameTheFileAndTheEntry) {
  TempDir tmp;
  auto expect_error = [&](const std::string& name, const std::string& text, const std::string& says) {
    test::write_text(tmp.file(name), text);
    try {
      read_camera_config(tmp.file(name));
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  expect_error("a.json", "{\"cameras\": [", "not valid JSON");
  expect_error("b.yaml", "cameras: [a: b: c", "not valid YAML");
  expect_error("c.json", "{\"cameras\": [{\"name\": \"x\"}]}", "cameras[0]");
  expect_error("d.json", R"({"cameras": [{"name": "x", "source": "a"}, {"name": "x", "source": "b"}]})", "used twice");
  expect_error("e.json", R"({"cameras": [{"source": "a", "realtime": "maybe"}]})", "realtime");
  expect_error("f.json", "[]", "expected");
  EXPECT_THROW(read_camera_config(tmp.file("missing.json")), InputError);
}

vision::TrackedPerson one_person() {
  vision::TrackedPerson p;
  p.id = 0;
  p.pose.image.assign(vision::kPoseLandmarkCount, cv::Point3f(50, 50, 0));
  p.pose.world.assign(vision::kPoseLandmarkCount, cv::Point3f(0, 0, 0));
  p.pose.visibility.assign(vision::kPoseLandmarkCount, 1.f);
  p.pose.presence.assign(vision::kPoseLandmarkCount, 1.f);
  p.confidence.assign(vision::kPoseLandmarkCount, 1.f);
  p.inferred.assign(vision::kPoseLandmarkCount, 0);
  return p;
}

TEST(EventMedia, KeepsRecentFramesAndCutsClips) {
  TempDir tmp;
  MediaParams p;
  p.keep_s = 2.0;
  EventMedia media(p, Privacy::Full);
  EXPECT_EQ(media.snapshot(0), "");
  for (int i = 0; i < 50; ++i) {
    vision::Frame f{cv::Mat(120, 160, CV_8UC3, cv::Scalar(0, 0, i * 5)), i, i * 0.1};
    media.push(f, {});
  }
  EXPECT_NEAR(media.newest_s(), 4.9, 1e-9);
  // Frames older than keep_s are gone: the nearest kept frame to t = 0 is from t = 2.9.
  const std::string oldest = media.snapshot(0);
  cv::Mat first = cv::imdecode(std::vector<uchar>(oldest.begin(), oldest.end()), cv::IMREAD_COLOR);
  ASSERT_FALSE(first.empty());
  EXPECT_NEAR(first.at<cv::Vec3b>(60, 80)[2], 29 * 5, 6);
  const int n = media.write_clip(tmp.file("clip.avi"), 3.5, 4.45);
  EXPECT_EQ(n, 10);
  cv::VideoCapture clip(tmp.file("clip.avi"));
  ASSERT_TRUE(clip.isOpened());
  EXPECT_EQ(static_cast<int>(clip.get(cv::CAP_PROP_FRAME_COUNT)), 10);
  EXPECT_EQ(media.write_clip(tmp.file("none.avi"), 100, 200), 0);
}

TEST(EventMedia, SkeletonPrivacyKeepsNoCameraPixel) {
  EventMedia media({}, Privacy::Skeleton);
  vision::Frame f{cv::Mat(120, 160, CV_8UC3, cv::Scalar(255, 255, 255)), 0, 0.0};
  media.push(f, {one_person()});
  const std::string jpeg = media.newest();
  cv::Mat img = cv::imdecode(std::vector<uchar>(jpeg.begin(), jpeg.end()), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_LT(cv::mean(img)[0], 40);           // black, not the white frame
  EXPECT_LT(img.at<cv::Vec3b>(5, 150)[0], 20);
  EXPECT_THROW(parse_privacy("blurred"), UsageError);
}

TEST(CameraSource, AnUnreachableStreamIsReportedRetriedAndStoppable) {
  ReconnectParams r;
  r.min_s = 0.05;
  r.max_s = 0.2;
  r.open_timeout_s = 1;
  std::vector<std::string> states;
  std::mutex m;
  CameraSource src({"gone", "rtsp://127.0.0.1:9/none", false}, {}, r, [&](const std::string& s, const std::string&) {
    std::lock_guard<std::mutex> lock(m);
    states.push_back(s);
  });
  EXPECT_TRUE(src.live());
  std::thread reader([&] {
    SourceFrame f;
    EXPECT_FALSE(src.next(f));
  });
  for (int i = 0; i < 400 && src.reconnects() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  EXPECT_GE(src.reconnects(), 2);
  EXPECT_EQ(src.state(), "reconnecting");
  EXPECT_NE(src.last_error().find("rtsp://127.0.0.1:9/none"), std::string::npos);
  src.stop();
  reader.join();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.front(), "reconnecting");
}

TEST(CameraSource, AFileEndsAndAMissingOneSaysWhy) {
  TempDir tmp;
  {
    cv::VideoWriter w(tmp.file("a.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, {64, 48});
    for (int i = 0; i < 5; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(i, i, i)));
  }
  CameraSource src({"f", tmp.file("a.avi"), false}, {}, {});
  EXPECT_FALSE(src.live());
  SourceFrame f;
  int n = 0;
  while (src.next(f)) ++n;
  EXPECT_EQ(n, 5);
  EXPECT_EQ(src.state(), "ended");
  test::write_text(tmp.file("b.avi"), "not a video");
  CameraSource bad({"b", tmp.file("b.avi"), false}, {}, {});
  EXPECT_FALSE(bad.next(f));
  EXPECT_NE(bad.last_error().find("b.avi"), std::string::npos);
}

}  // namespace
}  // namespace oad2d::pipeline
