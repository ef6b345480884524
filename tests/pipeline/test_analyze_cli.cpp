// `oad2d analyze` end to end through the real CLI: a real clip (Debian's vtest.avi), a video
// with nobody in it, a video shorter than a window, people who leave and come back, and files
// that are not videos. Every result.json is checked against docs/result.schema.json with
// Python's jsonschema (skipped where it is not installed; the other checks still run).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "oad2d/core/runtime.hpp"
#include "oad2d/pipeline/analyze.hpp"
#include "support/test_support.hpp"
#include "vision/video_test_util.hpp"

namespace oad2d::test {
namespace {

namespace fs = std::filesystem;

nlohmann::json read_result(const std::string& dir) {
  return nlohmann::json::parse(read_text(dir + "/result.json"));
}

void expect_valid_against_schema(const std::string& result_path) {
  if (!python_has_module("jsonschema")) {
    std::cout << "[ schema ] python3-jsonschema not installed; schema check skipped\n";
    return;
  }
  const CommandResult r = run_python(
      "import json,sys,jsonschema\n"
      "schema=json.load(open(sys.argv[1])); doc=json.load(open(sys.argv[2]))\n"
      "jsonschema.validate(doc, schema); print('ok')\n",
      {source_dir() + "/docs/result.schema.json", result_path});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

// Frames [first, first+count) of a video into an image folder (frame_000000.png ...), with
// `blank` grey frames inserted after `blank_after` frames (people vanish, then come back).
int video_to_folder(const std::string& video, const std::string& dir, int first, int count, int blank_after = -1,
                    int blank = 0) {
  fs::create_directories(dir);
  cv::VideoCapture cap(video);
  cv::Mat f;
  int written = 0, index = 0;
  for (int i = 0; i < first + count && cap.read(f); ++i) {
    if (i < first) continue;
    if (written == blank_after)
      for (int b = 0; b < blank; ++b) {
        cv::Mat grey(f.size(), CV_8UC3, cv::Scalar(128, 128, 128));
        char name[64];
        std::snprintf(name, sizeof name, "/frame_%06d.png", index++);
        cv::imwrite(dir + name, grey);
      }
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%06d.png", index++);
    cv::imwrite(dir + name, f);
    ++written;
  }
  return index;
}

TEST(AnalyzeCli, RealClipPeopleFoundTrackedAndJudged) {
  TempDir tmp;
  OAD2D_REQUIRE_VTEST(vtest, tmp.path());
  const std::string out = tmp.file("out");
  const CommandResult r = run_cli({"analyze", vtest, "--out", out, "--max-frames", "80", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto result = read_result(out);
  expect_valid_against_schema(out + "/result.json");
  EXPECT_TRUE(result["person_found"].get<bool>());
  EXPECT_EQ(result["video"]["frames"], 80);
  // Without --threads or OAD2D_THREADS: every core, as workers that share a frame's people.
  if (!std::getenv("OAD2D_THREADS")) EXPECT_EQ(result["timing"]["threads"], oad2d::hardware_threads());
  int judged = 0;
  for (const auto& p : result["people"]) {
    if (p["status"] != "judged") continue;
    ++judged;
    EXPECT_TRUE(fs::exists(out + "/" + p["motion_file"].get<std::string>()));
    EXPECT_FALSE(p["windows"].empty());
  }
  EXPECT_GE(judged, 1) << result.dump(2);
  // People walking through a hall are judged normal. The describer still reads some of these
  // small, top-down walkers' lifted motion as gestures (a yawn, chest pain); the kinematic check
  // (detect/evidence.hpp) finds no hand at the face or chest and overrules the words.
  const std::string label = result["verdict"]["label"];
  std::cout << "[ vtest ] verdict " << result["verdict"].dump() << "\n";
  EXPECT_EQ(label, "normal") << result["verdict"].dump(2);
  for (const auto& p : result["people"])
    if (p["status"] == "judged") EXPECT_EQ(p["verdict"]["label"], "normal") << p.dump(2);
  ASSERT_TRUE(fs::exists(out + "/report.html"));
  const std::string html = read_text(out + "/report.html");
  EXPECT_NE(html.find(label == "normal" ? "Normal daily behaviour" : "Abnormal behaviour"), std::string::npos);
  // The verdict is printed for the user.
  EXPECT_NE(r.out.find(label), std::string::npos);
}

TEST(AnalyzeCli, VideoWithNobodyGivesAValidResult) {
  TempDir tmp;
  const std::string frames = tmp.file("empty");
  fs::create_directories(frames);
  cv::Mat img(240, 320, CV_8UC3);
  for (int i = 0; i < 30; ++i) {
    cv::randu(img, cv::Scalar::all(90), cv::Scalar::all(110));  // a still, empty, noisy room
    char name[64];
    std::snprintf(name, sizeof name, "/f_%03d.png", i);
    cv::imwrite(frames + name, img);
  }
  const std::string out = tmp.file("out");
  const CommandResult r = run_cli({"analyze", frames, "--out", out, "--fps", "10", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto result = read_result(out);
  expect_valid_against_schema(out + "/result.json");
  EXPECT_FALSE(result["person_found"].get<bool>());
  EXPECT_TRUE(result["people"].empty());
  EXPECT_EQ(result["verdict"]["label"], "unknown");
  EXPECT_NE(result["message"].get<std::string>().find("No person"), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/report.html"));
}

// `count` frames of vtest.avi from frame 100, analysed as a 10 fps image folder: the result
// (checked against the schema), or null when analyze failed (the test has failed then).
nlohmann::json analyze_vtest_frames(const TempDir& tmp, const std::string& vtest, int count) {
  const std::string frames = tmp.file("short");
  video_to_folder(vtest, frames, 100, count);
  const std::string out = tmp.file("out");
  const CommandResult r = run_cli({"analyze", frames, "--out", out, "--fps", "10", "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return nullptr;
  expect_valid_against_schema(out + "/result.json");
  return read_result(out);
}

TEST(AnalyzeCli, VideoShorterThanAWindowIsReportedNotJudged) {
  TempDir tmp;
  OAD2D_REQUIRE_VTEST(vtest, tmp.path());
  const auto result = analyze_vtest_frames(tmp, vtest, 6);
  ASSERT_FALSE(result.is_null());
  EXPECT_EQ(result["verdict"]["label"], "unknown");
  for (const auto& p : result["people"]) EXPECT_EQ(p["status"], "not_judged");
  EXPECT_FALSE(result["message"].get<std::string>().empty());
}

TEST(AnalyzeCli, AWholeShortClipIsJudged) {
  // 19 frames at 10 fps: a 1.8-s clip, shorter than the 2-s NTU RGB+D actions (issue #20).
  // The people who are in view all along are judged on what the clip has (≥ 1.6 s, the
  // tokenizer's window: TrackGate::min_person_s).
  TempDir tmp;
  OAD2D_REQUIRE_VTEST(vtest, tmp.path());
  const auto result = analyze_vtest_frames(tmp, vtest, 19);
  ASSERT_FALSE(result.is_null());
  int judged = 0;
  for (const auto& p : result["people"])
    if (p["status"] == "judged") {
      ++judged;
      EXPECT_GE(p["last_s"].get<double>() - p["first_s"].get<double>(), 1.6);
      EXPECT_LT(p["last_s"].get<double>() - p["first_s"].get<double>(), 2.0) << "judged below the old 2-s limit";
    }
  EXPECT_GE(judged, 1) << result.dump(2);
  EXPECT_NE(result["verdict"]["label"], "unknown");
}

TEST(AnalyzeCli, PeopleWhoLeaveAndComeBackAreNewTracks) {
  TempDir tmp;
  OAD2D_REQUIRE_VTEST(vtest, tmp.path());
  const std::string frames = tmp.file("gap");
  // 30 frames, 35 grey frames (3.5 s at 10 fps: longer than --close-after), 30 frames again.
  video_to_folder(vtest, frames, 0, 60, 30, 35);
  const std::string out = tmp.file("out");
  const CommandResult r = run_cli({"analyze", frames, "--out", out, "--fps", "10", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto result = read_result(out);
  expect_valid_against_schema(out + "/result.json");
  bool before = false, after = false;
  for (const auto& p : result["people"]) {
    const double a = p["first_s"], b = p["last_s"];
    // No track spans the empty stretch (3.0 s – 6.5 s); carried poses may outlast it by ~1 s.
    EXPECT_FALSE(a < 2.9 && b > 6.6) << p.dump();
    before |= a < 3.0;
    after |= a >= 6.4;
  }
  EXPECT_TRUE(before);
  EXPECT_TRUE(after);
}

TEST(AnalyzeCli, NotAVideoExitsThreeAndWritesNothing) {
  TempDir tmp;
  const std::string bogus = tmp.file("clip.mp4");
  write_text(bogus, "this is not a video\n");
  const std::string out = tmp.file("out");
  const CommandResult r = run_cli({"analyze", bogus, "--out", out});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("clip.mp4"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out + "/result.json"));
  const CommandResult missing = run_cli({"analyze", tmp.file("nope.avi"), "--out", out});
  EXPECT_EQ(missing.exit_code, 3);
  EXPECT_FALSE(fs::exists(out + "/result.json"));
}

TEST(AnalyzeCli, BadFlagsAreUsageErrors) {
  TempDir tmp;
  EXPECT_EQ(run_cli({"analyze", tmp.file("x.avi")}).exit_code, 2);  // no --out
  EXPECT_EQ(run_cli({"analyze", tmp.file("x.avi"), "--out", tmp.file("o"), "--model", "huge"}).exit_code, 2);
}

}  // namespace
}  // namespace oad2d::test
