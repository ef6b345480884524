// `oad2d eval-videos` end to end through the real CLI: a manifest made here over a real clip
// (the first 5 s of Debian's vtest.avi), rows that cannot be used, a clip whose bytes differ
// from its sha256, resuming, a changed analyze option re-running the clip, and an analyze
// option analyze rejects. Skipped where vtest.avi is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "oad2d/eval/video_benchmark.hpp"
#include "support/test_support.hpp"
#include "vision/video_test_util.hpp"

namespace oad2d::test {
namespace {

namespace fs = std::filesystem;

// The first `frames` frames of vtest.avi (10 fps) as an MJPG AVI: a short real clip.
bool write_vtest_head(const std::string& vtest, const std::string& out, int frames) {
  cv::VideoCapture cap(vtest);
  cv::Mat f;
  if (!cap.read(f)) return false;
  cv::VideoWriter w(out, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, f.size());
  if (!w.isOpened()) return false;
  for (int i = 0; i < frames && !f.empty(); ++i, cap.read(f)) w.write(f);
  return true;
}

TEST(EvalVideosCli, JudgesAManifestSkipsBadRowsResumesAndReRunsWhenTheOptionsChange) {
  TempDir dir;
  const std::string vtest = vtest_video(dir.path());
  if (vtest.empty()) GTEST_SKIP() << "vtest.avi (Debian's opencv-doc) not present";
  ASSERT_TRUE(write_vtest_head(vtest, dir.file("hall.avi"), 50));
  const std::string sha = oad2d::eval::sha256_file(dir.file("hall.avi"));
  write_text(dir.file("m.tsv"),
             "id\tpath\tlabel\tevent_start_s\tevent_end_s\tsha256\tsplit\tcamera\n"
             "hall\thall.avi\tnormal\t\t\t" + sha + "\ttest\ttop\n"
             "gone\tgone.avi\tnormal\t\t\t\ttest\ttop\n"
             "late\thall.avi\tfall\t4\t2\t\ttest\ttop\n"
             "other\thall.avi\tnormal\t\t\t" + std::string(64, 'a') + "\ttest\ttop\n");
  const std::string out = dir.file("out");
  const auto first = run_cli({"eval-videos", "--manifest", dir.file("m.tsv"), "--out", out, "--jobs", "2"});
  ASSERT_EQ(first.exit_code, 0) << first.out << first.err;
  EXPECT_NE(first.out.find("2 clips (1 analysed, 0 resumed), 2 manifest rows left out"), std::string::npos) << first.out;
  const auto r = nlohmann::json::parse(read_text(out + "/results.json"));
  EXPECT_EQ(r["format"], "oad2d-eval-videos");
  ASSERT_EQ(r["clips"].size(), 2u);
  const auto& hall = r["clips"][0];
  EXPECT_EQ(hall["id"], "hall");
  EXPECT_EQ(hall["status"], "judged") << hall.dump();
  EXPECT_GT(hall["people_judged"].get<int>(), 0);
  EXPECT_EQ(r["clips"][1]["status"], "failed");
  EXPECT_NE(r["clips"][1]["reason"].get<std::string>().find("SHA-256"), std::string::npos);
  ASSERT_EQ(r["problems"].size(), 2u);
  EXPECT_EQ(r["problems"][0]["line"], 3);
  EXPECT_EQ(r["problems"][1]["line"], 4);
  EXPECT_EQ(r["groups"][0]["group"], "all");
  EXPECT_EQ(r["groups"][0]["ordinary"], 2);
  EXPECT_EQ(r["groups"][0]["failed"], 1);
  EXPECT_TRUE(fs::exists(out + "/clips/hall/result.json"));
  EXPECT_TRUE(fs::exists(out + "/clips/hall/analyze.log"));
  EXPECT_FALSE(fs::exists(out + "/clips/hall.partial"));
  EXPECT_FALSE(fs::exists(out + "/clips/hall/report.html")) << "reports only with --reports";
  EXPECT_NE(read_text(out + "/results.md").find("| split=test camera=top |"), std::string::npos);

  // A partial folder of a run that is gone (pid 999999999 never exists) is removed.
  fs::create_directories(out + "/clips/hall.partial.999999999");
  const auto again = run_cli({"eval-videos", "--manifest", dir.file("m.tsv"), "--out", out});
  EXPECT_FALSE(fs::exists(out + "/clips/hall.partial.999999999"));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("2 clips (0 analysed, 1 resumed)"), std::string::npos) << again.out;
  EXPECT_EQ(nlohmann::json::parse(read_text(out + "/results.json"))["clips"][0]["verdict"], hall["verdict"]);

  // --rescore takes what is there, whatever options made it, and analyses nothing.
  const auto rescored = run_cli({"eval-videos", "--manifest", dir.file("m.tsv"), "--out", out, "--rescore", "--",
                                 "--max-frames", "10"});
  ASSERT_EQ(rescored.exit_code, 0) << rescored.err;
  EXPECT_NE(rescored.out.find("2 clips (0 analysed, 1 resumed)"), std::string::npos) << rescored.out;

  const auto changed = run_cli({"eval-videos", "--manifest", dir.file("m.tsv"), "--out", out, "--split", "test", "--",
                                "--max-frames", "40"});
  ASSERT_EQ(changed.exit_code, 0) << changed.err;
  EXPECT_NE(changed.out.find("(1 analysed, 0 resumed)"), std::string::npos) << changed.out;
  const auto r2 = nlohmann::json::parse(read_text(out + "/clips/hall/result.json"));
  EXPECT_EQ(r2["video"]["frames"], 40);

  const auto none = run_cli({"eval-videos", "--manifest", dir.file("m.tsv"), "--out", out, "--split", "tune"});
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_NE(none.out.find("0 clips (0 analysed"), std::string::npos) << none.out;
  EXPECT_TRUE(fs::exists(out + "/results-tune.json")) << "a split's table has its own file";
  EXPECT_EQ(nlohmann::json::parse(read_text(out + "/results.json"))["clips"].size(), 2u) << "the full table is kept";

  // A damaged earlier result is analysed again, not trusted.
  write_text(out + "/clips/hall/result.json", "{ not json");
  const auto repaired = run_cli({"eval-videos", "--manifest", dir.file("m.tsv"), "--out", out, "--split", "test", "--",
                                 "--max-frames", "40"});
  ASSERT_EQ(repaired.exit_code, 0) << repaired.err;
  EXPECT_NE(repaired.out.find("(1 analysed, 0 resumed)"), std::string::npos) << repaired.out;
  for (const auto& e : fs::directory_iterator(out + "/clips"))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();

  const auto bad = run_cli({"eval-videos", "--manifest", dir.file("m.tsv"), "--out", dir.file("bad"), "--",
                            "--no-such-analyze-flag"});
  EXPECT_EQ(bad.exit_code, 2) << bad.out << bad.err;
  EXPECT_NE(bad.err.find("analyze rejected its options"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir.file("bad") + "/results.json"));

  // A manifest named without a folder: its clips are relative to the working directory.
  const auto bare = run_command({"/bin/sh", "-c", "cd '" + dir.path() + "' && exec '" + cli_path() +
                                                       "' eval-videos --manifest m.tsv --out bare --rescore"});
  EXPECT_EQ(bare.exit_code, 0) << bare.err;
  EXPECT_NE(bare.out.find("2 manifest rows left out"), std::string::npos) << bare.out;

  const auto missing = run_cli({"eval-videos", "--manifest", dir.file("none.tsv"), "--out", dir.file("x")});
  EXPECT_EQ(missing.exit_code, 3) << missing.err;
  write_text(dir.file("header.tsv"), "path\tlabel\ngone.avi\tnormal\n");
  const auto unusable = run_cli({"eval-videos", "--manifest", dir.file("header.tsv"), "--out", dir.file("y")});
  EXPECT_EQ(unusable.exit_code, 3) << unusable.err;
  EXPECT_NE(unusable.err.find("no usable row"), std::string::npos) << unusable.err;
}

TEST(EvalVideosCli, ASigtermStopsTheAnalysesToo) {
  TempDir dir;
  const std::string vtest = vtest_video(dir.path());
  if (vtest.empty()) GTEST_SKIP() << "vtest.avi (Debian's opencv-doc) not present";
  write_text(dir.file("m.tsv"), "path\tlabel\n" + vtest + "\tnormal\n");  // 80 s: analyze runs a while
  const std::string out = dir.file("out");
  const std::string script = "'" + cli_path() + "' eval-videos --manifest '" + dir.file("m.tsv") + "' --out '" + out +
                             "' & pid=$!; sleep 3; kill -TERM $pid; wait $pid; echo rc=$?; sleep 1; "
                             "pgrep -f -- '[a]nalyze.*" + out + "/clips' >/dev/null && echo left || echo none";
  const auto r = run_command({"/bin/sh", "-c", script});
  EXPECT_NE(r.out.find("rc=143"), std::string::npos) << r.out << r.err;  // ended by SIGTERM
  EXPECT_NE(r.out.find("none"), std::string::npos) << "an analyze child outlived eval-videos: " << r.out;
  EXPECT_FALSE(fs::exists(out + "/results.json"));
}

}  // namespace
}  // namespace oad2d::test
