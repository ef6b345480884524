// The back end of `analyze` on landmarks as the front end would deliver them: synthetic
// motions seen by a virtual camera, turned into BlazePose landmarks (synthetic_landmarks.hpp),
// then every stage after the landmarks — lifting, trajectory CVAE with image cues, features,
// tokens, descriptions, verdict — with the shipped default models.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "oad2d/core/npy.hpp"
#include "oad2d/pipeline/analyze.hpp"
#include "oad2d/pipeline/result_json.hpp"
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

// The back end as analyze sets it up, with a 1 s minimum person: the synthetic clips here are
// single actions of 2–4 s.
BackEndParams params() {
  BackEndParams p;
  p.placement.model = &models().trajectory;
  p.gate.min_person_s = 1.0;
  return p;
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

PersonResult analyze(const PersonBuffer& buffer) {
  return analyze_person(buffer.track(), buffer.thumbnails(), {640, 480}, models().detector, params());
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
    const PersonResult r = analyze(buffer_from(clip.joints, offset));
    ++total;
    const auto json = person_json(r);
    ASSERT_TRUE(r.judged()) << json.dump(2);
    const auto& v = json["verdict"];
    std::cout << "[ fall " << index << " ] fall " << fall.start + offset << "–" << fall.end + offset << " s → "
              << v.dump() << "\n";
    if (r.verdict.verdict.label != "abnormal") continue;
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
    const PersonResult r = analyze(buffer_from(clip.joints, 0.5));
    const auto json = person_json(r);
    ASSERT_TRUE(r.judged()) << json.dump(2);
    std::cout << "[ normal ] " << static_cast<int>(action) << " → " << json["verdict"].dump() << "\n";
    ++total;
    normal += r.verdict.verdict.label == "abnormal" ? 0 : 1;
  }
  EXPECT_GE(normal, total - 1);
}

TEST(AnalyzePerson, TooShortTrackIsReportedNotJudged) {
  const synth::SynthClip clip = synth::generate_chain(13, 0, {synth::ActionId::Walk}, 0);
  Motion shortened = clip.joints;
  shortened.positions.resize(10 * 22 * 3);  // 0.5 s
  const PersonResult r = analyze(buffer_from(shortened, 0));
  EXPECT_FALSE(r.judged());
  const auto json = person_json(r);
  EXPECT_EQ(json["status"], "not_judged");
  EXPECT_EQ(json["verdict"]["label"], "unknown");
  EXPECT_TRUE(json["verdict"]["confidence"].is_null());
  EXPECT_NE(json["message"].get<std::string>().find("shorter"), std::string::npos);
}

TEST(AnalyzePerson, ATrackWhoseImageIsNoViewOfABodyIsNotJudged) {
  // A real person's image landmarks are a camera view of the world landmarks the model gives;
  // on a bag or a desk they are not (a furniture track of NTU RGB+D: inconsistency 0.15–0.18).
  const synth::SynthClip clip = synth::generate_chain(13, 0, {synth::ActionId::Walk}, 0);
  const PersonBuffer person = buffer_from(clip.joints, 0);
  const TrackGate gate = params().gate;
  std::optional<TrackQuality> q;
  EXPECT_FALSE(gate_track(person.track(), {640, 480}, gate, &q).has_value());
  ASSERT_TRUE(q.has_value());
  EXPECT_LT(q->pose_inconsistency, 0.05) << "a perspective view of the body is nearly an affine one";
  // The same track with its image landmarks scrambled among the joints (a crumpled "body").
  vision::PersonTrack crumpled = person.track();
  for (auto& f : crumpled.frames) {
    auto& image = f.person.pose.image;
    for (std::size_t k = 0; k + 7 < image.size(); k += 3) std::swap(image[k], image[(k * 7 + 5) % image.size()]);
  }
  const auto why = gate_track(crumpled, {640, 480}, gate, &q);
  ASSERT_TRUE(why.has_value());
  EXPECT_GT(q->pose_inconsistency, gate.max_pose_inconsistency);
  EXPECT_NE(why->find("does not look like a person"), std::string::npos) << *why;
  TrackGate lax = gate;
  lax.max_pose_inconsistency = 10;
  EXPECT_FALSE(gate_track(crumpled, {640, 480}, lax, &q).has_value());
  // Seen as a body in its first 30 % only (a person who falls and then lies the way a high
  // camera renders badly, UP-Fall camera 2): still a person. The track is judged at its best.
  vision::PersonTrack partly = person.track();
  for (std::size_t k = partly.frames.size() * 3 / 10; k < partly.frames.size(); ++k)
    partly.frames[k] = crumpled.frames[k];
  EXPECT_FALSE(gate_track(partly, {640, 480}, gate, &q).has_value()) << q->pose_inconsistency;
}

detect::PersonVerdict judged_person(int id, const std::string& label, const std::string& condition, double p) {
  detect::PersonVerdict v;
  v.person_id = id;
  v.judged = true;
  v.verdict.label = label;
  v.verdict.condition = condition;
  v.verdict.p_abnormal = p;
  v.verdict.confidence = label == "abnormal" ? p : 1 - p;
  v.verdict.explanation = label == "abnormal" ? "falls" : "walks";
  if (label == "abnormal") v.start_s = 4.0, v.end_s = 8.0;
  return v;
}

TEST(AnalyzePerson, SceneVerdictPicksTheMostAbnormalPerson) {
  const auto a = judged_person(0, "normal", "", 0.2), b = judged_person(1, "abnormal", "falling_down", 0.9);
  const auto c = detect::person_not_judged(2, "too short");
  const auto v = detect::scene_verdict({a, b, c}, "nobody");
  EXPECT_EQ(v.verdict.label, "abnormal");
  EXPECT_EQ(v.person, 1u);
  EXPECT_EQ(v.verdict.condition, "falling_down");
  EXPECT_EQ(v.verdict.explanation, "falls");
  const auto d = judged_person(3, "normal", "", 0.1);
  const auto n = detect::scene_verdict({a, c, d}, "nobody");
  EXPECT_EQ(n.verdict.label, "normal");
  EXPECT_EQ(n.person, 0u);
  EXPECT_EQ(n.verdict.explanation, "All 2 people judged behave normally. walks");
  const auto u = detect::scene_verdict({c}, "nobody was followed long enough");
  EXPECT_TRUE(u.verdict.label.empty());
  EXPECT_FALSE(u.person);
  EXPECT_EQ(u.verdict.explanation, "nobody was followed long enough");
}

TEST(AnalyzePerson, MotionFileHoldsJointsFeaturesAndTokens) {
  const synth::SynthClip clip = synth::generate_chain(14, 0, {synth::ActionId::Walk}, 0);
  const PersonResult r = analyze(buffer_from(clip.joints, 1.0));
  ASSERT_TRUE(r.judged());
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

namespace oad2d::pipeline {
namespace {

// The back end judges everyone waiting together (their windows share the describer's
// batches): each person's result must be what they get alone. Greedy argmax over the same
// logits up to float round-off: the verdicts, texts and spans must agree exactly, the
// probabilities to 1e-5.
TEST(AnalyzePerson, PeopleJudgedTogetherGetWhatEachGetsAlone) {
  std::vector<PersonBuffer> buffers;
  buffers.push_back(buffer_from(
      synth::generate_chain(11, 1, {synth::ActionId::Walk, synth::ActionId::FallingDown}, 1).joints, 3.0, 0));
  buffers.push_back(buffer_from(synth::generate_chain(12, 7, {synth::ActionId::SitDown}, 0).joints, 0.5, 1));
  Motion shortened = synth::generate_chain(13, 0, {synth::ActionId::Walk}, 0).joints;
  shortened.positions.resize(10 * 22 * 3);  // 0.5 s: not judged
  buffers.push_back(buffer_from(shortened, 0, 2));
  buffers.push_back(buffer_from(synth::generate_chain(12, 3, {synth::ActionId::PickUp}, 0).joints, 1.0, 3));
  std::vector<PersonJob> jobs;
  for (const auto& b : buffers) jobs.push_back({&b.track(), &b.thumbnails()});
  const auto together = analyze_people(jobs, {640, 480}, models().detector, params());
  ASSERT_EQ(together.size(), buffers.size());
  for (std::size_t k = 0; k < buffers.size(); ++k) {
    const PersonResult alone = analyze(buffers[k]);
    auto a = person_json(alone), t = person_json(together[k]);  // not const: a missing key reads as null
    EXPECT_EQ(t["id"].dump(), a["id"].dump());
    EXPECT_EQ(t["status"].dump(), a["status"].dump()) << k;
    EXPECT_EQ(t["verdict"]["label"].dump(), a["verdict"]["label"].dump()) << k;
    EXPECT_EQ(t["verdict"]["start_s"].dump(), a["verdict"]["start_s"].dump()) << k;
    EXPECT_EQ(t["verdict"]["end_s"].dump(), a["verdict"]["end_s"].dump()) << k;
    ASSERT_EQ(t["windows"].size(), a["windows"].size()) << k;
    if (k != 2) EXPECT_GE(a["windows"].size(), 1u) << k;
    for (std::size_t w = 0; w < a["windows"].size(); ++w) {
      EXPECT_EQ(t["windows"][w]["description"].dump(), a["windows"][w]["description"].dump()) << k << " window " << w;
      EXPECT_EQ(t["windows"][w]["label"].dump(), a["windows"][w]["label"].dump()) << k << " window " << w;
      EXPECT_EQ(t["windows"][w]["tokens"].dump(), a["windows"][w]["tokens"].dump()) << k << " window " << w;
      if (a["windows"][w]["p_abnormal"].is_number())
        EXPECT_NEAR(t["windows"][w]["p_abnormal"].get<double>(), a["windows"][w]["p_abnormal"].get<double>(), 1e-5);
    }
    EXPECT_EQ(together[k].tokens, alone.tokens) << k;
    EXPECT_EQ(together[k].features.size(), alone.features.size()) << k;
  }
  EXPECT_FALSE(together[2].judged());
  EXPECT_TRUE(together[0].judged());
}

}  // namespace
}  // namespace oad2d::pipeline
