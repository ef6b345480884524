// Prompt building and answer parsing (src/detect/prompt.hpp).
#include <gtest/gtest.h>

#include "oad2d/detect/classes.hpp"
#include "oad2d/detect/prompt.hpp"

namespace d = oad2d::detect;

namespace {

std::vector<d::FewShotExample> pool() {
  std::vector<d::FewShotExample> p;
  for (int i = 0; i < 10; ++i) p.push_back({{{0, 4, "a person walks forward number " + std::to_string(i)}}, "normal", ""});
  for (int i = 0; i < 6; ++i) p.push_back({{{0, 3, "a person falls down number " + std::to_string(i)}}, "abnormal", "falling_down"});
  return p;
}

}  // namespace

TEST(DetectClasses, TableShape) {
  EXPECT_EQ(d::all_classes().size(), 29u);  // 28 corpus classes + stand
  EXPECT_FALSE(d::is_condition("stand"));
  EXPECT_EQ(d::condition_names().size(), 12u);
  EXPECT_EQ(d::mc_half_names().size(), 6u);
  for (const auto& c : d::mc_half_names()) EXPECT_TRUE(d::is_condition(c)) << c;
  EXPECT_EQ(d::class_for_ntu_action(43), "falling_down");
  EXPECT_EQ(d::class_for_ntu_action(105), "blow_nose");
  EXPECT_EQ(d::class_for_ntu_action(50), "");
  EXPECT_FALSE(d::is_condition("walk"));
}

TEST(DetectPrompt, SelectsBalancedSeededExamples) {
  const auto a = d::select_examples(pool(), {6, 7});
  const auto b = d::select_examples(pool(), {6, 7});
  const auto c = d::select_examples(pool(), {6, 8});
  ASSERT_EQ(a.size(), 6u);
  int abn = 0;
  for (const auto& e : a) abn += e.label == "abnormal";
  EXPECT_EQ(abn, 3);
  std::string sa, sb, sc;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sa += a[i].descriptions[0].text;
    sb += b[i].descriptions[0].text;
    sc += c[i].descriptions[0].text;
  }
  EXPECT_EQ(sa, sb);
  EXPECT_NE(sa, sc);
  // Fewer abnormal examples than half of k: the rest comes from the normal side.
  EXPECT_EQ(d::select_examples(pool(), {14, 1}).size(), 14u);
  EXPECT_EQ(d::select_examples(pool(), {100, 1}).size(), 16u);
  EXPECT_TRUE(d::select_examples(pool(), {0, 1}).empty());
}

TEST(DetectPrompt, BuildsTaskDefinitionsExamplesAndQuery) {
  const auto ex = d::select_examples(pool(), {4, 1});
  const auto m = d::build_prompt(ex, {{0.0, 4.0, "a person bends forward and holds the stomach"},
                                      {2.0, 6.0, "a person stands up"}});
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].role, "system");
  EXPECT_EQ(m[1].role, "user");
  for (const auto& c : d::condition_names()) EXPECT_NE(m[0].content.find("- " + c + ":"), std::string::npos) << c;
  EXPECT_NE(m[0].content.find("scratch head"), std::string::npos);
  EXPECT_NE(m[0].content.find("\"label\""), std::string::npos);
  EXPECT_NE(m[1].content.find("Example 4:"), std::string::npos);
  EXPECT_EQ(m[1].content.find("Example 5:"), std::string::npos);
  EXPECT_NE(m[1].content.find("[0.0-4.0 s] a person bends forward and holds the stomach"), std::string::npos);
  EXPECT_NE(m[1].content.find("[2.0-6.0 s] a person stands up"), std::string::npos);
  // Every example's answer is itself a valid answer.
  std::size_t pos = 0;
  int answers = 0;
  while ((pos = m[1].content.find("Answer: {", pos)) != std::string::npos) {
    const auto end = m[1].content.find('\n', pos);
    const auto a = d::parse_answer(m[1].content.substr(pos, end - pos));
    EXPECT_TRUE(a.ok) << a.error;
    ++answers;
    pos = end;
  }
  EXPECT_EQ(answers, 4);
}

TEST(DetectParse, GoodFencedAndChattyAnswers) {
  auto a = d::parse_answer(R"({"label": "abnormal", "condition": "falling_down", "explanation": "falls at 2 s"})");
  ASSERT_TRUE(a.ok) << a.error;
  EXPECT_EQ(a.label, "abnormal");
  EXPECT_EQ(a.condition, "falling_down");
  EXPECT_EQ(a.explanation, "falls at 2 s");

  a = d::parse_answer("```json\n{\"label\": \"normal\", \"condition\": null, \"explanation\": \"walks\"}\n```");
  ASSERT_TRUE(a.ok) << a.error;
  EXPECT_EQ(a.label, "normal");
  EXPECT_EQ(a.condition, "");

  a = d::parse_answer("Sure! Here is my assessment {not json} of the clip:\n"
                      "{\"label\": \"Abnormal\", \"condition\": \"Nausea or vomiting\", \"explanation\": \"bent {over}\"}\n"
                      "Let me know if you need more.");
  ASSERT_TRUE(a.ok) << a.error;
  EXPECT_EQ(a.condition, "nausea_vomiting");
  EXPECT_EQ(a.explanation, "bent {over}");

  a = d::parse_answer(R"({"label": "abnormal", "condition": "A43", "explanation": ""})");
  ASSERT_TRUE(a.ok);
  EXPECT_EQ(a.condition, "falling_down");
  a = d::parse_answer(R"({"label": "normal", "condition": "none", "explanation": "ok"})");
  EXPECT_TRUE(a.ok);
}

TEST(DetectParse, BrokenAnswersAreReportedFailures) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "no JSON object"},
      {"I think the person is fine.", "no JSON object"},
      {"{\"label\": \"normal\"", "no JSON object"},  // never closed
      {R"({"verdict": "normal"})", "no \"label\""},
      {R"({"label": "maybe", "condition": null})", "must be \"normal\" or \"abnormal\""},
      {R"({"label": 1})", "not a string"},
      {R"({"label": "abnormal", "condition": null, "explanation": "x"})", "without a condition"},
      {R"({"label": "abnormal", "condition": "broken leg"})", "unknown condition"},
      {R"({"label": "normal", "condition": "falling_down"})", "normal answer with condition"},
      {R"({"label": "normal", "condition": null, "explanation": 3})", "\"explanation\" must be a string"},
  };
  for (const auto& [text, why] : cases) {
    const auto a = d::parse_answer(text);
    EXPECT_FALSE(a.ok) << text;
    EXPECT_NE(a.error.find(why), std::string::npos) << text << " → " << a.error;
  }
}

TEST(DetectParse, CanonicalConditionNames) {
  EXPECT_EQ(d::canonical_condition("Falling Down"), "falling_down");
  EXPECT_EQ(d::canonical_condition("chest-pain"), "chest_pain");
  EXPECT_EQ(d::canonical_condition("sneeze/cough"), "sneeze_cough");
  EXPECT_EQ(d::canonical_condition("a104"), "stretch_oneself");
  EXPECT_EQ(d::canonical_condition("8"), "");  // sit down: an NTU action, not a condition
  EXPECT_EQ(d::canonical_condition("walk"), "");
}
