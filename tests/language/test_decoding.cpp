// Greedy and beam-search decoding on hand-made next-token distributions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <random>

#include "oad2d/core/error.hpp"
#include "oad2d/language/decoding.hpp"

namespace lang = oad2d::language;

namespace {

constexpr int kEos = 0;

using Dist = std::function<std::vector<float>(const std::vector<int>& prefix)>;

// A session over an explicit table: prefix → probabilities.
class TableSession : public lang::DecoderSession {
 public:
  explicit TableSession(Dist d) : dist_(std::move(d)) {}
  std::vector<float> start() override {
    rows_ = {{}};
    ++calls_;
    return log(dist_({}));
  }
  std::vector<std::vector<float>> step(const std::vector<int>& rows, const std::vector<int>& tokens) override {
    std::vector<std::vector<int>> next;
    std::vector<std::vector<float>> out;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      next.push_back(rows_.at(static_cast<std::size_t>(rows[i])));
      next.back().push_back(tokens[i]);
      out.push_back(log(dist_(next.back())));
    }
    rows_ = next;
    ++calls_;
    return out;
  }
  int calls() const { return calls_; }

 private:
  static std::vector<float> log(std::vector<float> p) {
    for (auto& x : p) x = std::log(x);
    return p;
  }
  Dist dist_;
  std::vector<std::vector<int>> rows_;
  int calls_ = 0;
};

Dist table(std::map<std::vector<int>, std::vector<float>> t, std::vector<float> otherwise) {
  return [t, otherwise](const std::vector<int>& prefix) {
    auto it = t.find(prefix);
    return it == t.end() ? otherwise : it->second;
  };
}

// Random but fixed distributions over `v` tokens for every prefix.
Dist random_table(std::uint64_t seed, int v) {
  return [seed, v](const std::vector<int>& prefix) {
    std::uint64_t h = seed;
    for (int t : prefix) h = h * 1000003u + static_cast<std::uint64_t>(t) + 1;
    std::mt19937_64 rng(h);
    std::vector<float> p(static_cast<std::size_t>(v));
    float sum = 0;
    for (auto& x : p) sum += (x = std::exp(3.0f * std::generate_canonical<float, 24>(rng)));
    for (auto& x : p) x /= sum;
    return p;
  };
}

double prob(const lang::Hypothesis& h) { return std::exp(h.log_prob); }

lang::DecodeOptions options(int beam, double alpha = 0, int max_len = 10) {
  lang::DecodeOptions o;
  o.eos = kEos;
  o.beam = beam;
  o.length_penalty = alpha;
  o.max_len = max_len;
  return o;
}

}  // namespace

TEST(Decoding, GreedyTakesTheArgmaxAndEndsWithEos) {
  TableSession s(table({{{}, {0.1f, 0.6f, 0.3f}}, {{1}, {0.2f, 0.1f, 0.7f}}, {{1, 2}, {0.8f, 0.1f, 0.1f}}},
                       {1.0f, 0.0f, 0.0f}));
  const auto h = lang::greedy_decode(s, options(1));
  EXPECT_EQ(h.tokens, (std::vector<int>{1, 2, kEos}));
  EXPECT_TRUE(h.finished);
  EXPECT_NEAR(prob(h), 0.6 * 0.7 * 0.8, 1e-6);
  EXPECT_EQ(h.score, h.log_prob);
}

TEST(Decoding, MaxLenStopsAnUnfinishedSentence) {
  TableSession s(table({}, {0.1f, 0.9f}));
  for (int beam : {1, 3}) {
    auto o = options(beam, 0, 4);
    const auto h = lang::decode(s, o);
    EXPECT_EQ(h.tokens, (std::vector<int>{1, 1, 1, 1})) << beam;
    EXPECT_FALSE(h.finished);
  }
}

TEST(Decoding, BannedTokensAndMinimumLength) {
  TableSession s(table({}, {0.5f, 0.3f, 0.2f}));
  auto o = options(1, 0, 5);
  o.banned = {1};
  o.min_len = 2;
  EXPECT_EQ(lang::greedy_decode(s, o).tokens, (std::vector<int>{2, 2, kEos}));
  o.beam = 2;
  EXPECT_EQ(lang::beam_search(s, o).front().tokens, (std::vector<int>{2, 2, kEos}));
}

TEST(Decoding, BeamWidthOneEqualsGreedy) {
  for (std::uint64_t seed = 1; seed <= 25; ++seed) {
    TableSession a(random_table(seed, 5)), b(random_table(seed, 5));
    const auto g = lang::greedy_decode(a, options(1, 0, 8));
    const auto beams = lang::beam_search(b, options(1, 0, 8));
    ASSERT_EQ(beams.size(), 1u);
    EXPECT_EQ(beams[0].tokens, g.tokens) << "seed " << seed;
    EXPECT_FLOAT_EQ(static_cast<float>(beams[0].log_prob), static_cast<float>(g.log_prob));
    EXPECT_EQ(beams[0].finished, g.finished);
  }
}

TEST(Decoding, BeamFindsAMoreProbableSentenceThanGreedy) {
  // Greedy commits to token 1 (0.6) and then can only end with 0.25; starting with 2 (0.4) ends
  // with 0.9: P(2, eos) = 0.36 > P(1, eos) = 0.15.
  const auto t = table({{{}, {0.0f + 1e-9f, 0.6f, 0.4f - 1e-9f, 1e-9f}},
                        {{1}, {0.25f, 0.25f, 0.25f, 0.25f}},
                        {{2}, {0.9f, 0.05f, 0.03f, 0.02f}}},
                       {0.97f, 0.01f, 0.01f, 0.01f});
  TableSession g(t), b(t);
  const auto greedy = lang::greedy_decode(g, options(1));
  EXPECT_EQ(greedy.tokens, (std::vector<int>{1, kEos}));
  const auto beams = lang::beam_search(b, options(2));
  ASSERT_FALSE(beams.empty());
  EXPECT_EQ(beams[0].tokens, (std::vector<int>{2, kEos}));
  EXPECT_NEAR(prob(beams[0]), 0.36, 1e-6);
  EXPECT_GT(beams[0].log_prob, greedy.log_prob);
  EXPECT_LE(beams.size(), 2u);
  for (std::size_t i = 1; i < beams.size(); ++i) EXPECT_GE(beams[i - 1].score, beams[i].score);
}

TEST(Decoding, LengthPenaltyFavoursLongerSentences) {
  // Short: (1, eos) with P = 0.5 · 0.6 = 0.30. Long: (2, 3, 3, 3, eos) with
  // P = 0.5 · 0.85³ · 0.8142 ≈ 0.25. Raw log-probability prefers the short one; GNMT with
  // α = 1 divides by (5+n)/6 and prefers the long one.
  const std::vector<float> three = {0.05f, 0.05f, 0.05f, 0.85f};
  const float e = 0.5f / (0.85f * 0.85f * 0.85f);
  const auto t = table({{{}, {1e-6f, 0.5f, 0.5f - 2e-6f, 1e-6f}},
                        {{1}, {0.6f, 0.4f / 3, 0.4f / 3, 0.4f / 3}},
                        {{2}, three},
                        {{2, 3}, three},
                        {{2, 3, 3}, three},
                        {{2, 3, 3, 3}, {e, (1 - e) / 3, (1 - e) / 3, (1 - e) / 3}}},
                       {0.97f, 0.01f, 0.01f, 0.01f});
  TableSession s0(t), s1(t);
  const auto raw = lang::beam_search(s0, options(4, 0.0)).front();
  EXPECT_EQ(raw.tokens, (std::vector<int>{1, kEos}));
  const auto penalised = lang::beam_search(s1, options(4, 1.0)).front();
  EXPECT_EQ(penalised.tokens, (std::vector<int>{2, 3, 3, 3, kEos}));
  EXPECT_NEAR(prob(penalised), 0.25, 1e-5);
  EXPECT_NEAR(penalised.score, penalised.log_prob / (10.0 / 6.0), 1e-9);
  EXPECT_DOUBLE_EQ(lang::gnmt_length_penalty(5, 1.0), 10.0 / 6.0);
  EXPECT_DOUBLE_EQ(lang::gnmt_length_penalty(7, 0.0), 1.0);
}

TEST(Decoding, BeamResultsAreEosTerminatedAndSorted) {
  for (std::uint64_t seed = 100; seed < 110; ++seed) {
    TableSession s(random_table(seed, 4));
    const auto beams = lang::beam_search(s, options(3, 0.6, 30));
    ASSERT_FALSE(beams.empty());
    for (std::size_t i = 0; i < beams.size(); ++i) {
      if (beams[i].finished) EXPECT_EQ(beams[i].tokens.back(), kEos);
      const auto n = static_cast<int>(std::count(beams[i].tokens.begin(), beams[i].tokens.end(), kEos));
      EXPECT_LE(n, 1);
      if (i > 0) EXPECT_GE(beams[i - 1].score, beams[i].score);
    }
  }
}

TEST(Decoding, BadOptionsAreUsageErrors) {
  TableSession s(table({}, {1.0f}));
  EXPECT_THROW(lang::beam_search(s, options(0)), oad2d::UsageError);
  EXPECT_THROW(lang::greedy_decode(s, options(1, 0, 0)), oad2d::UsageError);
  EXPECT_THROW(lang::beam_search(s, options(2, -1.0)), oad2d::UsageError);
  auto o = options(1, 0, 3);
  o.min_len = 3;
  EXPECT_THROW(lang::greedy_decode(s, o), oad2d::UsageError);
}
