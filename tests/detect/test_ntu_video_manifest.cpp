// NTU RGB+D video names → an eval-videos manifest (train/ntu_video_manifest.hpp), read back by
// the manifest reader (eval/video_manifest.hpp): labels, protocol splits and subsets as tags.
#include <gtest/gtest.h>

#include <filesystem>

#include "oad2d/core/error.hpp"
#include "oad2d/eval/video_manifest.hpp"
#include "oad2d/train/ntu_video_manifest.hpp"
#include "support/test_support.hpp"

namespace {

namespace ds = oad2d::datasets;
using oad2d::test::TempDir;
using oad2d::test::write_text;

std::string tag(const oad2d::eval::VideoClip& c, const std::string& name) {
  for (const auto& [k, v] : c.tags)
    if (k == name) return v;
  return "(none)";
}

TEST(NtuVideoManifest, LabelsAndSplitsComeFromTheNames) {
  TempDir dir;
  std::filesystem::create_directories(dir.file("sub"));
  write_text(dir.file("S001C001P001R001A043_rgb.avi"), "x");  // falling down, a cross-subject training performer
  write_text(dir.file("sub/S001C002P003R002A045_rgb.avi"), "x");  // chest pain, test performer, camera 2
  write_text(dir.file("S002C003P004R001A006_rgb.avi"), "x");  // pick up: ordinary
  write_text(dir.file("S001C001P001R001A050_rgb.avi"), "x");  // punch: not a class the detector knows
  write_text(dir.file("holiday.mp4"), "x");                   // not an NTU name
  write_text(dir.file("S020C001P050R001A043_rgb.avi"), "x");  // setup 20: NTU-120 only
  const auto m = oad2d::train::ntu_video_manifest(dir.path(), ds::NtuDataset::NTU60, ds::NtuProtocol::CrossSubject);
  EXPECT_EQ(m.rows, 3);
  EXPECT_EQ(m.skipped_actions, 1);
  EXPECT_EQ(m.skipped_names, 2);
  write_text(dir.file("m.tsv"), m.tsv);
  const auto read = oad2d::eval::read_video_manifest(dir.file("m.tsv"));
  ASSERT_TRUE(read.problems.empty()) << read.problems.front().message;
  ASSERT_EQ(read.clips.size(), 3u);
  const auto& fall = read.clips[0];
  EXPECT_EQ(fall.id, "S001C001P001R001A043");
  EXPECT_EQ(fall.label, "fall");
  EXPECT_EQ(fall.split, "train");
  EXPECT_EQ(tag(fall, "xview"), "test") << "camera 1 is cross-view test";
  EXPECT_EQ(tag(fall, "xset"), "") << "cross-setup is NTU-120's protocol";
  EXPECT_EQ(tag(fall, "subset"), "mc-half");
  EXPECT_EQ(tag(fall, "class"), "falling_down");
  const auto& pick = read.clips[1];
  EXPECT_EQ(pick.label, "normal");
  EXPECT_EQ(tag(pick, "subset"), "normal");
  EXPECT_EQ(tag(pick, "xview"), "train");
  const auto& chest = read.clips[2];
  EXPECT_EQ(chest.manifest_path, "sub/S001C002P003R002A045_rgb.avi");
  EXPECT_EQ(chest.label, "chest_pain");
  EXPECT_EQ(chest.split, "test");
  EXPECT_EQ(tag(chest, "camera"), "C002");
  // NTU-120 keeps the setup-20 clip and gives cross-setup splits (setup 20 even: train).
  const auto m120 = oad2d::train::ntu_video_manifest(dir.path(), ds::NtuDataset::NTU120, ds::NtuProtocol::CrossSetup);
  EXPECT_EQ(m120.rows, 4);
  EXPECT_NE(m120.tsv.find("S020C001P050R001A043\tS020C001P050R001A043_rgb.avi\tfall\ttrain"), std::string::npos)
      << m120.tsv;
}

TEST(NtuVideoManifest, AFolderWithoutNtuVideosIsAnInputError) {
  TempDir dir;
  write_text(dir.file("holiday.mp4"), "x");
  EXPECT_THROW(oad2d::train::ntu_video_manifest(dir.path(), ds::NtuDataset::NTU120, ds::NtuProtocol::CrossSubject),
               oad2d::InputError);
  EXPECT_THROW(oad2d::train::ntu_video_manifest(dir.file("none"), ds::NtuDataset::NTU120, ds::NtuProtocol::CrossSubject),
               oad2d::InputError);
  // A protocol the release does not define is a usage error, not a manifest without splits.
  EXPECT_THROW(oad2d::train::ntu_video_manifest(dir.path(), ds::NtuDataset::NTU120, ds::NtuProtocol::CrossView),
               oad2d::UsageError);
  EXPECT_THROW(oad2d::train::ntu_video_manifest(dir.path(), ds::NtuDataset::NTU60, ds::NtuProtocol::CrossSetup),
               oad2d::UsageError);
}

}  // namespace
