// The detector's windows, aggregation, bad input and LLM failure handling
// (src/detect/detector.hpp), with a small text model and a loopback LLM server.
// Eigen (through the synthetic generator) before httplib: the socket headers httplib pulls in
// define macros that break Eigen's product kernels when they come first.
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/synth/generator.hpp"

#include <httplib.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "oad2d/core/error.hpp"
#include "oad2d/core/npy.hpp"
#include "oad2d/detect/classes.hpp"
#include "oad2d/detect/detector.hpp"
#include "oad2d/detect/verdict_json.hpp"
#include "oad2d/train/detect_file.hpp"
#include "oad2d/detect/evidence.hpp"
#include "oad2d/detect/text_classifier.hpp"
#include "support/rising_m2t.hpp"
#include "support/test_support.hpp"

namespace d = oad2d::detect;
namespace fs = std::filesystem;

TEST(PlanWindows, StrideTailAndShortClips) {
  using W = std::vector<std::pair<std::int64_t, std::int64_t>>;
  EXPECT_EQ(d::plan_windows(200, 80, 40, 20), (W{{0, 80}, {40, 120}, {80, 160}, {120, 200}}));
  EXPECT_EQ(d::plan_windows(130, 80, 40, 20), (W{{0, 80}, {40, 120}, {80, 130}}));
  EXPECT_EQ(d::plan_windows(125, 80, 40, 20), (W{{0, 80}, {40, 120}, {80, 125}}));
  EXPECT_EQ(d::plan_windows(50, 80, 40, 20), (W{{0, 50}}));  // shorter than a window: one window
  EXPECT_EQ(d::plan_windows(20, 80, 40, 20), (W{{0, 20}}));
  EXPECT_EQ(d::plan_windows(95, 80, 80, 20), (W{{0, 95}}));  // a 15-row tail is merged
  EXPECT_THROW(d::plan_windows(19, 80, 40, 20), oad2d::InputError);
  EXPECT_THROW(d::plan_windows(100, 0, 40, 20), oad2d::UsageError);
}

namespace {

// A text model folder whose classifier knows a few of the 28 classes by their key words.
std::string make_text_model(const oad2d::test::TempDir& tmp) {
  std::vector<std::string> x, y;
  const std::vector<std::pair<std::string, std::string>> phrases = {
      {"walk", "walks forward"},       {"sit_down", "sits down on a chair"},
      {"falling_down", "falls down"},  {"nausea_vomiting", "bends over and vomits"},
      {"wave", "waves a hand"},        {"chest_pain", "holds the chest in pain"}};
  for (const std::string subj : {"a person", "someone", "the man", "a woman", "a human"})
    for (const auto& [c, p] : phrases) {
      x.push_back(subj + " " + p);
      y.push_back(c);
    }
  const auto m = d::TextClassifier::train(x, y, d::class_names(), {});
  const std::string dir = tmp.file("text");
  fs::create_directories(dir);
  m.save(dir + "/text_model.json");
  oad2d::test::write_text(dir + "/meta.json", R"({"format": "oad2d-detector-text", "threshold": 0.5, "seed": 1})");
  nlohmann::json pool = nlohmann::json::array();
  pool.push_back({{"descriptions", {{{"start_s", 0}, {"end_s", 4}, {"text", "a person walks forward"}}}}, {"label", "normal"}, {"condition", ""}});
  pool.push_back({{"descriptions", {{{"start_s", 0}, {"end_s", 4}, {"text", "a person falls down"}}}}, {"label", "abnormal"}, {"condition", "falling_down"}});
  oad2d::test::write_text(dir + "/examples.json", pool.dump());
  return dir;
}

d::DetectorOptions text_options(const std::string& dir) {
  d::DetectorOptions o;
  o.backend = "text";
  o.text_model_dir = dir;
  o.describe = false;  // descriptions are given; no M2T model needed
  return o;
}

// The models the repository ships (models/), every backend's.
d::DetectorOptions shipped_options() {
  d::DetectorOptions o;
  const std::string models = oad2d::test::source_dir() + "/models/";
  o.text_model_dir = models + "detector-text";
  o.visual_model_dir = models + "detector-visual";
  o.m2t_dir = models + "m2t";
  o.vqvae_dir = models + "vqvae";
  return o;
}

}  // namespace

TEST(Detector, TextBackendWindowsAndClipVerdict) {
  oad2d::test::TempDir tmp;
  const auto det = d::Detector::load(text_options(make_text_model(tmp)));
  const auto v = det.judge_descriptions({{0, 4, "a person walks forward"},
                                         {2, 6, "a person walks forward"},
                                         {4, 8, "then the person falls down"},
                                         {6, 10, "a person falls down"}});
  ASSERT_EQ(v.windows.size(), 4u);
  EXPECT_EQ(v.backend, "text");
  EXPECT_EQ(v.error, "");
  EXPECT_EQ(v.windows[0].verdict.label, "normal");
  EXPECT_EQ(v.windows[0].verdict.activity, "walk");
  EXPECT_EQ(v.windows[2].verdict.label, "abnormal");
  EXPECT_EQ(v.verdict.label, "abnormal");
  EXPECT_EQ(v.verdict.condition, "falling_down");
  EXPECT_GT(v.verdict.confidence, 0.5);
  EXPECT_EQ(v.verdict.probabilities.size(), d::class_names().size());
  ASSERT_EQ(v.abnormal_spans.size(), 1u);  // windows 3 and 4 merge
  EXPECT_DOUBLE_EQ(v.abnormal_spans[0].start_s, 4.0);
  EXPECT_DOUBLE_EQ(v.abnormal_spans[0].end_s, 10.0);
  EXPECT_NE(v.verdict.explanation.find("falling down"), std::string::npos) << v.verdict.explanation;
  EXPECT_NE(v.verdict.explanation.find("4.0–10.0 s"), std::string::npos) << v.verdict.explanation;
  EXPECT_NE(v.verdict.explanation.find("sit down"), std::string::npos) << v.verdict.explanation;  // look-alike note
  const auto j = d::verdict_json(v);
  EXPECT_EQ(j["label"], "abnormal");
  EXPECT_EQ(j["windows"].size(), 4u);
  EXPECT_TRUE(j["models"].contains("detector-text"));

  const auto n = det.judge_descriptions({{0, 4, "a woman waves a hand"}});
  EXPECT_EQ(n.verdict.label, "normal");
  EXPECT_EQ(n.verdict.condition, "");
  EXPECT_TRUE(n.abnormal_spans.empty());
  EXPECT_NE(n.verdict.explanation.find("No sign"), std::string::npos);
  EXPECT_NE(n.verdict.explanation.find("waves a hand"), std::string::npos);
  // Threshold override: everything above 0 is abnormal.
  auto o = text_options(tmp.file("text"));
  o.threshold = 0.0;
  EXPECT_EQ(d::Detector::load(o).judge_descriptions({{0, 4, "a woman waves a hand"}}).verdict.label, "abnormal");
}

TEST(Detector, BadOptionsAndMissingModels) {
  oad2d::test::TempDir tmp;
  auto o = text_options(make_text_model(tmp));
  o.backend = "oracle";
  EXPECT_THROW(d::Detector::load(o), oad2d::UsageError);
  o = text_options(tmp.file("text"));
  o.window_s = 0;
  EXPECT_THROW(d::Detector::load(o), oad2d::UsageError);
  o = text_options(tmp.file("nowhere"));
  EXPECT_THROW(d::Detector::load(o), oad2d::InputError);
  o = text_options(tmp.file("text"));
  o.backend = "visual";
  o.visual_model_dir = tmp.file("nowhere");
  EXPECT_THROW(d::Detector::load(o), oad2d::InputError);
  const auto det = d::Detector::load(text_options(tmp.file("text")));
  EXPECT_THROW(det.judge_descriptions({}), oad2d::InputError);
  // Loaded without a describer: judging motion is a usage error, not a crash.
  oad2d::motion::Features f;
  f.frames = 40;
  f.data.assign(40 * 263, 0.0f);
  EXPECT_THROW(det.judge(f), oad2d::UsageError);
}

TEST(Detector, BadMotionIsRejectedClearly) {
  oad2d::test::TempDir tmp;
  auto o = text_options(make_text_model(tmp));
  const auto det = d::Detector::load(o);
  oad2d::motion::Features f;
  f.frames = 10;
  f.data.assign(10 * 263, 0.0f);
  try {
    det.judge(f);
    FAIL();
  } catch (const oad2d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 20"), std::string::npos) << e.what();
  }
  f.frames = 30;
  f.data.assign(30 * 263, 0.0f);
  f.data[5 * 263 + 7] = NAN;
  try {
    det.judge(f);
    FAIL();
  } catch (const oad2d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("row 5"), std::string::npos) << e.what();
  }
  f.data.pop_back();
  EXPECT_THROW(det.judge(f), oad2d::InputError);

  // Files: missing, empty, NaN joints, too short (checked before any model is needed).
  EXPECT_THROW(d::read_motion_for_detection(tmp.file("none.npy"), 1.0), oad2d::InputError);
  oad2d::test::write_text(tmp.file("empty.npy"), "");
  try {
    d::read_motion_for_detection(tmp.file("empty.npy"), 1.0);
    FAIL();
  } catch (const oad2d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
  std::vector<float> joints(40 * 22 * 3);
  for (int t = 0; t < 40; ++t)
    for (int j = 0; j < 22; ++j)
      for (int k = 0; k < 3; ++k) joints[(t * 22 + j) * 3 + k] = 0.1f * j + 0.01f * t + (k == 1 ? 1.0f : 0.0f);
  joints[(12 * 22 + 4) * 3 + 1] = NAN;
  oad2d::npy::save(tmp.file("nan.npy"), oad2d::Array::from<float>({40, 22, 3}, joints));
  try {
    d::read_motion_for_detection(tmp.file("nan.npy"), 1.0);
    FAIL();
  } catch (const oad2d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 12"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nan.npy"), std::string::npos) << e.what();
  }
  std::vector<float> feats(10 * 263, 0.0f);
  oad2d::npy::save(tmp.file("short.npy"), oad2d::Array::from<float>({10, 263}, feats));
  try {
    d::read_motion_for_detection(tmp.file("short.npy"), 1.0);
    FAIL();
  } catch (const oad2d::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("too short"), std::string::npos) << e.what();
  }
}

namespace {

struct Server {
  httplib::Server srv;
  std::thread th;
  int port = 0;
  std::string answer;
  int hits = 0;
  Server() {
    srv.Post("/v1/chat/completions", [this](const httplib::Request&, httplib::Response& res) {
      ++hits;
      res.set_content(nlohmann::json{{"choices", {{{"message", {{"role", "assistant"}, {"content", answer}}}}}}}.dump(),
                      "application/json");
    });
    port = srv.bind_to_any_port("127.0.0.1");
    th = std::thread([this] { srv.listen_after_bind(); });
    while (!srv.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ~Server() {
    srv.stop();
    th.join();
  }
};

// A loopback port nobody listens on: bound (not listening) to learn a free number, then closed.
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

// The LLM backend on loopback `port`, the small text model providing its few-shot pool.
d::DetectorOptions llm_options(const oad2d::test::TempDir& tmp, int port) {
  auto o = text_options(make_text_model(tmp));
  o.backend = "llm";
  o.llm.url = "http://127.0.0.1:" + std::to_string(port);
  return o;
}

}  // namespace

TEST(Detector, LlmBackendThroughLoopbackServer) {
  oad2d::test::TempDir tmp;
  Server s;
  s.answer = "```json\n{\"label\": \"abnormal\", \"condition\": \"chest pain\", \"explanation\": \"hands on the chest\"}\n```";
  auto o = llm_options(tmp, s.port);
  o.llm.cache_dir = tmp.file("cache");
  o.llm.max_concurrency = 1;  // sequential, so the second identical prompt is a cache hit
  const auto det = d::Detector::load(o);
  const auto v = det.judge_descriptions({{0, 4, "a person holds the chest"}, {2, 6, "a person holds the chest"}});
  EXPECT_EQ(v.backend, "llm");
  EXPECT_EQ(v.verdict.label, "abnormal");
  EXPECT_EQ(v.verdict.condition, "chest_pain");
  EXPECT_TRUE(std::isnan(v.verdict.confidence));
  EXPECT_TRUE(v.verdict.probabilities.empty());
  EXPECT_NE(v.verdict.explanation.find("hands on the chest"), std::string::npos) << v.verdict.explanation;
  EXPECT_EQ(s.hits, 2);  // one request per window
  // A re-run (a new detector over the same cache) asks the server nothing.
  const auto again = d::Detector::load(o).judge_descriptions({{0, 4, "a person holds the chest"}, {2, 6, "a person holds the chest"}});
  EXPECT_EQ(again.verdict.condition, "chest_pain");
  EXPECT_EQ(s.hits, 2);
  const auto j = d::verdict_json(v);
  EXPECT_TRUE(j["confidence"].is_null());
  EXPECT_EQ(j["models"]["llm"]["few_shot"], 2);
}

TEST(Detector, LlmDownIsReportedNotMisjudged) {
  oad2d::test::TempDir tmp;
  auto o = llm_options(tmp, free_port());
  o.llm.max_retries = 0;
  o.llm.read_timeout_s = 5;
  const auto v = d::Detector::load(o).judge_descriptions({{0, 4, "a person falls down"}});
  EXPECT_EQ(v.verdict.label, "");
  EXPECT_NE(v.error.find("could not be judged"), std::string::npos) << v.error;
  EXPECT_EQ(v.backend, "");
  EXPECT_EQ(d::verdict_json(v)["label"], "unknown");
  // With --fallback text the embedded classifier answers and says so.
  o.fallback = "text";
  const auto f = d::Detector::load(o).judge_descriptions({{0, 4, "a person falls down"}});
  EXPECT_EQ(f.error, "");
  EXPECT_EQ(f.backend, "text");
  EXPECT_EQ(f.backend_requested, "llm");
  EXPECT_EQ(f.verdict.label, "abnormal");
  EXPECT_EQ(f.windows[0].backend, "text");
  EXPECT_NE(f.windows[0].error.find("request failed"), std::string::npos) << f.windows[0].error;
}

TEST(Detector, UnusableLlmAnswerIsAFailure) {
  oad2d::test::TempDir tmp;
  Server s;
  s.answer = "The person seems fine to me.";
  auto o = llm_options(tmp, s.port);
  const auto v = d::Detector::load(o).judge_descriptions({{0, 4, "a person walks forward"}});
  EXPECT_EQ(v.verdict.label, "");
  EXPECT_NE(v.error.find("unusable LLM answer"), std::string::npos) << v.error;
}

namespace {

oad2d::motion::Features features_of(oad2d::synth::ActionId a, int index) {
  return oad2d::motion::compute_features(oad2d::synth::generate_chain(7, index, {a}, 0).joints);
}

}  // namespace

TEST(Detector, LlmConditionWithoutItsSignatureIsOverruled) {
  oad2d::test::TempDir tmp;
  Server s;
  s.answer = R"({"label": "abnormal", "condition": "chest_pain", "explanation": "hands on the chest"})";
  auto o = llm_options(tmp, s.port);
  const auto det = d::Detector::load(o);
  // A person turning on the spot: no hand ever comes to the chest, whatever the model says.
  const auto turn = features_of(oad2d::synth::ActionId::TurnAround, 3);
  const auto v = det.judge_descriptions({{0, 2, "a person holds the chest"}}, &turn);
  EXPECT_TRUE(v.kinematic_check);
  EXPECT_EQ(v.verdict.label, "normal");
  ASSERT_EQ(v.windows.size(), 1u);
  EXPECT_EQ(v.windows[0].verdict.overruled_condition, "chest_pain");
  EXPECT_NE(v.windows[0].verdict.evidence.find("chest"), std::string::npos) << v.windows[0].verdict.evidence;
  EXPECT_NE(v.verdict.explanation.find("read as chest pain"), std::string::npos) << v.verdict.explanation;
  // A person holding the chest keeps the verdict, with the evidence in words.
  const auto pain = features_of(oad2d::synth::ActionId::ChestPain, 3);
  const auto w = det.judge_descriptions({{0, 4, "a person holds the chest"}}, &pain);
  EXPECT_EQ(w.verdict.label, "abnormal");
  EXPECT_EQ(w.verdict.condition, "chest_pain");
  EXPECT_NE(w.windows[0].verdict.evidence.find("held to the chest"), std::string::npos) << w.windows[0].verdict.evidence;
  // A fall the motion shows by itself replaces the model's condition.
  for (int index = 0; index < 6; ++index) {
    const auto clip = oad2d::synth::generate_chain(7, index, {oad2d::synth::ActionId::FallingDown}, 0);
    const oad2d::detect::MotionEvidence ev(clip.joints);
    if (!ev.seen_fall(0, ev.frames()).found) continue;
    const auto fall = oad2d::motion::compute_features(clip.joints);
    const auto r = det.judge_descriptions({{0, fall.frames / 20.0, "a person holds the chest"}}, &fall);
    EXPECT_EQ(r.verdict.label, "abnormal");
    EXPECT_EQ(r.verdict.condition, "falling_down");
    EXPECT_TRUE(r.windows[0].verdict.raised_by_motion);
    EXPECT_EQ(r.windows[0].verdict.overruled_condition, "chest_pain");
    EXPECT_NE(r.windows[0].verdict.explanation.find("a fall seen in the motion"), std::string::npos)
        << r.windows[0].verdict.explanation;
    break;
  }
  // Without the check, the words alone decide.
  o.kinematic_check = false;
  const auto words = d::Detector::load(o).judge_descriptions({{0, 2, "a person holds the chest"}}, &turn);
  EXPECT_FALSE(words.kinematic_check);
  EXPECT_EQ(words.verdict.label, "abnormal");
  EXPECT_TRUE(d::verdict_json(words)["windows"][0]["overruled_condition"].is_null());
}

TEST(Detector, AFallSeenInTheMotionIsRaisedWhateverTheWords) {
  // The describer calls a collapse it has not seen "a yawn"; the motion shows the drop to the
  // floor and the body staying there, so the window is a fall (real case: the dorm-room
  // collapse of docs/analyze.md).
  oad2d::test::TempDir tmp;
  auto o = text_options(make_text_model(tmp));
  const auto det = d::Detector::load(o);
  for (int index = 0; index < 6; ++index) {
    const auto clip = oad2d::synth::generate_chain(7, index, {oad2d::synth::ActionId::FallingDown}, 0);
    const oad2d::detect::MotionEvidence ev(clip.joints);
    const auto seen = ev.seen_fall(0, ev.frames());
    if (!seen.found) continue;  // a clip that ends before the body has been down 1 s
    const auto f = oad2d::motion::compute_features(clip.joints);
    const double t0 = 0, t1 = f.frames / 20.0;
    const auto v = det.judge_descriptions({{t0, t1, "a woman waves a hand"}}, &f);
    EXPECT_EQ(v.verdict.label, "abnormal");
    EXPECT_EQ(v.verdict.condition, "falling_down");
    ASSERT_EQ(v.windows.size(), 1u);
    EXPECT_TRUE(v.windows[0].verdict.raised_by_motion);
    EXPECT_NEAR(v.windows[0].verdict.p_abnormal, 0.95, 0.01);
    EXPECT_NE(v.windows[0].verdict.evidence.find("drops from upright to the floor"), std::string::npos)
        << v.windows[0].verdict.evidence;
    EXPECT_NE(v.verdict.explanation.find("shows a fall by itself"), std::string::npos) << v.verdict.explanation;
    EXPECT_NE(v.verdict.explanation.find("waves a hand"), std::string::npos) << v.verdict.explanation;
    EXPECT_EQ(d::verdict_json(v)["windows"][0]["raised_by_motion"], true);
    // When another window's words name the fall, the clip cites those words, not the raise.
    const auto both = det.judge_descriptions({{t0, t1, "a woman waves a hand"}, {t0, t1, "a person falls"}}, &f);
    ASSERT_EQ(both.windows.size(), 2u);
    EXPECT_TRUE(both.windows[0].verdict.raised_by_motion);
    EXPECT_FALSE(both.windows[1].verdict.raised_by_motion);
    EXPECT_EQ(both.windows[1].verdict.condition, "falling_down");
    EXPECT_LT(both.windows[1].verdict.p_abnormal, 0.95);  // cited although less probable than the raise
    EXPECT_NE(both.verdict.explanation.find("\"a person falls\""), std::string::npos) << both.verdict.explanation;
    EXPECT_EQ(both.verdict.explanation.find("shows a fall by itself"), std::string::npos) << both.verdict.explanation;
    // The words alone (no kinematic check): an ordinary wave.
    auto words = o;
    words.kinematic_check = false;
    const auto w = d::Detector::load(words).judge_descriptions({{t0, t1, "a woman waves a hand"}}, &f);
    EXPECT_EQ(w.verdict.label, "normal");
    EXPECT_FALSE(w.windows[0].verdict.raised_by_motion);
    // An ordinary motion with the same words stays normal.
    const auto sit = features_of(oad2d::synth::ActionId::SitDown, 2);
    const auto s = det.judge_descriptions({{0, sit.frames / 20.0, "a woman waves a hand"}}, &sit);
    EXPECT_EQ(s.verdict.label, "normal");
    return;
  }
  FAIL() << "no generated fall stayed down 1 s";
}

// Issue #6: real capture of ordinary activity (the HumanML3D sample, every CMU take) comes out
// normal with both embedded backends and the shipped models.
TEST(Detector, RealOrdinaryCaptureIsNormal) {
  OAD2D_REQUIRE_FIXTURES(dir, "");
  std::vector<std::string> files = {dir + "/humanml3d/new_joints_012314.npy"};
  for (const char* take : {"03_02", "08_01", "09_03", "16_01"}) files.push_back(dir + "/cmu/" + take + ".bvh");
  for (const char* backend : {"text", "visual"}) {
    d::DetectorOptions o = shipped_options();
    o.backend = backend;
    const auto det = d::Detector::load(o);
    for (const auto& f : files) {
      const auto j = d::detect_file(det, f);
      EXPECT_EQ(j["label"], "normal") << backend << " " << f << ": " << j["explanation"];
      EXPECT_TRUE(j["kinematic_check"].get<bool>());
    }
  }
}

// judge_many describes several motions' windows in shared batches: each outcome is what
// judge() gives that motion alone, and a motion judge() refuses is reported, not thrown.
TEST(Detector, JudgeManyGivesEachMotionWhatJudgeGivesIt) {
  const auto det = d::Detector::load(shipped_options());
  using A = oad2d::synth::ActionId;
  std::vector<oad2d::Motion> motions;
  motions.push_back(oad2d::synth::generate_chain(21, 0, {A::Walk, A::FallingDown}, 1).joints);
  motions.push_back(oad2d::synth::generate_chain(21, 1, {A::SitDown}, 0).joints);
  oad2d::Motion too_short = motions[1];
  too_short.positions.resize(5 * 22 * 3);  // 5 frames: fewer than a window needs
  motions.push_back(too_short);
  motions.push_back(oad2d::synth::generate_chain(21, 2, {A::Walk, A::Drink}, 1).joints);
  std::vector<oad2d::motion::Features> features(motions.size());
  std::vector<d::Detector::JudgeRequest> requests;
  for (std::size_t k = 0; k < motions.size(); ++k) requests.push_back({&motions[k], &features[k]});
  const auto outcomes = det.judge_many(requests);
  ASSERT_EQ(outcomes.size(), motions.size());
  EXPECT_FALSE(outcomes[2].input_error.empty());
  EXPECT_THROW(det.judge(motions[2]), oad2d::InputError);
  for (std::size_t k : {0u, 1u, 3u}) {
    ASSERT_TRUE(outcomes[k].input_error.empty()) << outcomes[k].input_error;
    oad2d::motion::Features alone_features;
    const auto alone = det.judge(motions[k], &alone_features);
    const auto& v = outcomes[k].verdict;
    EXPECT_EQ(v.verdict.label, alone.verdict.label) << k;
    EXPECT_EQ(v.verdict.condition, alone.verdict.condition) << k;
    EXPECT_NEAR(v.verdict.p_abnormal, alone.verdict.p_abnormal, 1e-5) << k;
    ASSERT_EQ(v.windows.size(), alone.windows.size()) << k;
    for (std::size_t w = 0; w < v.windows.size(); ++w) {
      EXPECT_EQ(v.windows[w].description, alone.windows[w].description) << k << " window " << w;
      EXPECT_EQ(v.windows[w].tokens, alone.windows[w].tokens) << k << " window " << w;
    }
    EXPECT_EQ(features[k].data, alone_features.data) << k;
  }
  EXPECT_TRUE(det.judge_many({}).empty());
}

// The describer's direction guard reaches the verdict (issue #20): a window whose body only
// goes down and whose first words rose carries the words kept out, in its JSON too. Fresh M2T
// models whose words are mostly rising lemmas make such first words; a generated sit-down only
// goes down.
TEST(Detector, WordsKeptOutOfADescentAreInTheWindowVerdict) {
  oad2d::test::TempDir tmp;
  const auto made = oad2d::test::make_tiny_corpus_and_vqvae(tmp.file("synth"), tmp.file("vq"), 6, 3);
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const auto sit = oad2d::synth::generate_chain(4, 0, {oad2d::synth::ActionId::SitDown}, 0);
  const auto features = oad2d::motion::compute_features(sit.joints);
  const std::string text_dir = make_text_model(tmp);
  int guarded = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    auto o = text_options(text_dir);
    o.describe = true;
    o.m2t_dir = oad2d::test::save_rising_m2t(tmp.file("m2t-" + std::to_string(seed)), seed);
    o.vqvae_dir = tmp.file("vq");
    const auto v = d::Detector::load(o).judge(features);
    for (const auto& w : v.windows) {
      const auto j = d::window_json(w);
      EXPECT_EQ(j.contains("excluded_words"), !w.excluded_words.empty());
      if (w.excluded_words.empty()) continue;
      ++guarded;
      const std::vector<std::string> in_json = j["excluded_words"];
      EXPECT_EQ(in_json, w.excluded_words);
      for (const char* rising : {"rise", "stand", "get", "jump", "leap"})
        EXPECT_EQ(w.description.find(rising), std::string::npos) << w.description;
    }
  }
  EXPECT_GT(guarded, 0);
}
