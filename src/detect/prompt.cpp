// Few-shot prompt and answer parser (contract in prompt.hpp).
#include "oad2d/detect/prompt.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <random>

#include <nlohmann/json.hpp>

#include "oad2d/detect/classes.hpp"

namespace oad2d::detect {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string answer_json(const std::string& label, const std::string& condition, const std::string& explanation) {
  nlohmann::ordered_json j;
  j["label"] = label;
  j["condition"] = condition.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(condition);
  j["explanation"] = explanation;
  return j.dump();
}

// Candidate JSON objects in a reply: every balanced {...} (string-aware), in order of start.
std::vector<std::string> json_objects(const std::string& s) {
  std::vector<std::string> out;
  for (std::size_t start = s.find('{'); start != std::string::npos; start = s.find('{', start + 1)) {
    int depth = 0;
    bool in_str = false, esc = false;
    for (std::size_t i = start; i < s.size(); ++i) {
      const char c = s[i];
      if (in_str) {
        if (esc)
          esc = false;
        else if (c == '\\')
          esc = true;
        else if (c == '"')
          in_str = false;
        continue;
      }
      if (c == '"') in_str = true;
      else if (c == '{') ++depth;
      else if (c == '}' && --depth == 0) {
        out.push_back(s.substr(start, i - start + 1));
        break;
      }
    }
  }
  return out;
}

}  // namespace

std::vector<FewShotExample> select_examples(const std::vector<FewShotExample>& pool, const PromptOptions& o) {
  if (o.k <= 0 || pool.empty()) return {};
  std::vector<std::size_t> abn, nor;
  for (std::size_t i = 0; i < pool.size(); ++i) (pool[i].label == "abnormal" ? abn : nor).push_back(i);
  std::mt19937_64 rng(o.seed);
  std::shuffle(abn.begin(), abn.end(), rng);
  std::shuffle(nor.begin(), nor.end(), rng);
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(o.k), pool.size());
  std::size_t na = std::min(abn.size(), (k + 1) / 2);
  std::size_t nn = std::min(nor.size(), k - na);
  na = std::min(abn.size(), k - nn);  // fill up from the other side when one side is short
  std::vector<std::size_t> pick(abn.begin(), abn.begin() + static_cast<std::ptrdiff_t>(na));
  pick.insert(pick.end(), nor.begin(), nor.begin() + static_cast<std::ptrdiff_t>(nn));
  // Interleave so that the model does not see all abnormal examples first.
  std::shuffle(pick.begin(), pick.end(), rng);
  std::vector<FewShotExample> out;
  for (auto i : pick) out.push_back(pool[i]);
  return out;
}

std::string system_prompt() {
  std::string s =
      "You assess the motion of one person for signs of a medical problem. You are given "
      "time-stamped descriptions of what the person does, produced automatically from 3D motion "
      "capture. Decide whether the motion is ordinary daily behaviour (\"normal\") or shows one of "
      "twelve medical conditions (\"abnormal\").\n\nThe conditions (use these exact names):\n";
  for (const auto& c : all_classes())
    if (c.abnormal) s += "- " + std::string(c.name) + ": " + c.definition + "\n";
  s += "\nOrdinary activities that are normal (some look like a condition; look at the details):\n";
  for (const auto& c : all_classes())
    if (!c.abnormal) s += "- " + readable_class(c.name) + ": " + c.definition + "\n";
  s +=
      "\nAnswer with exactly one JSON object and nothing else:\n"
      "{\"label\": \"normal\" or \"abnormal\", \"condition\": one of the condition names above, or null "
      "when normal, \"explanation\": one or two plain sentences a clinician can read, citing the "
      "time spans}\n";
  return s;
}

std::string format_descriptions(const std::vector<TimedDescription>& d) {
  std::string s;
  char buf[64];
  for (const auto& x : d) {
    std::snprintf(buf, sizeof buf, "[%.1f-%.1f s] ", x.start_s, x.end_s);
    s += buf + x.text + "\n";
  }
  return s;
}

std::vector<ChatMessage> build_prompt(const std::vector<FewShotExample>& examples,
                                      const std::vector<TimedDescription>& to_judge) {
  std::string u;
  int n = 0;
  for (const auto& e : examples) {
    u += "Example " + std::to_string(++n) + ":\n" + format_descriptions(e.descriptions);
    const std::string why = e.label == "abnormal"
                                ? "The described motion matches " + readable_class(e.condition) + "."
                                : "The described motion is an ordinary activity.";
    u += "Answer: " + answer_json(e.label, e.condition, why) + "\n\n";
  }
  u += "Now judge this motion:\n" + format_descriptions(to_judge) + "Answer:";
  return {{"system", system_prompt()}, {"user", u}};
}

std::string canonical_condition(const std::string& text) {
  std::string t = lower(trim(text));
  for (char& c : t)
    if (c == ' ' || c == '-') c = '_';
  if (t.empty()) return "";
  for (const auto& c : all_classes())
    if (c.abnormal && t == c.name) return c.name;
  // NTU action numbers: "a43", "43", "a043".
  std::string digits = t;
  if (!digits.empty() && digits[0] == 'a') digits = digits.substr(1);
  if (!digits.empty() && std::all_of(digits.begin(), digits.end(), ::isdigit) && digits.size() <= 4) {
    const std::string c = class_for_ntu_action(std::stoi(digits));
    if (is_condition(c)) return c;
  }
  // Common wordings of the Table 3 names.
  static const std::vector<std::pair<std::string, std::string>> aliases = {
      {"vomiting", "nausea_vomiting"}, {"nausea", "nausea_vomiting"},     {"nausea_or_vomiting", "nausea_vomiting"},
      {"sneeze", "sneeze_cough"},      {"cough", "sneeze_cough"},         {"sneeze/cough", "sneeze_cough"},
      {"sneezing", "sneeze_cough"},    {"coughing", "sneeze_cough"},      {"fall", "falling_down"},
      {"falling", "falling_down"},     {"fall_down", "falling_down"},     {"stagger", "staggering"},
      {"fanning", "fan_self"},         {"fanning_self", "fan_self"},      {"yawning", "yawn"},
      {"stretch", "stretch_oneself"},  {"stretching", "stretch_oneself"}, {"blowing_nose", "blow_nose"},
      {"blow_the_nose", "blow_nose"},  {"head_ache", "headache"}};
  for (const auto& [a, c] : aliases)
    if (t == a) return c;
  return "";
}

ParsedAnswer parse_answer(const std::string& reply) {
  ParsedAnswer out;
  const auto objects = json_objects(reply);
  if (objects.empty()) {
    out.error = "no JSON object in the answer";
    return out;
  }
  std::string first_error;
  for (const auto& text : objects) {
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("label")) {
      if (first_error.empty()) first_error = j.is_discarded() ? "the JSON object does not parse" : "no \"label\" field";
      continue;
    }
    ParsedAnswer a;
    if (!j["label"].is_string()) {
      a.error = "\"label\" is not a string";
      return a;
    }
    a.label = lower(trim(j["label"].get<std::string>()));
    if (a.label != "normal" && a.label != "abnormal") {
      a.error = "\"label\" must be \"normal\" or \"abnormal\", got \"" + j["label"].get<std::string>() + "\"";
      return a;
    }
    const auto& c = j.contains("condition") ? j["condition"] : nlohmann::json(nullptr);
    if (!c.is_null() && !c.is_string()) {
      a.error = "\"condition\" must be a string or null";
      return a;
    }
    const std::string cs = c.is_string() ? lower(trim(c.get<std::string>())) : "";
    if (a.label == "abnormal") {
      a.condition = canonical_condition(cs);
      if (a.condition.empty()) {
        a.error = cs.empty() ? "abnormal answer without a condition" : "unknown condition \"" + cs + "\"";
        return a;
      }
    } else if (!(cs.empty() || cs == "none" || cs == "null" || cs == "normal" || cs == "n/a")) {
      a.error = "normal answer with condition \"" + cs + "\"";
      return a;
    }
    if (j.contains("explanation") && !j["explanation"].is_null()) {
      if (!j["explanation"].is_string()) {
        a.error = "\"explanation\" must be a string";
        return a;
      }
      a.explanation = trim(j["explanation"].get<std::string>());
    }
    a.ok = true;
    return a;
  }
  out.error = first_error;
  return out;
}

}  // namespace oad2d::detect
