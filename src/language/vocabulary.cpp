// Vocabulary building, encoding and its JSON file (contract in vocabulary.hpp).
#include "oad2d/language/vocabulary.hpp"

#include <algorithm>
#include <map>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/language/caption_tokenize.hpp"

namespace oad2d::language {

namespace {

const char* const kSpecialWords[Vocabulary::kNumSpecials] = {"<pad>", "<sos>", "<eos>", "<unk>"};

// Most frequent tag of a word; ties go to the smaller string so the choice is stable.
std::string majority_tag(const std::map<std::string, std::int64_t>& tags) {
  std::string best;
  std::int64_t best_count = -1;
  for (const auto& [tag, n] : tags) {
    if (n > best_count) best = tag, best_count = n;  // std::map iterates in byte order
  }
  return best;
}

}  // namespace

std::pair<std::string, std::string> split_word_pos(const std::string& token) {
  const auto slash = token.rfind('/');
  if (slash == std::string::npos) return {token, ""};
  return {token.substr(0, slash), token.substr(slash + 1)};
}

TaggedWords split_tagged_tokens(const std::vector<std::string>& tokens) {
  TaggedWords out;
  for (const auto& t : tokens) {
    auto [word, tag] = split_word_pos(t);
    if (word.empty()) continue;
    out.words.push_back(std::move(word));
    out.pos.push_back(std::move(tag));
  }
  return out;
}

TaggedWords caption_words(const std::string& text, const std::vector<std::string>& tokens) {
  TaggedWords out = split_tagged_tokens(tokens);
  if (!out.words.empty()) return out;
  out.words = tokenize_caption(text);
  out.pos.assign(out.words.size(), "");
  return out;
}

Vocabulary::Vocabulary() {
  for (int i = 0; i < kNumSpecials; ++i) add(kSpecialWords[i], "", 0);
}

void Vocabulary::add(const std::string& word, const std::string& pos, std::int64_t count) {
  index_.emplace(word, static_cast<int>(words_.size()));
  words_.push_back(word);
  pos_.push_back(pos);
  counts_.push_back(count);
}

Vocabulary Vocabulary::build(const std::vector<TaggedWords>& captions, const VocabularyParams& p) {
  if (p.min_freq < 1) throw UsageError("vocabulary: min_freq must be >= 1");
  if (p.max_size != 0 && p.max_size <= kNumSpecials)
    throw UsageError("vocabulary: max_size must exceed the 4 special tokens");
  std::map<std::string, std::int64_t> freq;
  std::map<std::string, std::map<std::string, std::int64_t>> tags;
  for (const auto& c : captions) {
    for (std::size_t i = 0; i < c.words.size(); ++i) {
      ++freq[c.words[i]];
      const std::string& tag = i < c.pos.size() ? c.pos[i] : std::string();
      if (!tag.empty()) ++tags[c.words[i]][tag];
    }
  }
  std::vector<std::pair<std::string, std::int64_t>> order(freq.begin(), freq.end());
  // Stable sort of a byte-ordered list by falling count: ties stay in byte order.
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  Vocabulary v;
  v.min_freq_ = p.min_freq;
  for (const auto& [word, n] : order) {
    if (n < p.min_freq) break;
    if (p.max_size != 0 && v.size() >= p.max_size) break;
    if (v.contains(word)) continue;  // a caption spelling a special literally
    auto t = tags.find(word);
    v.add(word, t == tags.end() ? "" : majority_tag(t->second), n);
  }
  return v;
}

int Vocabulary::id(const std::string& word) const {
  auto it = index_.find(word);
  return it == index_.end() ? kUnk : it->second;
}

const std::string& Vocabulary::word(int id) const {
  if (id < 0 || id >= size())
    throw UsageError("vocabulary: id " + std::to_string(id) + " out of range [0, " +
                     std::to_string(size()) + ")");
  return words_[static_cast<std::size_t>(id)];
}

const std::string& Vocabulary::pos(int id) const {
  word(id);  // range check
  return pos_[static_cast<std::size_t>(id)];
}

std::int64_t Vocabulary::count(int id) const {
  word(id);
  return counts_[static_cast<std::size_t>(id)];
}

std::vector<int> Vocabulary::encode(const std::vector<std::string>& words) const {
  std::vector<int> ids;
  ids.reserve(words.size());
  for (const auto& w : words) ids.push_back(id(w));
  return ids;
}

std::vector<std::string> Vocabulary::decode(const std::vector<int>& ids) const {
  std::vector<std::string> out;
  for (int i : ids) {
    if (i == kEos) break;
    if (i == kPad || i == kSos) continue;
    out.push_back(word(i));
  }
  return out;
}

std::vector<std::string> Vocabulary::decode_pos(const std::vector<int>& ids) const {
  std::vector<std::string> out;
  for (int i : ids) {
    if (i == kEos) break;
    if (i == kPad || i == kSos) continue;
    out.push_back(pos(i));
  }
  return out;
}

nlohmann::json Vocabulary::to_json() const {
  return {{"format", "oad2d-vocabulary"}, {"version", 1}, {"words", words_},
          {"pos", pos_},                  {"counts", counts_}, {"min_freq", min_freq_}};
}

Vocabulary Vocabulary::from_json(const nlohmann::json& j, const std::string& name) {
  auto fail = [&](const std::string& what) { return InputError(name, "vocabulary: " + what); };
  if (!j.is_object() || j.value("format", "") != "oad2d-vocabulary")
    throw fail("not an oad2d vocabulary (\"format\" must be \"oad2d-vocabulary\")");
  if (j.value("version", 0) != 1) throw fail("unsupported version (expected 1)");
  for (const char* key : {"words", "pos", "counts"})
    if (!j.contains(key) || !j[key].is_array()) throw fail(std::string("missing list \"") + key + "\"");
  const auto& words = j["words"];
  const auto& pos = j["pos"];
  const auto& counts = j["counts"];
  if (pos.size() != words.size() || counts.size() != words.size())
    throw fail("\"words\", \"pos\" and \"counts\" differ in length");
  if (words.size() < kNumSpecials) throw fail("fewer entries than the 4 specials");
  Vocabulary v;
  v.words_.clear(), v.pos_.clear(), v.counts_.clear(), v.index_.clear();
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (!words[i].is_string() || !pos[i].is_string() || !counts[i].is_number_integer())
      throw fail("entry " + std::to_string(i) + " has the wrong type");
    const std::string w = words[i].get<std::string>();
    if (i < kNumSpecials && w != kSpecialWords[i])
      throw fail("entry " + std::to_string(i) + " must be " + kSpecialWords[i]);
    if (w.empty()) throw fail("entry " + std::to_string(i) + " is empty");
    if (v.contains(w)) throw fail("duplicate word \"" + w + "\"");
    v.add(w, pos[i].get<std::string>(), counts[i].get<std::int64_t>());
  }
  v.min_freq_ = j.value("min_freq", 1);
  return v;
}

void Vocabulary::save(const std::string& path) const { write_file_atomic(path, to_json().dump(1) + "\n"); }

Vocabulary Vocabulary::load(const std::string& path) {
  const std::string text = read_file(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, std::string("vocabulary: not JSON: ") + e.what());
  }
  return from_json(j, path);
}

}  // namespace oad2d::language
