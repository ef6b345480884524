// `oad2d pose` end to end through the real CLI: exit codes, empty-but-valid outputs when
// nobody is there, an image folder, and people on the real vtest.avi (numpy reads the npz).
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "oad2d/vision/model_paths.hpp"
#include "oad2d/vision/pose_output.hpp"
#include "oad2d/vision/video_io.hpp"
#include "pose_models_required.hpp"
#include "support/test_support.hpp"
#include "video_test_util.hpp"

namespace ot = oad2d::test;
namespace ov = oad2d::vision;
namespace fs = std::filesystem;

namespace {

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(ot::read_text(path)); }

// A short clip of a bouncing square: motion but no person.
std::string no_person_clip(const ot::TempDir& tmp) {
  const std::string path = tmp.file("square.avi");
  ov::VideoWriter w(path, 10.0);
  for (int i = 0; i < 12; ++i) w.write(ot::square_frame(i, {160, 120}));
  w.commit();
  return path;
}

}  // namespace

TEST(CliPose, MissingInputExits3NamingIt) {
  ot::TempDir tmp;
  const auto r = ot::run_cli({"pose", tmp.file("nope.mp4"), "--out", tmp.file("out")});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("nope.mp4"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp.file("out/landmarks.npz")));
}

TEST(CliPose, GarbageAndTruncatedFilesFailCleanly) {
  ot::TempDir tmp;
  ot::write_text(tmp.file("garbage.avi"), std::string(5000, 'x'));
  const auto g = ot::run_cli({"pose", tmp.file("garbage.avi"), "--out", tmp.file("g")});
  EXPECT_EQ(g.exit_code, 3) << g.err;
  EXPECT_NE(g.err.find("garbage.avi"), std::string::npos) << g.err;
  // A real clip cut to its header and a bit.
  const std::string clip = no_person_clip(tmp);
  std::string bytes = ot::read_text(clip);
  for (std::size_t keep : {std::size_t(300), bytes.size() / 2}) {
    const std::string cut = tmp.file("cut_" + std::to_string(keep) + ".avi");
    ot::write_text(cut, bytes.substr(0, keep));
    const auto r = ot::run_cli({"pose", cut, "--out", tmp.file("c" + std::to_string(keep))});
    // Either the stream ends early (a warning, valid outputs) or the file is refused (3);
    // never a crash.
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.exit_code << " " << r.err;
    if (r.exit_code == 3) EXPECT_NE(r.err.find("cut_"), std::string::npos) << r.err;
  }
}

TEST(CliPose, UsageErrorsExit2) {
  ot::TempDir tmp;
  EXPECT_EQ(ot::run_cli({"pose", tmp.file("x.mp4")}).exit_code, 2);  // --out missing
  const auto r = ot::run_cli({"pose", tmp.file("x.mp4"), "--out", tmp.file("o"), "--flow", "magic"});
  EXPECT_TRUE(r.exit_code == 2 || r.exit_code == 3) << r.err;
}

TEST(CliPose, NoPersonGivesValidEmptyOutputs) {
  OAD2D_REQUIRE_POSE_MODELS(0);
  ot::TempDir tmp;
  const std::string clip = no_person_clip(tmp);
  const std::string out = tmp.file("out");
  const auto r = ot::run_cli({"pose", clip, "--out", out, "--model", "lite", "--threads", "1", "--png-every", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("no person found"), std::string::npos) << r.err;
  const auto j = read_json(out + "/landmarks.json");
  EXPECT_EQ(j["person_found"], false);
  EXPECT_EQ(j["message"], "no person found");
  EXPECT_EQ(j["frames"], 12);
  EXPECT_EQ(j["frames_data"].size(), 12u);
  EXPECT_EQ(j["joint_names"].size(), 33u);
  EXPECT_TRUE(ov::load_pose_records(out + "/landmarks.npz").empty());
  EXPECT_TRUE(fs::exists(out + "/overlay.avi"));
  EXPECT_TRUE(fs::exists(out + "/overlay/frame_000000.png"));
  EXPECT_TRUE(fs::exists(out + "/overlay/frame_000010.png"));
}

TEST(CliPose, ImageFolderInNameOrder) {
  OAD2D_REQUIRE_POSE_MODELS(0);
  const char* messi = "/usr/share/doc/opencv-doc/examples/data/messi5.jpg";
  if (!fs::exists(messi)) GTEST_SKIP() << "messi5.jpg (opencv-doc) not installed";
  ot::TempDir tmp;
  const cv::Mat img = cv::imread(messi);
  fs::create_directories(tmp.file("frames"));
  for (int i = 0; i < 4; ++i) {
    cv::Mat shifted;
    cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 3 * i, 0, 1, 0);
    cv::warpAffine(img, shifted, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::imwrite(tmp.file("frames/img" + std::to_string(i * 5) + ".png"), shifted);  // 0,5,10,15
  }
  const std::string out = tmp.file("out");
  const auto r = ot::run_cli({"pose", tmp.file("frames"), "--out", out, "--model", "lite", "--threads", "1", "--no-video",
                              "--png-every", "0", "--fps", "10"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto recs = ov::load_pose_records(out + "/landmarks.npz");
  ASSERT_GE(recs.size(), 4u);
  EXPECT_EQ(recs.front().frame_index, 0);
  EXPECT_NEAR(recs.back().time_s, 0.3, 1e-6);  // 4 frames at 10 fps
  // One person, one id, moving right with the shift.
  for (const auto& rec : recs) EXPECT_EQ(rec.person_id, recs.front().person_id);
  EXPECT_GT(recs.back().image[0].x, recs.front().image[0].x);
  EXPECT_FALSE(fs::exists(out + "/overlay.avi"));
}

TEST(CliPose, VtestPeopleFoundAndNumpyReadsTheNpz) {
  OAD2D_REQUIRE_POSE_MODELS(0);
  ot::TempDir tmp;
  OAD2D_REQUIRE_VTEST(vtest, tmp.path());
  const std::string out = tmp.file("out");
  const auto r = ot::run_cli({"pose", vtest, "--out", out, "--model", "lite", "--threads", "1", "--max-frames", "25",
                              "--png-every", "24"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = read_json(out + "/landmarks.json");
  EXPECT_EQ(j["person_found"], true);
  EXPECT_GE(j["person_ids"].size(), 2u);
  EXPECT_EQ(j["frames_data"].size(), 25u);
  EXPECT_TRUE(fs::exists(out + "/overlay.avi"));
  EXPECT_TRUE(fs::exists(out + "/overlay/frame_000024.png"));
  OAD2D_REQUIRE_PYTHON("numpy");
  const auto py = ot::run_python(
      "import sys, numpy as np\n"
      "z = np.load(sys.argv[1])\n"
      "n = z['frame_index'].shape[0]\n"
      "assert n > 0\n"
      "assert z['image'].shape == (n, 33, 3) and z['image'].dtype == np.float32\n"
      "assert z['world'].shape == (n, 33, 3)\n"
      "assert z['visibility'].shape == (n, 33) and z['inferred'].shape == (n, 33)\n"
      "assert z['inferred'].dtype == np.bool_ and z['person_id'].dtype == np.int32\n"
      "assert np.all(np.diff(z['frame_index']) >= 0)\n"
      "assert np.isfinite(z['image']).all()\n"
      "print(n, len(np.unique(z['person_id'])))\n",
      {out + "/landmarks.npz"});
  EXPECT_EQ(py.exit_code, 0) << py.err;
}
