// Both embedded classifiers learn separable toy sets and reload exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "oad2d/core/error.hpp"
#include "oad2d/detect/text_classifier.hpp"
#include "oad2d/detect/visual_classifier.hpp"
#include "support/test_support.hpp"

namespace d = oad2d::detect;

TEST(TextTerms, UnigramsAndBigrams) {
  const auto t = d::text_terms("A person, FALLS down!");
  const std::vector<std::string> want = {"a", "person", "falls", "down", "a person", "person falls", "falls down"};
  EXPECT_EQ(t, want);
  EXPECT_TRUE(d::text_terms("  ...  ").empty());
}

TEST(TextClassifier, LearnsSeparableToySetAndReloadsExactly) {
  // Word pairs decide the class; single words are shared, so the bigrams matter.
  std::vector<std::string> x, y;
  std::mt19937 rng(3);
  const std::vector<std::string> filler = {"a person", "someone", "the man", "a woman"};
  for (int i = 0; i < 60; ++i) {
    const auto& f = filler[rng() % filler.size()];
    x.push_back(f + " falls down to the floor");
    y.push_back("falling_down");
    x.push_back(f + " sits down on a chair");
    y.push_back("sit_down");
    x.push_back(f + " walks forward slowly");
    y.push_back("walk");
  }
  const std::vector<std::string> classes = {"walk", "sit_down", "falling_down", "never_seen"};
  d::TextClassifierConfig cfg;
  const auto m = d::TextClassifier::train(x, y, classes, cfg, {"a human falls down", "a human sits down"},
                                          {"falling_down", "sit_down"});
  EXPECT_EQ(m.predict("then a human falls down hard"), "falling_down");
  EXPECT_EQ(m.predict("the person sits down"), "sit_down");
  EXPECT_EQ(m.predict("walks forward"), "walk");
  const auto p = m.predict_proba("a woman falls down");
  double s = 0;
  for (double v : p) s += v;
  EXPECT_NEAR(s, 1.0, 1e-9);
  EXPECT_GT(p[2], 0.8);
  EXPECT_LT(p[3], 1e-6);  // a class without examples stays out of reach
  EXPECT_GT(m.temperature(), 0);
  // Unknown words only: the prior, not a crash.
  const auto q = m.predict_proba("zebra xylophone");
  EXPECT_EQ(q.size(), 4u);

  oad2d::test::TempDir tmp;
  m.save(tmp.file("m.json"));
  const auto r = d::TextClassifier::load(tmp.file("m.json"));
  for (const std::string t : {"a woman falls down", "someone walks", "sits"}) EXPECT_EQ(r.predict_proba(t), m.predict_proba(t)) << t;
}

TEST(TextClassifier, BadInput) {
  d::TextClassifierConfig cfg;
  EXPECT_THROW(d::TextClassifier::train({"a"}, {"x"}, {"y"}, cfg), oad2d::UsageError);
  EXPECT_THROW(d::TextClassifier::train({"a", "b"}, {"y"}, {"y"}, cfg), oad2d::UsageError);
  EXPECT_THROW(d::TextClassifier::train({}, {}, {"y"}, cfg), oad2d::UsageError);
  oad2d::test::TempDir tmp;
  oad2d::test::write_text(tmp.file("bad.json"), "{\"format\": \"something else\"}");
  EXPECT_THROW(d::TextClassifier::load(tmp.file("bad.json")), oad2d::InputError);
  oad2d::test::write_text(tmp.file("junk.json"), "not json");
  EXPECT_THROW(d::TextClassifier::load(tmp.file("junk.json")), oad2d::InputError);
  EXPECT_THROW(d::TextClassifier::load(tmp.file("missing.json")), oad2d::InputError);
}

TEST(WindowClass, ConditionCoveringEnoughOfTheWindowWins) {
  const std::vector<bool> abn = {false, true};
  std::vector<int> rows(100, 0);
  for (int r = 70; r < 100; ++r) rows[r] = 1;  // 30 rows of a condition at the end
  EXPECT_EQ(d::window_class(rows, 0, 80, abn), 0);   // 10 rows only
  EXPECT_EQ(d::window_class(rows, 0, 60, abn), 0);
  EXPECT_EQ(d::window_class(rows, 40, 100, abn), 1);  // 30 of 60 ≥ 20
  EXPECT_EQ(d::window_class(rows, 60, 90, abn), 1);   // 20 of 30 ≥ 15
  EXPECT_EQ(d::window_class(rows, 20, 100, abn), 1);  // 30 of 80 ≥ 20
  EXPECT_EQ(d::window_class(rows, 0, 79, abn), 0);    // 9 rows
  EXPECT_THROW(d::window_class(rows, 5, 5, abn), oad2d::UsageError);
}

namespace {

// Two classes of toy motion: class 1 has a high root (feature 3) and oscillating velocities,
// class 0 a low root and still velocities; everything else is noise.
d::LabelledClip toy_clip(int cls, std::mt19937& rng, int frames) {
  std::normal_distribution<float> n(0, 1);
  d::LabelledClip c;
  c.id = std::to_string(rng());
  c.features.frames = frames;
  c.features.data.resize(static_cast<std::size_t>(frames) * 263);
  for (int t = 0; t < frames; ++t)
    for (int k = 0; k < 263; ++k) {
      float v = n(rng);
      if (k == 3) v += cls ? 2.0f : -2.0f;
      if (k >= 193 && k < 259 && cls) v += 2.0f * std::sin(0.5f * t);
      c.features.data[static_cast<std::size_t>(t) * 263 + k] = v;
    }
  c.row_class.assign(static_cast<std::size_t>(frames), cls);
  return c;
}

}  // namespace

TEST(VisualClassifier, LearnsSeparableToySetAndReloadsExactly) {
  std::mt19937 rng(5);
  std::vector<d::LabelledClip> train, val, test;
  for (int i = 0; i < 24; ++i) train.push_back(toy_clip(i % 2, rng, 30 + (i * 7) % 40));
  for (int i = 0; i < 8; ++i) val.push_back(toy_clip(i % 2, rng, 40));
  for (int i = 0; i < 10; ++i) test.push_back(toy_clip(i % 2, rng, 25 + i * 3));
  d::VisualClassifierConfig cfg;
  cfg.width = 16;
  cfg.layers = 2;
  cfg.epochs = 8;
  cfg.batch = 8;
  cfg.window_rows = 32;
  cfg.min_window_rows = 8;
  cfg.seed = 7;
  const std::vector<float> mean(263, 0.0f), std(263, 1.0f);
  const auto m = d::VisualClassifier::train(train, val, {"still", "moving"}, {false, true}, mean, std, cfg, false);
  std::vector<oad2d::motion::Features> w;
  for (const auto& c : test) w.push_back(c.features);
  const auto p = m.predict_proba(w);
  ASSERT_EQ(p.size(), test.size());
  for (std::size_t i = 0; i < test.size(); ++i) {
    EXPECT_NEAR(p[i][0] + p[i][1], 1.0, 1e-6);
    EXPECT_EQ(p[i][1] > 0.5, test[i].row_class[0] == 1) << i << " p=" << p[i][1];
  }
  oad2d::test::TempDir tmp;
  m.save(tmp.file("v.pt"));
  const auto r = d::VisualClassifier::load(tmp.file("v.pt"));
  EXPECT_EQ(r.classes(), m.classes());
  EXPECT_EQ(r.temperature(), m.temperature());
  EXPECT_EQ(r.predict_proba(w), p);
  // Same seed → same model.
  const auto again = d::VisualClassifier::train(train, val, {"still", "moving"}, {false, true}, mean, std, cfg, false);
  EXPECT_EQ(again.predict_proba(w), p);
}

TEST(VisualClassifier, BadInput) {
  const std::vector<float> mean(263, 0.0f), std(263, 1.0f);
  d::VisualClassifierConfig cfg;
  EXPECT_THROW(d::VisualClassifier::train({}, {}, {"a"}, {false}, mean, std, cfg, false), oad2d::UsageError);
  std::mt19937 rng(1);
  auto c = toy_clip(0, rng, 10);
  c.row_class.pop_back();
  EXPECT_THROW(d::VisualClassifier::train({c}, {}, {"a"}, {false}, mean, std, cfg, false), oad2d::UsageError);
  oad2d::test::TempDir tmp;
  oad2d::test::write_text(tmp.file("x.pt"), "not a model");
  EXPECT_THROW(d::VisualClassifier::load(tmp.file("x.pt")), oad2d::InputError);
}
