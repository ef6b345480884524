#pragma once
// A fresh, untrained M2T model whose vocabulary is mostly rising lemmas ("rise", "stand", "get",
// "jump") and a few others: whatever motion it is given, some seeds make it say a rising word,
// which puts the describer's direction guard to work (language/describer.hpp). Its codebook
// size (32) matches make_tiny_corpus_and_vqvae's VQ-VAE. Header-only: only suites that link
// the language module include it.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "oad2d/language/m2t_model.hpp"
#include "oad2d/language/vocabulary.hpp"

namespace oad2d::test {

// Writes DIR/model.pt; returns DIR.
inline std::string save_rising_m2t(const std::string& dir, std::uint64_t seed) {
  namespace lang = oad2d::language;
  const std::vector<lang::TaggedWords> caps = {
      lang::split_tagged_tokens({"a/DET", "person/NOUN", "rise/VERB", "stand/VERB", "up/ADP"}),
      lang::split_tagged_tokens({"a/DET", "person/NOUN", "get/VERB", "jump/VERB", "sit/VERB", "down/ADP"})};
  const auto vocab = lang::Vocabulary::build(caps);
  lang::M2TConfig c;
  c.motion_codes = 32;
  c.d_model = 32;
  c.heads = 4;
  c.encoder_layers = c.decoder_layers = 1;
  c.ffn = 48;
  c.max_motion_len = 64;
  c.max_text_len = 8;
  c.vocab_size = vocab.size();
  std::filesystem::create_directories(dir);
  lang::M2TModel(c, vocab, seed).save(dir + "/model.pt", {{"seed", seed}});
  return dir;
}

}  // namespace oad2d::test
