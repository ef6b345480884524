#pragma once
// The detector's label space: the 28 classes of the synthetic corpus (docs/synthetic-corpus.md)
// — 16 normal daily actions and the 12 NTU-MC medical conditions of the paper's Table 3 — plus
// "stand" (normal: standing in place, shifting weight; not a corpus class, its training windows
// are synthesised by train-detector, because real capture is full of it and without it the
// classifiers had to call it the nearest corpus class, staggering), with the definitions the
// LLM prompt and the explanations use, and the MC-Half subset (the bold classes of Table 3:
// staggering, falling down, chest pain, back pain, neck pain, vomiting).
#include <string>
#include <vector>

namespace oad2d::detect {

struct ClassInfo {
  const char* name;        // corpus class name, e.g. "falling_down"
  bool abnormal;           // one of the 12 conditions
  int ntu_action;          // NTU RGB+D 120 action number (121–125: not in NTU, corpus-only)
  const char* lookalike;   // the class most easily mistaken for it ("" none)
  const char* definition;  // one sentence for prompts and explanations
};

const std::vector<ClassInfo>& all_classes();           // 29: the 16 normal corpus classes, "stand", the 12 conditions
std::vector<std::string> class_names();                // their names, that order
std::vector<std::string> condition_names();            // the 12 conditions, Table 3 order
std::vector<std::string> mc_half_names();              // the 6 MC-Half conditions
// nullptr when unknown.
const ClassInfo* find_class(const std::string& name);
bool is_condition(const std::string& name);
// "falling_down" → "falling down".
std::string readable_class(const std::string& name);
// NTU action number → class name ("" when it is none of the 28).
std::string class_for_ntu_action(int action);

}  // namespace oad2d::detect
