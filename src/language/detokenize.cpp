// Lemmatised word tokens → readable sentence (rule table in detokenize.hpp).
#include "oad2d/language/detokenize.hpp"

#include <algorithm>
#include <cctype>
#include <initializer_list>
#include <string_view>

namespace oad2d::language {

namespace {

bool in(std::string_view w, std::initializer_list<std::string_view> set) {
  return std::find(set.begin(), set.end(), w) != set.end();
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool is_vowel(char c) { return in(std::string_view(&c, 1), {"a", "e", "i", "o", "u"}); }

bool singular_subject(const std::string& w) {
  return in(w, {"person", "man", "woman", "human", "someone", "somebody", "he", "she", "it",
                "figure", "guy", "lady", "boy", "girl", "individual", "character", "subject",
                "player", "dancer"});
}
bool other_subject(const std::string& w) { return in(w, {"people", "they", "we", "i", "you"}); }
bool determiner(const std::string& w) { return in(w, {"a", "an", "the", "this", "that"}); }
bool noun_marker(const std::string& w) {
  return in(w, {"a", "an", "the", "this", "that", "his", "her", "their", "its", "my", "your",
                "our", "some", "both", "several", "each", "every", "another", "other", "one"});
}
bool clause_word(const std::string& w) { return in(w, {"and", "then", "or", ",", "first"}); }
bool bare_trigger(const std::string& w) {
  return in(w, {"to", "can", "could", "will", "would", "shall", "should", "may", "might", "must",
                "do", "does", "did"});
}
bool ing_trigger(const std::string& w) {
  return in(w, {"is", "are", "was", "were", "be", "been", "being", "am", "while", "when",
                "before", "after", "by", "without", "keep", "keeps", "kept", "keeping", "start",
                "starts", "started", "starting", "begin", "begins", "began", "beginning", "stop",
                "stops", "stopped", "stopping", "continue", "continues", "continued",
                "continuing", "finish", "finishes", "finished", "finishing", "try", "tries",
                "tried", "trying", "spend", "spends", "spent", "spending"});
}
bool attaches_left(const std::string& w) {
  return in(w, {",", ".", "!", "?", ";", ":", "n't"}) || (!w.empty() && w[0] == '\'');
}

// Words that are never the bare verb of an untagged clause.
bool function_word(const std::string& w) {
  return noun_marker(w) || clause_word(w) || bare_trigger(w) || ing_trigger(w) ||
         ends_with(w, "ly") || in(w, {"also", "slowly", "quickly", "again", "just", "now"});
}

// Number of vowel groups, a rough syllable count.
int vowel_groups(const std::string& w) {
  int n = 0;
  bool prev = false;
  for (char c : w) {
    const bool v = is_vowel(c);
    if (v && !prev) ++n;
    prev = v;
  }
  return n;
}

enum class Subject { None, Singular, Other };

}  // namespace

std::string third_person_singular(const std::string& verb) {
  if (verb == "be") return "is";
  if (verb == "have") return "has";
  if (verb == "do") return "does";
  if (verb == "go") return "goes";
  if (verb.size() >= 2 && verb.back() == 'y' && !is_vowel(verb[verb.size() - 2]))
    return verb.substr(0, verb.size() - 1) + "ies";
  for (std::string_view s : {"s", "sh", "ch", "x", "z", "o"})
    if (ends_with(verb, s)) return verb + "es";
  return verb + "s";
}

std::string present_participle(const std::string& verb) {
  if (verb == "be") return "being";
  if (ends_with(verb, "ie")) return verb.substr(0, verb.size() - 2) + "ying";
  if (verb.size() >= 3 && verb.back() == 'e' && !ends_with(verb, "ee") && !ends_with(verb, "ye") &&
      !ends_with(verb, "oe"))
    return verb.substr(0, verb.size() - 1) + "ing";
  const std::size_t n = verb.size();
  if (n >= 3 && vowel_groups(verb) == 1 && !is_vowel(verb[n - 1]) && is_vowel(verb[n - 2]) &&
      !is_vowel(verb[n - 3]) && !in(std::string_view(&verb[n - 1], 1), {"w", "x", "y"}))
    return verb + verb.back() + "ing";
  return verb + "ing";
}

std::string detokenize(const std::vector<std::string>& words, const std::vector<std::string>& pos,
                       const DetokenizeOptions& options) {
  // Tags only count when there are some: a list of empty tags is untagged text.
  const bool tagged = std::any_of(pos.begin(), pos.end(), [](const std::string& t) { return !t.empty(); });
  std::vector<std::string> out;
  Subject subject = Subject::None;
  bool verb_slot = false;     // a clause verb may stand here
  bool after_subject = false;  // the previous word was the subject (untagged mode)
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string w = lower(words[i]);
    const std::string tag = tagged && i < pos.size() ? pos[i] : std::string();
    const std::string prev = i > 0 ? lower(words[i - 1]) : std::string();
    std::string word = words[i];
    const bool clause_start = i == 0 || determiner(prev) || clause_word(prev);
    if ((singular_subject(w) || other_subject(w)) && clause_start && tag != "VERB") {
      subject = singular_subject(w) ? Subject::Singular : Subject::Other;
      verb_slot = after_subject = true;
      out.push_back(word);
      continue;
    }
    const bool is_verb = tagged ? tag == "VERB" : (after_subject && !function_word(w));
    if (options.inflect && is_verb && !noun_marker(prev)) {
      if (bare_trigger(prev)) {
        // bare form
      } else if (ing_trigger(prev)) {
        word = present_participle(w);
      } else if (verb_slot && subject == Subject::Singular) {
        word = third_person_singular(w);
      }
    }
    after_subject = false;
    if (is_verb) verb_slot = false;
    else if (clause_word(w)) verb_slot = true;
    else if (tag != "ADV") verb_slot = false;  // adverbs keep the slot open ("slowly walk")
    out.push_back(word);
  }
  std::string s;
  for (const auto& w : out) {
    if (!s.empty() && !attaches_left(w)) s += ' ';
    s += w;
  }
  if (s.empty()) return s;
  if (options.capitalise) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  if (options.period && !in(std::string_view(&s.back(), 1), {".", "!", "?"})) s += '.';
  return s;
}

}  // namespace oad2d::language
