// landmarks.npz / landmarks.json of `oad2d pose`: round trip, empty runs, JSON layout.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "oad2d/core/error.hpp"
#include "oad2d/core/npy.hpp"
#include "oad2d/vision/pose_output.hpp"
#include "support/test_support.hpp"

namespace ov = oad2d::vision;

namespace {

ov::PoseRecord record(std::int64_t frame, int id, float base) {
  ov::PoseRecord r;
  r.frame_index = frame;
  r.time_s = frame / 25.0;
  r.person_id = id;
  r.observed = id % 2 == 0;
  r.score = 0.75f;
  for (int j = 0; j < 33; ++j) {
    r.image.emplace_back(base + j, 2 * base + j, -0.5f * j);
    r.world.emplace_back(0.01f * j, -0.02f * j, 0.001f * base);
    r.visibility.push_back(j / 33.0f);
    r.presence.push_back(1.0f - j / 66.0f);
    r.confidence.push_back(0.5f);
    r.inferred.push_back(j % 5 == 0);
  }
  return r;
}

}  // namespace

TEST(PoseOutput, NpzRoundTripAndJsonLayout) {
  oad2d::test::TempDir tmp;
  const std::vector<ov::PoseRecord> recs = {record(0, 0, 10), record(0, 1, 50), record(2, 0, 12)};
  ov::PoseRunInfo info;
  info.video = "clip.mp4";
  info.model = "full";
  info.flow = "dis-fast";
  info.width = 640;
  info.height = 480;
  info.fps = 25;
  info.frames = {{0, 0.0}, {1, 0.04}, {2, 0.08}};
  ov::write_pose_outputs(tmp.file("out"), recs, info);

  const auto back = ov::load_pose_records(tmp.file("out/landmarks.npz"));
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < recs.size(); ++i) {
    EXPECT_EQ(back[i].frame_index, recs[i].frame_index);
    EXPECT_EQ(back[i].person_id, recs[i].person_id);
    EXPECT_EQ(back[i].observed, recs[i].observed);
    EXPECT_DOUBLE_EQ(back[i].time_s, recs[i].time_s);
    for (int j = 0; j < 33; ++j) {
      EXPECT_EQ(back[i].image[j], recs[i].image[j]);
      EXPECT_EQ(back[i].world[j], recs[i].world[j]);
      EXPECT_EQ(back[i].visibility[j], recs[i].visibility[j]);
      EXPECT_EQ(back[i].inferred[j], recs[i].inferred[j]);
    }
  }
  const auto m = oad2d::npz::load(tmp.file("out/landmarks.npz"));
  EXPECT_EQ(oad2d::npz::get(m, "image", "x").shape(), (std::vector<std::int64_t>{3, 33, 3}));
  EXPECT_EQ(oad2d::npz::get(m, "inferred", "x").dtype(), oad2d::DType::Bool);
  EXPECT_EQ(oad2d::npz::get(m, "person_id", "x").dtype(), oad2d::DType::Int32);
  EXPECT_EQ(oad2d::npz::get(m, "frame_index", "x").dtype(), oad2d::DType::Int64);

  const auto j = nlohmann::json::parse(oad2d::test::read_text(tmp.file("out/landmarks.json")));
  EXPECT_EQ(j["format"], "oad2d-pose");
  EXPECT_EQ(j["person_found"], true);
  EXPECT_EQ(j["person_ids"], (std::vector<int>{0, 1}));
  ASSERT_EQ(j["frames_data"].size(), 3u);             // frame 1 listed although empty
  EXPECT_EQ(j["frames_data"][0]["people"].size(), 2u);
  EXPECT_EQ(j["frames_data"][1]["people"].size(), 0u);
  const auto& p = j["frames_data"][2]["people"][0];
  EXPECT_EQ(p["image"].size(), 33u);
  EXPECT_NEAR(p["image"][3][0].get<double>(), 15.0, 1e-9);
  EXPECT_EQ(p["inferred"][5], 1);
  EXPECT_EQ(j["joint_names"][0], "nose");
}

TEST(PoseOutput, EmptyRunIsValid) {
  oad2d::test::TempDir tmp;
  ov::PoseRunInfo info;
  info.frames = {{0, 0.0}};
  ov::write_pose_outputs(tmp.file("o"), {}, info);
  EXPECT_TRUE(ov::load_pose_records(tmp.file("o/landmarks.npz")).empty());
  const auto m = oad2d::npz::load(tmp.file("o/landmarks.npz"));
  EXPECT_EQ(oad2d::npz::get(m, "world", "x").shape(), (std::vector<std::int64_t>{0, 33, 3}));
  const auto j = nlohmann::json::parse(oad2d::test::read_text(tmp.file("o/landmarks.json")));
  EXPECT_EQ(j["person_found"], false);
  EXPECT_EQ(j["message"], "no person found");
}

TEST(PoseOutput, MalformedNpzIsAnInputError) {
  oad2d::test::TempDir tmp;
  oad2d::npz::save(tmp.file("bad.npz"), {{"frame_index", oad2d::Array(oad2d::DType::Int64, {2})}});
  EXPECT_THROW(ov::load_pose_records(tmp.file("bad.npz")), oad2d::InputError);
}
