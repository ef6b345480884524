#pragma once
// Greedy and beam-search decoding of a left-to-right sequence model, torch-free: the model is
// reached through DecoderSession, so the search can be tested on hand-made distributions and
// the transformer can keep its key/value cache between steps.
//
// Contract of a DecoderSession (one source sequence, several hypotheses "rows"):
//   start()            → the log-probabilities of the first token for ONE row (the prefix is
//                        <sos>); the session then holds one row.
//   step(rows, tokens) → rows[i] names the row whose prefix is extended by tokens[i]; the
//                        session drops every row not named, duplicates rows named twice, and
//                        returns, for each new row i (in that order), the log-probabilities
//                        (vocabulary size V floats) of the next token after its prefix.
// Log-probabilities are natural-log softmax outputs (each row sums to 1 in probability).
//
// greedy_decode: argmax each step (ties → the smaller id) until eos or max_len tokens.
//
// beam_search (width B, GNMT length penalty with α = length_penalty):
//   * live hypotheses are ranked by their summed log-probability; each step expands every live
//     hypothesis by every token and ranks the candidates (ties → earlier hypothesis, then
//     smaller token id); an eos candidate among the first B ranks becomes finished, and the
//     best B candidates that do not end in eos form the next beam (so the beam stays B wide);
//   * a finished hypothesis of n tokens (eos included) scores
//         log P / lp(n),   lp(n) = ((5 + n) / 6)^α       (Wu et al. 2016, GNMT, Eq. 14)
//     so α = 0 compares raw log-probabilities and larger α favours longer sentences;
//     TM2T ranks by raw log-probability, i.e. α = 0;
//   * the search stops when B hypotheses are finished and no live one can still beat the
//     B-th best: a live hypothesis's score can at most reach logP / lp(max_len) when α ≥ 0
//     (log-probabilities only fall, lp only grows), so the stop is exact, not heuristic;
//   * at max_len, live hypotheses are scored as if finished (finished = false in the result);
//   * with B = 1 and α = 0 this is exactly greedy_decode.
// Results best first; tokens exclude <sos> and include the final eos when finished.
//
//   DecodeOptions o; o.beam = 4; o.length_penalty = 0.6;
//   auto best = beam_search(session, o).front();
#include <vector>

namespace oad2d::language {

class DecoderSession {
 public:
  virtual ~DecoderSession() = default;
  virtual std::vector<float> start() = 0;
  virtual std::vector<std::vector<float>> step(const std::vector<int>& rows,
                                               const std::vector<int>& tokens) = 0;
};

struct DecodeOptions {
  int max_len = 40;            // tokens generated, eos included
  int eos = 2;                 // id that ends a sentence
  int beam = 1;                // 1 = greedy
  double length_penalty = 0;   // GNMT α (≥ 0)
  int min_len = 1;             // tokens before eos may be generated
  std::vector<int> banned;     // ids never generated (e.g. <pad>, <sos>, <unk>)
};

struct Hypothesis {
  std::vector<int> tokens;  // without <sos>; ends with eos when finished
  double log_prob = 0;      // summed natural-log probability
  double score = 0;         // log_prob / lp(tokens.size())
  bool finished = false;
};

double gnmt_length_penalty(int length, double alpha);

Hypothesis greedy_decode(DecoderSession& session, const DecodeOptions& options);
// options.beam ≥ 1; returns up to `beam` hypotheses, best first.
std::vector<Hypothesis> beam_search(DecoderSession& session, const DecodeOptions& options);
// greedy_decode for beam == 1 and α == 0, else the best of beam_search.
Hypothesis decode(DecoderSession& session, const DecodeOptions& options);

}  // namespace oad2d::language
