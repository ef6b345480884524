// The back end of `analyze` on landmarks as the front end would deliver them: synthetic
// motions seen by a virtual camera, turned into BlazePose landmarks (synthetic_landmarks.hpp),
// then every stage after the landmarks — lifting, trajectory CVAE with image cues, features,
// tokens, descriptions, verdict — with the shipped default models.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "oad2d/core/npy.hpp"
#include "oad2d/pipeline/analyze.hpp"
#include "oad2d/synth/generator.hpp"
#include "pipeline/synthetic_landmarks.hpp"
#include "support/test_support.hpp"

namespace oad2d::pipeline {
namespace {

namespace fs = std::filesystem;

std::string model_dir(const std::string& name) { return test::source_dir() + "/models/" + name; }

struct Models {
  detect::Detector detector;
  trajectory::TrajectoryModel trajectory;
};

// The shipped models are part of the repository: a missing one is a failure, not a skip.
const Models& models() {
  static const Models m = [] {
    detect::DetectorOptions o;
    o.text_model_dir = model_dir("detector-text");
    o.visual_model_dir = model_dir("detector-visual");
    o.m2t_dir = model_dir("m2t");
    o.vqvae_dir = model_dir("vqvae");
    return Models{detect::Detector::load(o), trajectory::TrajectoryModel::load(model_dir("trajectory"))};
  }();
  return m;
}

BackEnd backend() {
  BackEnd b;
  b.detector = &models().detector;
  b.trajectory = &models().trajectory;
  return b;
}

// The person as PersonBuffer would hold it after the video: one observation per 20 fps frame,
// starting at video time `offset_s`.
PersonBuffer buffer_from(const Motion& joints, double offset_s, int id = 0) {
  test::SyntheticCamera cam;
  const auto people = test::synthetic_tracked_person(joints, cam, id);
  PersonBuffer buffer(id, ThumbnailOptions{});
  for (std::size_t t = 0; t < people.size(); ++t)
    buffer.push(people[t], vision::Frame{}, vision::FlowField{}, static_cast<std::int64_t>(t),
                offset_s + t / joints.fps);
  return buffer;
}

const synth::SegmentLabel& segment_of(const synth::SynthClip& clip, synth::ActionId a) {
  for (const auto& s : clip.segments)
    if (s.action == a) return s;
  throw std::runtime_error("segment not in clip");
}

TEST(AnalyzePerson, SyntheticFallIsAbnormalWithItsTimeSpan) {
  const double offset = 3.0;  // the person appears 3 s into the video
  int flagged = 0, total = 0;
  for (std::uint64_t index : {1, 2, 3}) {
    const synth::SynthClip clip =
        synth::generate_chain(11, index, {synth::ActionId::Walk, synth::ActionId::FallingDown}, 1);
    const auto& fall = segment_of(clip, synth::ActionId::FallingDown);
    const PersonMotionResult r = analyze_person(buffer_from(clip.joints, offset), {640, 480}, backend());
    ++total;
    ASSERT_TRUE(r.judged) << r.json.dump(2);
    const auto& v = r.json["verdict"];
    std::cout << "[ fall " << index << " ] fall " << fall.start + offset << "–" << fall.end + offset << " s → "
              << v.dump() << "\n";
    if (!r.abnormal) continue;
    ++flagged;
    // The reported span overlaps the fall (in video time).
    EXPECT_LT(v["start_s"].get<double>(), fall.end + offset);
    EXPECT_GT(v["end_s"].get<double>(), fall.start + offset);
    EXPECT_FALSE(v["explanation"].get<std::string>().empty());
  }
  EXPECT_EQ(flagged, total);
}

// Everyday actions through the lifted path: the describer misreads some of them (a pick-up as
// a cough, a drink as a yawn). The kinematic check overrules the cough (no hand at the face);
// a drink does bring the hand to the mouth, so a yawn read there stands: measured 7 of 8
// normal (docs/analyze.md), and the test guards that level.
TEST(AnalyzePerson, SyntheticEverydayMotionIsNormal) {
  int normal = 0, total = 0;
  for (auto action : {synth::ActionId::Walk, synth::ActionId::SitDown, synth::ActionId::PickUp,
                      synth::ActionId::StandUp, synth::ActionId::Drink, synth::ActionId::TurnAround,
                      synth::ActionId::CheckWatch, synth::ActionId::LookAround}) {
    const synth::SynthClip clip = synth::generate_chain(12, static_cast<std::uint64_t>(action), {action}, 0);
    const PersonMotionResult r = analyze_person(buffer_from(clip.joints, 0.5), {640, 480}, backend());
    ASSERT_TRUE(r.judged) << r.json.dump(2);
    std::cout << "[ normal ] " << static_cast<int>(action) << " → " << r.json["verdict"].dump() << "\n";
    ++total;
    normal += r.abnormal ? 0 : 1;
  }
  EXPECT_GE(normal, total - 1);
}

TEST(AnalyzePerson, TooShortTrackIsReportedNotJudged) {
  const synth::SynthClip clip = synth::generate_chain(13, 0, {synth::ActionId::Walk}, 0);
  Motion shortened = clip.joints;
  shortened.positions.resize(10 * 22 * 3);  // 0.5 s
  const PersonMotionResult r = analyze_person(buffer_from(shortened, 0), {640, 480}, backend());
  EXPECT_FALSE(r.judged);
  EXPECT_EQ(r.json["status"], "not_judged");
  EXPECT_EQ(r.json["verdict"]["label"], "unknown");
  EXPECT_NE(r.json["message"].get<std::string>().find("shorter"), std::string::npos);
}

TEST(AnalyzePerson, OverallVerdictPicksTheMostAbnormalPerson) {
  PersonMotionResult a, b, c;
  a.judged = true, a.abnormal = false, a.p_abnormal = 0.2;
  a.json = {{"id", 0}, {"verdict", {{"label", "normal"}, {"condition", nullptr}, {"confidence", 0.8},
                                    {"explanation", "walks"}}}};
  b.judged = true, b.abnormal = true, b.p_abnormal = 0.9;
  b.json = {{"id", 1}, {"verdict", {{"label", "abnormal"}, {"condition", "falling_down"}, {"confidence", 0.9},
                                    {"start_s", 4.0}, {"end_s", 8.0}, {"explanation", "falls"}}}};
  c.judged = false;
  c.json = {{"id", 2}};
  const auto v = overall_verdict({a, b, c}, "nobody");
  EXPECT_EQ(v["label"], "abnormal");
  EXPECT_EQ(v["person_id"], 1);
  EXPECT_EQ(v["condition"], "falling_down");
  EXPECT_DOUBLE_EQ(v["start_s"].get<double>(), 4.0);
  const auto n = overall_verdict({a, c}, "nobody");
  EXPECT_EQ(n["label"], "normal");
  EXPECT_EQ(n["person_id"], 0);
  const auto u = overall_verdict({c}, "nobody was followed long enough");
  EXPECT_EQ(u["label"], "unknown");
  EXPECT_TRUE(u["person_id"].is_null());
  EXPECT_EQ(u["explanation"], "nobody was followed long enough");
}

TEST(AnalyzePerson, MotionFileHoldsJointsFeaturesAndTokens) {
  const synth::SynthClip clip = synth::generate_chain(14, 0, {synth::ActionId::Walk}, 0);
  const PersonMotionResult r = analyze_person(buffer_from(clip.joints, 1.0), {640, 480}, backend());
  ASSERT_TRUE(r.judged);
  test::TempDir dir;
  write_person_motion(dir.file("motion_0.npz"), r);
  const auto m = npz::load(dir.file("motion_0.npz"));
  const Array& joints = npz::get(m, "joints", "motion_0.npz");
  const Array& time = npz::get(m, "time_s", "motion_0.npz");
  const Array& features = npz::get(m, "features", "motion_0.npz");
  ASSERT_EQ(joints.ndim(), 3);
  EXPECT_EQ(joints.dim(1), 22);
  EXPECT_EQ(time.dim(0), joints.dim(0));
  EXPECT_NEAR(time.to_vector<double>()[0], 1.0, 0.06);
  EXPECT_EQ(features.dim(1), 263);
  EXPECT_GT(npz::get(m, "tokens", "motion_0.npz").dim(0), 0);
  const Array& jc = npz::get(m, "joint_confidence", "motion_0.npz");
  ASSERT_EQ(jc.ndim(), 2);
  EXPECT_EQ(jc.dim(0), joints.dim(0));
  EXPECT_EQ(jc.dim(1), 22);
  for (float c : jc.to_vector<float>()) {
    EXPECT_GE(c, 0.0f);
    EXPECT_LE(c, 1.0f);
  }
}

}  // namespace
}  // namespace oad2d::pipeline
