#pragma once
// Word vocabulary of the motion-to-text model (TM2T-style): word ↔ id for the lemmatised
// caption tokens, with four specials at fixed ids
//   0 <pad>   padding of batched sequences (never predicted)
//   1 <sos>   start of a sentence (decoder input only)
//   2 <eos>   end of a sentence
//   3 <unk>   any word not in the vocabulary
// followed by the words in order of falling frequency (ties: byte order), so a build from the
// same captions always gives the same ids.
//
// Words come from HumanML3D's token field ("walk/VERB forward/ADV", datasets::Caption::tokens):
// the part before the last '/' is the word (nouns and verbs are lemmas there), the part after
// it the coarse POS tag. The vocabulary keeps each word's most frequent tag (ties: byte order)
// for detokenize() (inflecting verbs); captions without a token field fall back to
// tokenize_caption() of the raw text, with no tags.
//
// File format (vocab.json, also embedded in the model checkpoint):
//   {"format": "oad2d-vocabulary", "version": 1,
//    "words": ["<pad>", "<sos>", "<eos>", "<unk>", "a", ...],   // index = id
//    "pos":   ["", "", "", "", "DET", ...],                     // same length
//    "counts": [0, 0, 0, 0, 5123, ...],                         // training-caption frequency
//    "min_freq": 1}
// Malformed files → InputError naming the file and what is wrong.
//
//   oad2d::language::VocabularyParams params;
//   params.min_freq = 2;
//   auto vocab = oad2d::language::Vocabulary::build(captions, params);  // captions: TaggedWords
//   std::vector<int> ids = vocab.encode({"a", "person", "walk"});   // no specials added
//   std::vector<std::string> words = vocab.decode(ids);            // stops at <eos>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace oad2d::language {

struct VocabularyParams {
  int min_freq = 1;          // words seen fewer times become <unk>
  std::int64_t max_size = 0;  // 0 = no limit; otherwise at most this many ids, specials included
};

// "walk/VERB" → {"walk", "VERB"}; "walk" → {"walk", ""}; "a/b/NOUN" → {"a/b", "NOUN"}.
std::pair<std::string, std::string> split_word_pos(const std::string& token);

// One tagged token list ("word/POS" entries) → {words, tags}; entries whose word is empty are
// dropped.
struct TaggedWords {
  std::vector<std::string> words, pos;
};
TaggedWords split_tagged_tokens(const std::vector<std::string>& tokens);

// The words of one caption: from its token field when present, else tokenize_caption(text).
TaggedWords caption_words(const std::string& text, const std::vector<std::string>& tokens);

class Vocabulary {
 public:
  static constexpr int kPad = 0, kSos = 1, kEos = 2, kUnk = 3, kNumSpecials = 4;

  Vocabulary();  // the specials only

  // From the (word, tag) lists of the training captions.
  static Vocabulary build(const std::vector<TaggedWords>& captions, const VocabularyParams& p = {});

  int size() const { return static_cast<int>(words_.size()); }
  bool contains(const std::string& word) const { return index_.count(word) != 0; }
  int id(const std::string& word) const;            // kUnk when absent
  const std::string& word(int id) const;            // UsageError when out of range
  const std::string& pos(int id) const;             // "" for specials / untagged words
  std::int64_t count(int id) const;                 // training frequency (0 for specials)
  static bool is_special(int id) { return id >= 0 && id < kNumSpecials; }

  // Words → ids (unknown → kUnk); no <sos>/<eos> added.
  std::vector<int> encode(const std::vector<std::string>& words) const;
  // Ids → words up to the first <eos>; <pad> and <sos> are skipped, <unk> kept as "<unk>".
  std::vector<std::string> decode(const std::vector<int>& ids) const;
  // Tags of decode(ids), same length.
  std::vector<std::string> decode_pos(const std::vector<int>& ids) const;

  nlohmann::json to_json() const;
  // `name` is used in error messages (a file path).
  static Vocabulary from_json(const nlohmann::json& j, const std::string& name);
  void save(const std::string& path) const;  // atomic
  static Vocabulary load(const std::string& path);

  int min_freq() const { return min_freq_; }
  bool operator==(const Vocabulary& o) const {
    return words_ == o.words_ && pos_ == o.pos_ && counts_ == o.counts_;
  }

 private:
  void add(const std::string& word, const std::string& pos, std::int64_t count);

  std::vector<std::string> words_, pos_;
  std::vector<std::int64_t> counts_;
  std::unordered_map<std::string, int> index_;
  int min_freq_ = 1;
};

}  // namespace oad2d::language
