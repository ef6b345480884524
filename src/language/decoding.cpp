// Greedy and beam-search decoding over a DecoderSession (contract in decoding.hpp).
#include "oad2d/language/decoding.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "oad2d/core/error.hpp"

namespace oad2d::language {

namespace {

constexpr float kNegInf = -std::numeric_limits<float>::infinity();

void check_options(const DecodeOptions& o) {
  if (o.max_len < 1) throw UsageError("decode: max_len must be >= 1");
  if (o.beam < 1) throw UsageError("decode: beam width must be >= 1");
  if (!(o.length_penalty >= 0) || !std::isfinite(o.length_penalty))
    throw UsageError("decode: length penalty must be a finite number >= 0");
  if (o.min_len < 0 || o.min_len >= o.max_len)
    throw UsageError("decode: min_len must be in [0, max_len)");
}

// Bans applied in place; `generated` = tokens already in the prefix.
void mask_row(std::vector<float>& logp, const DecodeOptions& o, int generated) {
  for (int b : o.banned)
    if (b >= 0 && b < static_cast<int>(logp.size())) logp[static_cast<std::size_t>(b)] = kNegInf;
  if (generated < o.min_len && o.eos >= 0 && o.eos < static_cast<int>(logp.size()))
    logp[static_cast<std::size_t>(o.eos)] = kNegInf;
}

int argmax(const std::vector<float>& v) {
  if (v.empty()) throw Error("decode: the model returned an empty distribution");
  return static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());  // first max
}

struct Candidate {
  double log_prob;
  int parent;
  int token;
};

}  // namespace

double gnmt_length_penalty(int length, double alpha) {
  return std::pow((5.0 + length) / 6.0, alpha);
}

Hypothesis greedy_decode(DecoderSession& session, const DecodeOptions& o) {
  check_options(o);
  Hypothesis h;
  std::vector<float> logp = session.start();
  while (true) {
    mask_row(logp, o, static_cast<int>(h.tokens.size()));
    const int t = argmax(logp);
    if (logp[static_cast<std::size_t>(t)] == kNegInf) break;  // everything banned
    h.tokens.push_back(t);
    h.log_prob += logp[static_cast<std::size_t>(t)];
    if (t == o.eos) {
      h.finished = true;
      break;
    }
    if (static_cast<int>(h.tokens.size()) >= o.max_len) break;
    logp = session.step({0}, {t}).at(0);
  }
  h.score = h.log_prob / gnmt_length_penalty(static_cast<int>(h.tokens.size()), o.length_penalty);
  return h;
}

std::vector<Hypothesis> beam_search(DecoderSession& session, const DecodeOptions& o) {
  check_options(o);
  const double alpha = o.length_penalty;
  const double best_lp = gnmt_length_penalty(o.max_len, alpha);
  std::vector<Hypothesis> live(1), finished;
  std::vector<std::vector<float>> dist = {session.start()};

  auto kth_finished_score = [&]() {
    std::vector<double> s;
    for (const auto& h : finished) s.push_back(h.score);
    std::nth_element(s.begin(), s.begin() + (o.beam - 1), s.end(), std::greater<double>());
    return s[static_cast<std::size_t>(o.beam - 1)];
  };

  for (int len = 1;; ++len) {
    std::vector<Candidate> cands;
    for (std::size_t r = 0; r < live.size(); ++r) {
      mask_row(dist[r], o, len - 1);
      for (std::size_t t = 0; t < dist[r].size(); ++t)
        if (dist[r][t] != kNegInf)
          cands.push_back({live[r].log_prob + dist[r][t], static_cast<int>(r), static_cast<int>(t)});
    }
    // Rank: higher log-probability first; ties → earlier hypothesis, then smaller token.
    std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
      if (a.log_prob != b.log_prob) return a.log_prob > b.log_prob;
      if (a.parent != b.parent) return a.parent < b.parent;
      return a.token < b.token;
    });
    std::vector<Hypothesis> next;
    std::vector<int> rows, tokens;
    for (std::size_t rank = 0; rank < cands.size() && static_cast<int>(next.size()) < o.beam; ++rank) {
      const Candidate& c = cands[rank];
      Hypothesis h = live[static_cast<std::size_t>(c.parent)];
      h.tokens.push_back(c.token);
      h.log_prob = c.log_prob;
      if (c.token == o.eos) {
        if (static_cast<int>(rank) < o.beam) {
          h.finished = true;
          h.score = h.log_prob / gnmt_length_penalty(len, alpha);
          finished.push_back(std::move(h));
        }
        continue;
      }
      next.push_back(std::move(h));
      rows.push_back(c.parent);
      tokens.push_back(c.token);
    }
    live = std::move(next);
    if (live.empty()) break;
    if (len >= o.max_len) {  // out of room: the live ones count as (unfinished) results
      for (auto& h : live) {
        h.score = h.log_prob / gnmt_length_penalty(len, alpha);
        finished.push_back(std::move(h));
      }
      break;
    }
    if (static_cast<int>(finished.size()) >= o.beam) {
      // The best any live hypothesis can still reach (see decoding.hpp).
      const double bound = live.front().log_prob / best_lp;
      if (bound <= kth_finished_score()) break;
    }
    dist = session.step(rows, tokens);
    if (dist.size() != live.size()) throw Error("decode: the model returned the wrong number of rows");
  }
  std::stable_sort(finished.begin(), finished.end(),
                   [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
  if (static_cast<int>(finished.size()) > o.beam) finished.resize(static_cast<std::size_t>(o.beam));
  return finished;
}

Hypothesis decode(DecoderSession& session, const DecodeOptions& o) {
  if (o.beam == 1 && o.length_penalty == 0) return greedy_decode(session, o);
  auto all = beam_search(session, o);
  if (all.empty()) return {};
  return all.front();
}

}  // namespace oad2d::language
