#pragma once
// The motion-to-text jobs behind `oad2d train-m2t`, `oad2d eval-m2t` and `oad2d describe`:
// HumanML3D-layout data (real HumanML3D or `oad2d synth-motion`) → VQ-VAE motion tokens →
// (tokens, caption) pairs → M2T model folder, evaluation and time-stamped descriptions.
// Torch-free header.
//
// Captioned spans: every caption of a clip covers a span of its feature rows (the whole clip
// for 0.0#0.0, else datasets::caption_frames); captions with the same span share one sample
// of motion tokens, and, for evaluation, form its reference set (like TM2T, which scores a
// motion against all of its captions). Spans shorter than min_frames rows (or than one token)
// are dropped, as the HumanML3D loaders drop short clips.
//
// Model folder (train_m2t):
//   OUT/model.pt           M2TModel file (m2t_model.hpp): weights + config + vocabulary
//   OUT/meta.json          {"format": "oad2d-m2t", "version": 1, "config", "train", "seed",
//                           "vocabulary": {"size", "min_freq", "word_vectors"}, "data": {...},
//                           "vqvae": {"dir", "model_file": {"bytes", "crc32"}},
//                           "metrics": {"val": {...}, "test": {...}}, "examples": [...],
//                           "training": {"seconds", "steps", "epochs", "threads", "resumed"},
//                           "model_file": {"bytes", "crc32"}, "parameters", "command_line"}
//   OUT/vocab.json         the vocabulary (vocabulary.hpp), for people and tools
//   OUT/train_log.json     per-epoch metrics (m2t_train.hpp), rewritten after every epoch
//   OUT/motion_tokens.json the token cache (or M2TTrainTask::token_cache):
//                          {"format": "oad2d-m2t-token-cache", "version": 1,
//                           "key": {VQ-VAE model size/CRC-32, Mean.npy/Std.npy size/CRC-32},
//                           "spans": {"ID:BEGIN:END": [codes...]}}; reused when the key
//                           matches, rebuilt otherwise
//   OUT/checkpoint.pt      while training (removed at the end unless keep_checkpoint)
//
// Default model folders (describe / eval-m2t without a model flag): core/model_dir.hpp.
// This is the train/ layer: it reads HumanML3D-layout folders and motion files (datasets/).
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/language/m2t_model.hpp"
#include "oad2d/language/vocabulary.hpp"
#include "oad2d/train/m2t_train.hpp"

namespace oad2d::tokens {
class VqVaeModel;
}

namespace oad2d::language {

// Presets: "paper" (TM2T: 4+4 layers, d_model 512, 8 heads, FFN 2048, dropout 0.1) and "cpu"
// (the shipped default model). UsageError for other names.
void apply_m2t_preset(const std::string& name, M2TConfig& model, M2TTrainConfig& train);

struct CaptionedSpan {
  std::string id;
  std::int64_t begin = 0, end = 0;   // feature rows [begin, end)
  std::vector<int> codes;            // VQ-VAE tokens of those rows
  std::vector<TaggedWords> words;    // one per caption
  std::vector<std::string> texts;    // the captions as written (references)
};

class TokenCache {
 public:
  // Loads `path` when it exists and its key equals `key`; otherwise starts empty.
  TokenCache(std::string path, nlohmann::json key);
  const std::vector<int>* find(const std::string& id, std::int64_t begin, std::int64_t end) const;
  void insert(const std::string& id, std::int64_t begin, std::int64_t end, std::vector<int> codes);
  void save() const;  // atomic; no-op for an empty path
  std::size_t size() const { return spans_.size(); }
  bool loaded() const { return loaded_; }

 private:
  std::string path_;
  nlohmann::json key_;
  std::map<std::string, std::vector<int>> spans_;
  bool loaded_ = false;
};

// Cache key of a (VQ-VAE, dataset) pair: sizes and CRC-32 of model.pt, Mean.npy, Std.npy.
nlohmann::json token_cache_key(const std::string& vqvae_dir, const std::string& data_dir);

// The captioned spans of `split`, tokenised with `vq` (through `cache` when given).
std::vector<CaptionedSpan> load_captioned_spans(const std::string& data_dir, const std::string& split,
                                                const tokens::VqVaeModel& vq, std::int64_t min_frames,
                                                TokenCache* cache, bool progress);

// One training sample per caption; captions with no words are skipped.
std::vector<M2TSample> make_samples(const std::vector<CaptionedSpan>& spans, const Vocabulary& vocab);

// ---- evaluation ------------------------------------------------------------------------------

struct EvalOptions {
  int beam = 1;
  double length_penalty = 0;
  std::int64_t batch = 32;     // greedy decoding batch
  std::int64_t max_spans = 0;  // 0 = all
  int examples = 5;            // hypotheses/references pairs included in the result
};

struct EvalResult {
  nlohmann::ordered_json json;  // {"samples", "bleu1".."cider", "lemmas": {...}, "examples"}
  std::vector<std::string> hypotheses;               // readable, one per span
  std::vector<std::vector<std::string>> references;  // raw captions per span
};

// Scores readable hypotheses against the raw captions (the primary numbers) and, under
// "lemmas", the lemma strings against the captions' lemma strings (TM2T's token space).
EvalResult evaluate_spans(const M2TModel& model, const std::vector<CaptionedSpan>& spans,
                          const EvalOptions& options);

// ---- training --------------------------------------------------------------------------------

struct M2TTrainTask {
  std::string data_dir, vqvae_dir, out_dir;
  M2TConfig model;
  M2TTrainConfig train;
  VocabularyParams vocab;
  std::string train_split = "train", val_split = "val", test_split = "test";
  std::int64_t min_frames = 16;
  std::string token_cache;   // token cache file; "" = OUT/motion_tokens.json
  std::string word_vectors;  // GloVe-format text file, "" = none
  bool freeze_word_vectors = false;
  bool resume = false, keep_checkpoint = false;
  std::int64_t checkpoint_every_steps = 0;
  double checkpoint_every_seconds = 120;
  bool progress = true;
  std::string command_line;
  std::int64_t kill_after_step = -1;  // testing aid (m2t_train.hpp)
  EvalOptions eval;
};

struct M2TTrainOutcome {
  nlohmann::json meta;
  bool resumed = false;
  bool already_done = false;  // resume on a finished folder with the same request: nothing ran
  double seconds = 0;
};

// Tokenises, trains (or resumes) and writes the model folder. With `resume`, a finished folder
// whose meta.json "request" equals this task's, made from the same VQ-VAE model file, is left
// as it is (already_done).
M2TTrainOutcome train_m2t(const M2TTrainTask& task);

// ---- describe ---------------------------------------------------------------------------------

struct DescribeTask {
  std::string in;
  std::string m2t_dir, vqvae_dir;  // "" = model_dir("m2t") / ("vqvae"), core/model_dir.hpp
  double window = 4.0;             // seconds; ≤ 0 = the whole motion as one window
  double stride = 0;               // seconds; ≤ 0 = window
  int beam = 1;
  double length_penalty = 0;
  bool direction_guard = true;     // Describer::set_direction_guard
};

// Reads the motion file and runs Describer (describer.hpp) over it — the same code path the
// pipeline uses.
// Result: {"input", "kind", "fps": 20, "rows", "duration_s", "window_s", "stride_s",
//          "windows": [{"start_s", "end_s", "text", "words", "tokens", "log_prob", "pelvis_drop_m",
//                       "pelvis_rise_m", "excluded_words"}, ...],
//          "model": {"m2t", "vqvae", "beam", "length_penalty", "m2t_file": {"bytes", "crc32"},
//                    "vqvae_file": {"bytes", "crc32"}}, "seed"}.
// Times are feature rows / 20 fps (a joints file of T frames has T−1 rows).
nlohmann::ordered_json describe_motion(const DescribeTask& task);

}  // namespace oad2d::language
