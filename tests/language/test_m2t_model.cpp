// The motion-to-text transformer: config, inputs, causal mask, cached decoding, model file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/language/m2t_model.hpp"
#include "support/test_support.hpp"

namespace lang = oad2d::language;

namespace {

lang::Vocabulary tiny_vocab() {
  std::vector<lang::TaggedWords> caps = {
      lang::split_tagged_tokens({"a/DET", "person/NOUN", "walk/VERB", "forward/ADV"}),
      lang::split_tagged_tokens({"a/DET", "man/NOUN", "jump/VERB"}),
      lang::split_tagged_tokens({"someone/PRON", "wave/VERB", "both/DET", "hand/NOUN"})};
  return lang::Vocabulary::build(caps);
}

lang::M2TConfig tiny_config() {
  lang::M2TConfig c;
  c.motion_codes = 16;
  c.d_model = 32;
  c.heads = 4;
  c.encoder_layers = 2;
  c.decoder_layers = 2;
  c.ffn = 48;
  c.dropout = 0.1;
  c.max_motion_len = 20;
  c.max_text_len = 12;
  return c;
}

float max_abs_diff(const std::vector<float>& a, const std::vector<float>& b, std::size_t n) {
  float m = 0;
  for (std::size_t i = 0; i < n; ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

}  // namespace

TEST(M2TConfig, JsonRoundTripAndValidation) {
  auto c = tiny_config();
  c.vocab_size = 20;
  c.word_dim = 7;
  c.norm_first = false;
  const auto back = lang::M2TConfig::from_json(c.to_json(), "cfg");
  EXPECT_EQ(back.to_json(), c.to_json());
  EXPECT_EQ(back.motion_pad(), 16);
  EXPECT_EQ(back.motion_sos(), 17);
  EXPECT_EQ(back.motion_eos(), 18);
  EXPECT_EQ(back.word_width(), 7);

  auto bad = c.to_json();
  bad["heads"] = 5;  // 32 is not a multiple
  EXPECT_THROW(lang::M2TConfig::from_json(bad, "cfg"), oad2d::InputError);
  bad = c.to_json();
  bad["d_model"] = "wide";
  EXPECT_THROW(lang::M2TConfig::from_json(bad, "cfg"), oad2d::InputError);
  auto u = tiny_config();
  u.vocab_size = 20;
  u.dropout = 1.0;
  EXPECT_THROW(u.validate(), oad2d::UsageError);
  // The paper defaults.
  const lang::M2TConfig paper;
  EXPECT_EQ(paper.d_model, 512);
  EXPECT_EQ(paper.heads, 8);
  EXPECT_EQ(paper.encoder_layers, 4);
  EXPECT_EQ(paper.decoder_layers, 4);
  EXPECT_EQ(paper.ffn, 2048);
  EXPECT_DOUBLE_EQ(paper.dropout, 0.1);
}

TEST(M2TModel, MotionInputIsWrappedAndTruncated) {
  const lang::M2TModel m(tiny_config(), tiny_vocab(), 1);
  EXPECT_EQ(m.config().vocab_size, tiny_vocab().size());
  EXPECT_EQ(m.motion_input({3, 4}), (std::vector<int>{17, 3, 4, 18}));
  EXPECT_EQ(m.motion_input({}), (std::vector<int>{17, 18}));
  std::vector<int> long_codes(50, 5);
  const auto in = m.motion_input(long_codes);
  EXPECT_EQ(in.size(), 20u);
  EXPECT_EQ(in.front(), 17);
  EXPECT_EQ(in.back(), 18);
  EXPECT_THROW(m.motion_input({16}), oad2d::UsageError);
  EXPECT_THROW(m.motion_input({-1}), oad2d::UsageError);
}

TEST(M2TModel, FutureWordsDoNotChangeEarlierLogits) {
  const lang::M2TModel m(tiny_config(), tiny_vocab(), 2);
  const int v = m.config().vocab_size;
  const std::vector<int> codes = {1, 5, 9, 2};
  const auto a = m.logits(codes, {1, 4, 5, 6, 7});
  const auto b = m.logits(codes, {1, 4, 9, 10, 11});
  ASSERT_EQ(a.size(), static_cast<std::size_t>(5 * v));
  // Positions 0 and 1 see only <sos> and word 4 in both.
  EXPECT_LE(max_abs_diff(a, b, 2 * static_cast<std::size_t>(v)), 1e-6f);
  // Position 2 sees the differing word: its logits must change (the test can fail).
  float diff2 = 0;
  for (int i = 2 * v; i < 3 * v; ++i) diff2 = std::max(diff2, std::abs(a[i] - b[i]));
  EXPECT_GT(diff2, 1e-4f);
  // A shorter prefix gives the same logits for the positions it has.
  const auto c = m.logits(codes, {1, 4});
  EXPECT_LE(max_abs_diff(a, c, 2 * static_cast<std::size_t>(v)), 1e-5f);
  // The motion matters.
  const auto d = m.logits({7, 7, 7}, {1, 4});
  EXPECT_GT(max_abs_diff(c, d, 2 * static_cast<std::size_t>(v)), 1e-4f);
  EXPECT_THROW(m.logits(codes, {}), oad2d::UsageError);
  EXPECT_THROW(m.logits(codes, {1, 999}), oad2d::UsageError);
}

TEST(M2TModel, CachedSessionMatchesRecomputationAndBatchMatchesSingle) {
  for (bool norm_first : {true, false}) {
    auto cfg = tiny_config();
    cfg.norm_first = norm_first;
    const lang::M2TModel m(cfg, tiny_vocab(), 3);
    const std::vector<int> codes = {2, 3, 4, 5, 6};
    auto cached = m.session(codes);
    auto plain = m.uncached_session(codes);
    auto a = cached->start();
    auto b = plain->start();
    EXPECT_LE(max_abs_diff(a, b, a.size()), 1e-5f);
    // Two hypotheses, then a reorder that duplicates row 1 and drops row 0.
    auto a2 = cached->step({0, 0}, {4, 5});
    auto b2 = plain->step({0, 0}, {4, 5});
    auto a3 = cached->step({1, 1, 0}, {6, 7, 8});
    auto b3 = plain->step({1, 1, 0}, {6, 7, 8});
    ASSERT_EQ(a3.size(), 3u);
    for (std::size_t r = 0; r < 3; ++r) EXPECT_LE(max_abs_diff(a3[r], b3[r], a3[r].size()), 1e-5f) << r;
    // Log-probabilities: each row sums to one.
    double sum = 0;
    for (float x : a3[0]) sum += std::exp(x);
    EXPECT_NEAR(sum, 1.0, 1e-5);

    // Greedy, single vs padded batch of different lengths.
    auto o = m.default_decode_options();
    o.max_len = 8;
    const std::vector<std::vector<int>> many = {{1, 2, 3}, {4}, {5, 6, 7, 8, 9, 10, 11}};
    const auto batch = m.greedy_batch(many, o);
    ASSERT_EQ(batch.size(), many.size());
    for (std::size_t i = 0; i < many.size(); ++i) EXPECT_EQ(batch[i], m.describe(many[i], o).tokens) << i;
  }
}

TEST(M2TModel, DecodingNeverEmitsBannedSpecials) {
  const lang::M2TModel m(tiny_config(), tiny_vocab(), 4);
  auto o = m.default_decode_options();
  EXPECT_EQ(o.max_len, 12);
  for (int beam : {1, 3}) {
    o.beam = beam;
    const auto h = m.describe({1, 2, 3}, o);
    ASSERT_FALSE(h.tokens.empty());
    EXPECT_LE(h.tokens.size(), 12u);
    for (int t : h.tokens) {
      EXPECT_NE(t, lang::Vocabulary::kPad);
      EXPECT_NE(t, lang::Vocabulary::kSos);
      EXPECT_NE(t, lang::Vocabulary::kUnk);
    }
    if (h.finished) EXPECT_EQ(h.tokens.back(), lang::Vocabulary::kEos);
  }
  o.max_len = 13;
  EXPECT_THROW(m.describe({1}, o), oad2d::UsageError);
}

TEST(M2TModel, SaveLoadIsBitForBit) {
  oad2d::test::TempDir dir;
  auto cfg = tiny_config();
  cfg.word_dim = 6;  // exercises the projection
  lang::M2TModel m(cfg, tiny_vocab(), 5);
  const auto info = m.save(dir.file("model.pt"), {{"seed", 5}});
  const auto back = lang::M2TModel::load(dir.file("model.pt"), &info);
  EXPECT_EQ(back.config().to_json(), m.config().to_json());
  EXPECT_TRUE(back.vocabulary() == m.vocabulary());
  EXPECT_EQ(back.file_info().value("seed", 0), 5);
  const auto p = m.flat_parameters(), q = back.flat_parameters();
  ASSERT_EQ(p.size(), q.size());
  EXPECT_EQ(std::memcmp(p.data(), q.data(), p.size() * sizeof(float)), 0);
  EXPECT_EQ(m.logits({1, 2}, {1, 4, 5}), back.logits({1, 2}, {1, 4, 5}));
  // Saving the loaded model reproduces the file byte for byte.
  const auto again = back.save(dir.file("again.pt"), {{"seed", 5}});
  EXPECT_EQ(again.bytes, info.bytes);
  EXPECT_EQ(again.crc32, info.crc32);
  EXPECT_EQ(oad2d::read_file(dir.file("model.pt")), oad2d::read_file(dir.file("again.pt")));
}

TEST(M2TModel, BadModelFilesAreInputErrors) {
  oad2d::test::TempDir dir;
  oad2d::test::write_text(dir.file("junk.pt"), "this is not a torch archive");
  EXPECT_THROW(lang::M2TModel::load(dir.file("junk.pt")), oad2d::InputError);
  EXPECT_THROW(lang::M2TModel::load(dir.file("missing.pt")), oad2d::InputError);
  lang::M2TModel m(tiny_config(), tiny_vocab(), 6);
  const auto info = m.save(dir.file("model.pt"));
  // Truncated file.
  const std::string bytes = oad2d::read_file(dir.file("model.pt"));
  oad2d::write_file_atomic(dir.file("cut.pt"), bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(lang::M2TModel::load(dir.file("cut.pt")), oad2d::InputError);
  // A recorded size/CRC that does not match.
  auto wrong = info;
  wrong.crc32 ^= 1;
  EXPECT_THROW(lang::M2TModel::load(dir.file("model.pt"), &wrong), oad2d::InputError);
}

TEST(M2TModel, WordEmbeddingsCanBeSetAndFrozen) {
  auto cfg = tiny_config();
  cfg.word_dim = 3;
  lang::M2TModel m(cfg, tiny_vocab(), 7);
  std::vector<float> e(static_cast<std::size_t>(m.config().vocab_size) * 3, 0.5f);
  const auto before = m.logits({1}, {1});
  m.set_word_embeddings(e, true);
  EXPECT_TRUE(m.config().freeze_word_embeddings);
  EXPECT_NE(m.logits({1}, {1}), before);
  e.pop_back();
  EXPECT_THROW(m.set_word_embeddings(e, false), oad2d::UsageError);
}
