#pragma once
// Few-shot prompt for the LLM backend and the parser of its answers.
//
// The prompt (two chat messages): the system message states the task (judge a person's motion
// from time-stamped descriptions of it: normal daily behaviour, or a sign of one of the 12
// NTU-MC medical conditions), lists the 12 conditions with definitions and the normal
// activities with theirs, and fixes the answer format; the user message holds k worked
// examples (description → answer JSON) and then the time-stamped descriptions to judge.
// Examples are drawn from a pool (e.g. the text classifier's training descriptions) with a
// seeded shuffle, balanced between normal and abnormal (⌈k/2⌉ abnormal), so the same
// (pool, k, seed) always gives the same prompt.
//
// Answer: exactly one JSON object
//   {"label": "normal" | "abnormal", "condition": <one of the 12 names> | null,
//    "explanation": "<one or two sentences>"}
// parse_answer accepts it bare, inside a ``` / ```json fence, or surrounded by prose (the first
// balanced {...} that parses as an object with a "label" wins). Checks: label is one of the two
// words (case-insensitive); abnormal needs a known condition (spaces or underscores, any
// case, "vomiting" → nausea_vomiting, NTU "A43"-style numbers accepted); normal takes null /
// "" / "none" / "normal"; explanation must be a string (may be empty). Anything else is a
// failure with a reason — never a guess.
#include <cstdint>
#include <string>
#include <vector>

#include "oad2d/detect/llm_client.hpp"

namespace oad2d::detect {

struct TimedDescription {
  double start_s = 0, end_s = 0;
  std::string text;
};

struct FewShotExample {
  std::vector<TimedDescription> descriptions;
  std::string label;      // "normal" | "abnormal"
  std::string condition;  // "" when normal
};

struct PromptOptions {
  int k = 8;
  std::uint64_t seed = 1;
};

// Seeded, label-balanced selection of min(k, pool size) examples.
std::vector<FewShotExample> select_examples(const std::vector<FewShotExample>& pool, const PromptOptions& o);

std::string system_prompt();
std::string format_descriptions(const std::vector<TimedDescription>& d);  // "[0.0–4.0 s] text" lines
std::vector<ChatMessage> build_prompt(const std::vector<FewShotExample>& examples,
                                      const std::vector<TimedDescription>& to_judge);

struct ParsedAnswer {
  bool ok = false;
  std::string label;      // "normal" | "abnormal"
  std::string condition;  // canonical class name, "" when normal
  std::string explanation;
  std::string error;      // why it failed (ok == false)
};
ParsedAnswer parse_answer(const std::string& reply);

// Canonical condition name for "Falling down", "falling_down", "A43", "vomiting", ...; "" unknown.
std::string canonical_condition(const std::string& text);

}  // namespace oad2d::detect
