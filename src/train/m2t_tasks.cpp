// Motion-to-text jobs: data → tokens → samples, training a model folder, evaluation and
// describing a motion file (contract in m2t_tasks.hpp). Torch-free: the networks are reached
// through M2TModel and tokens::VqVaeModel.
#include "oad2d/train/m2t_tasks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>

#include <spdlog/spdlog.h>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/model_dir.hpp"
#include "oad2d/core/progress.hpp"
#include "oad2d/datasets/humanml3d_dataset.hpp"
#include "oad2d/datasets/load_motion.hpp"
#include "oad2d/language/describer.hpp"
#include "oad2d/language/text_metrics.hpp"
#include "oad2d/motion/humanml3d_io.hpp"
#include "oad2d/motion/windows.hpp"
#include "oad2d/nn/runtime.hpp"
#include "oad2d/tokens/vqvae.hpp"
#include "oad2d/train/vqvae_data.hpp"
#include "oad2d/train/word_vectors.hpp"

namespace oad2d::language {

namespace fs = std::filesystem;

namespace {

constexpr double kFps = motion::kMotionFps;

nlohmann::json file_key(const std::string& path) {
  if (!fs::exists(path)) return nullptr;
  const auto info = nn::file_info(path);
  return {{"bytes", info.bytes}, {"crc32", info.crc32}};
}

std::string span_key(const std::string& id, std::int64_t begin, std::int64_t end) {
  return id + ":" + std::to_string(begin) + ":" + std::to_string(end);
}

std::vector<int> to_int(const std::vector<std::int32_t>& v) { return std::vector<int>(v.begin(), v.end()); }

std::string join(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : " ") + w;
  return s;
}

nlohmann::json read_json_file(const std::string& path) {
  try {
    return nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, std::string("not JSON: ") + e.what());
  }
}

}  // namespace

void apply_m2t_preset(const std::string& name, M2TConfig& m, M2TTrainConfig& t) {
  m = M2TConfig{};
  t = M2TTrainConfig{};
  if (name == "paper") return;  // the struct defaults are TM2T's
  if (name == "cpu") {
    m.d_model = 128;
    m.heads = 4;
    m.encoder_layers = 2;
    m.decoder_layers = 2;
    m.ffn = 512;
    m.dropout = 0.1;
    m.max_motion_len = 64;
    m.max_text_len = 32;
    t.epochs = 30;
    t.batch = 64;
    t.lr = 1e-3;
    t.warmup_steps = 200;
    t.min_lr_ratio = 0.05;
    t.label_smoothing = 0.1;
    t.token_drop = 0.1;
    t.weight_decay = 0.01;
    return;
  }
  throw UsageError("unknown M2T preset '" + name + "' (expected paper or cpu)");
}

// ---- token cache --------------------------------------------------------------------------------

TokenCache::TokenCache(std::string path, nlohmann::json key) : path_(std::move(path)), key_(std::move(key)) {
  if (path_.empty() || !fs::exists(path_)) return;
  try {
    const auto j = read_json_file(path_);
    if (j.value("format", "") != "oad2d-m2t-token-cache" || j.value("version", 0) != 1 || j.at("key") != key_) {
      spdlog::info("m2t: token cache {} is for another VQ-VAE or dataset; re-tokenising", path_);
      return;
    }
    for (const auto& [k, v] : j.at("spans").items()) spans_[k] = v.get<std::vector<int>>();
    loaded_ = true;
  } catch (const std::exception& e) {
    spdlog::warn("m2t: ignoring unreadable token cache {}: {}", path_, e.what());
    spans_.clear();
  }
}

const std::vector<int>* TokenCache::find(const std::string& id, std::int64_t begin, std::int64_t end) const {
  auto it = spans_.find(span_key(id, begin, end));
  return it == spans_.end() ? nullptr : &it->second;
}

void TokenCache::insert(const std::string& id, std::int64_t begin, std::int64_t end, std::vector<int> codes) {
  spans_[span_key(id, begin, end)] = std::move(codes);
}

void TokenCache::save() const {
  if (path_.empty()) return;
  nlohmann::json j = {{"format", "oad2d-m2t-token-cache"}, {"version", 1}, {"key", key_}};
  j["spans"] = spans_;
  write_file_atomic(path_, j.dump() + "\n");
}

nlohmann::json token_cache_key(const std::string& vqvae_dir, const std::string& data_dir) {
  return {{"vqvae_model", file_key((fs::path(vqvae_dir) / "model.pt").string())},
          {"mean", file_key((fs::path(data_dir) / "Mean.npy").string())},
          {"std", file_key((fs::path(data_dir) / "Std.npy").string())}};
}

// ---- spans ------------------------------------------------------------------------------------

std::vector<CaptionedSpan> load_captioned_spans(const std::string& data_dir, const std::string& split,
                                                const tokens::VqVaeModel& vq, std::int64_t min_frames,
                                                TokenCache* cache, bool progress) {
  const datasets::HumanML3DDataset ds(data_dir);
  const auto ids = tokens::split_ids(ds, split);
  const std::int64_t min_rows = std::max<std::int64_t>(min_frames, vq.frames_per_token());
  std::vector<CaptionedSpan> spans;
  ProgressBar bar("m2t tokenise " + split, static_cast<std::int64_t>(ids.size()), "clips");
  if (!progress) bar.set_output(nullptr, false);
  for (const auto& id : ids) {
    const auto captions = ds.texts(id);
    motion::Features f;
    bool have_features = false;
    std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> index;  // span → spans[]
    for (const auto& c : captions) {
      TaggedWords w = caption_words(c.text, c.tokens);
      if (w.words.empty()) continue;
      if (!have_features) f = tokens::clip_features(ds, id), have_features = true;
      const datasets::FrameRange r = datasets::caption_frames(c, f.frames);
      if (r.size() < min_rows) continue;
      auto it = index.find({r.begin, r.end});
      if (it == index.end()) {
        CaptionedSpan s;
        s.id = id, s.begin = r.begin, s.end = r.end;
        if (const auto* hit = cache ? cache->find(id, r.begin, r.end) : nullptr) {
          s.codes = *hit;
        } else {
          try {
            s.codes = to_int(vq.encode(motion::slice_frames(f, r)));
          } catch (const InputError& e) {
            throw InputError(ds.features_path(id), e.what());
          }
          if (cache) cache->insert(id, r.begin, r.end, s.codes);
        }
        it = index.emplace(std::make_pair(r.begin, r.end), spans.size()).first;
        spans.push_back(std::move(s));
      }
      spans[it->second].words.push_back(std::move(w));
      spans[it->second].texts.push_back(c.text);
    }
    bar.advance();
  }
  bar.finish();
  return spans;
}

std::vector<M2TSample> make_samples(const std::vector<CaptionedSpan>& spans, const Vocabulary& vocab) {
  std::vector<M2TSample> out;
  for (const auto& s : spans)
    for (const auto& w : s.words)
      if (!w.words.empty()) out.push_back({s.codes, vocab.encode(w.words)});
  return out;
}

// ---- evaluation -------------------------------------------------------------------------------

EvalResult evaluate_spans(const M2TModel& model, const std::vector<CaptionedSpan>& all_spans,
                          const EvalOptions& o) {
  std::vector<const CaptionedSpan*> spans;
  for (const auto& s : all_spans)
    if (o.max_spans <= 0 || static_cast<std::int64_t>(spans.size()) < o.max_spans) spans.push_back(&s);
  if (spans.empty()) throw InputError("eval-m2t: the split has no captioned motion to evaluate");
  DecodeOptions d = model.default_decode_options();
  d.beam = o.beam;
  d.length_penalty = o.length_penalty;
  std::vector<std::vector<int>> ids(spans.size());
  if (d.beam == 1 && d.length_penalty == 0) {
    const auto batch = static_cast<std::size_t>(std::max<std::int64_t>(1, o.batch));
    for (std::size_t start = 0; start < spans.size(); start += batch) {
      std::vector<std::vector<int>> codes;
      for (std::size_t i = start; i < std::min(spans.size(), start + batch); ++i) codes.push_back(spans[i]->codes);
      auto out = model.greedy_batch(codes, d);
      for (std::size_t i = 0; i < out.size(); ++i) ids[start + i] = std::move(out[i]);
    }
  } else {
    for (std::size_t i = 0; i < spans.size(); ++i) ids[i] = model.describe(spans[i]->codes, d).tokens;
  }
  EvalResult r;
  std::vector<CaptionSample> readable, lemmas;
  for (std::size_t i = 0; i < spans.size(); ++i) {
    r.hypotheses.push_back(model.readable(ids[i]));
    r.references.push_back(spans[i]->texts);
    readable.push_back({r.hypotheses.back(), spans[i]->texts});
    CaptionSample lem{join(model.words(ids[i])), {}};
    for (const auto& w : spans[i]->words) lem.references.push_back(join(w.words));
    lemmas.push_back(std::move(lem));
  }
  r.json["samples"] = spans.size();
  const auto primary = scores_json(score_captions(readable));  // kept alive for items()
  for (const auto& [k, v] : primary.items()) r.json[k] = v;
  r.json["lemmas"] = scores_json(score_captions(lemmas));
  nlohmann::ordered_json ex = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < spans.size() && static_cast<int>(i) < o.examples; ++i)
    ex.push_back({{"id", spans[i]->id},
                  {"start_s", spans[i]->begin / kFps},
                  {"end_s", spans[i]->end / kFps},
                  {"hypothesis", r.hypotheses[i]},
                  {"references", spans[i]->texts}});
  r.json["examples"] = ex;
  return r;
}

// ---- training -------------------------------------------------------------------------------

namespace {

// Everything the caller asked for that decides the model (recorded in meta.json "request").
nlohmann::json train_request(const M2TTrainTask& t) {
  return {{"model", t.model.to_json()},
          {"train", t.train.to_json()},
          {"vocab", {{"min_freq", t.vocab.min_freq}, {"max_size", t.vocab.max_size}}},
          {"data", t.data_dir},
          {"splits", {t.train_split, t.val_split, t.test_split}},
          {"min_frames", t.min_frames},
          {"word_vectors", t.word_vectors},
          {"freeze_word_vectors", t.freeze_word_vectors},
          {"eval", {{"beam", t.eval.beam}, {"length_penalty", t.eval.length_penalty}}}};
}

// meta.json of a finished folder made by the same request from the same VQ-VAE, whose
// model.pt is the one it describes; nullopt otherwise (or while a checkpoint is pending).
std::optional<nlohmann::json> finished_meta(const M2TTrainTask& t, const nlohmann::json& request) {
  const fs::path out(t.out_dir);
  if (fs::exists(out / "checkpoint.pt") || !fs::exists(out / "meta.json") || !fs::exists(out / "model.pt"))
    return std::nullopt;
  try {
    const auto meta = read_json_file((out / "meta.json").string());
    if (meta.value("request", nlohmann::json()) != request) return std::nullopt;
    if (meta["vqvae"]["model_file"] != file_key((fs::path(t.vqvae_dir) / "model.pt").string())) return std::nullopt;
    if (meta["model_file"] != file_key((out / "model.pt").string())) return std::nullopt;
    return meta;
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable meta: train again
  }
}

}  // namespace

M2TTrainOutcome train_m2t(const M2TTrainTask& t) {
  if (t.data_dir.empty() || t.vqvae_dir.empty() || t.out_dir.empty())
    throw UsageError("train-m2t: --data, --vqvae and --out are required");
  t.train.validate();
  fs::create_directories(t.out_dir);
  const fs::path out(t.out_dir);
  const auto vq = tokens::VqVaeModel::load(t.vqvae_dir);
  const nlohmann::json request = train_request(t);
  if (t.resume) {
    if (auto done = finished_meta(t, request)) {
      spdlog::info("m2t: {} already holds this model (same request, VQ-VAE and files); nothing to do", t.out_dir);
      return {*done, false, true, 0.0};
    }
  }

  // Tokens of every split, through the cache.
  const std::string cache_path = t.token_cache.empty() ? (out / "motion_tokens.json").string() : t.token_cache;
  if (!t.token_cache.empty() && fs::path(t.token_cache).has_parent_path())
    fs::create_directories(fs::path(t.token_cache).parent_path());
  TokenCache cache(cache_path, token_cache_key(t.vqvae_dir, t.data_dir));
  const std::size_t cached_before = cache.size();
  // Validation and test splits are optional: absent or empty split files are skipped.
  const datasets::HumanML3DDataset ds(t.data_dir);
  auto load = [&](const std::string& split, bool required) {
    if (!required && (!fs::exists(fs::path(t.data_dir) / (split + ".txt")) || ds.ids(split).empty()))
      return std::vector<CaptionedSpan>{};
    return load_captioned_spans(t.data_dir, split, vq, t.min_frames, &cache, t.progress);
  };
  const auto train_spans = load(t.train_split, true);
  const auto val_spans = load(t.val_split, false);
  const auto test_spans = load(t.test_split, false);
  if (cache.size() != cached_before) cache.save();
  spdlog::info("m2t: {} train / {} val / {} test spans ({} token sequences cached)", train_spans.size(),
               val_spans.size(), test_spans.size(), cache.size());

  // Vocabulary from the training captions.
  std::vector<TaggedWords> captions;
  for (const auto& s : train_spans) captions.insert(captions.end(), s.words.begin(), s.words.end());
  const Vocabulary vocab = Vocabulary::build(captions, t.vocab);
  vocab.save((out / "vocab.json").string());
  const auto train = make_samples(train_spans, vocab);
  const auto val = make_samples(val_spans, vocab);
  if (train.empty()) throw InputError(t.data_dir, "no captioned training motion in split '" + t.train_split + "'");

  M2TConfig mc = t.model;
  mc.motion_codes = vq.codebook_size();
  mc.vocab_size = vocab.size();
  nlohmann::json word_vectors_info = nullptr;
  std::vector<float> embedding;
  if (!t.word_vectors.empty()) {
    const WordVectors wv = read_word_vectors(t.word_vectors, &vocab);
    if (mc.word_dim != 0 && mc.word_dim != wv.dim)
      throw UsageError("train-m2t: --word-dim " + std::to_string(mc.word_dim) + " differs from the word vectors' " +
                       std::to_string(wv.dim));
    mc.word_dim = wv.dim;
    int found = 0;
    embedding = embedding_matrix(vocab, wv, t.train.seed, &found);
    word_vectors_info = {{"file", t.word_vectors}, {"dim", wv.dim}, {"found", found}, {"frozen", t.freeze_word_vectors}};
    spdlog::info("m2t: {} of {} words have a pretrained vector", found, vocab.size());
  }
  M2TModel model(mc, vocab, t.train.seed);
  if (!embedding.empty()) model.set_word_embeddings(embedding, t.freeze_word_vectors);

  FitOptions fo;
  fo.checkpoint_path = (out / "checkpoint.pt").string();
  fo.resume = t.resume;
  fo.checkpoint_every_steps = t.checkpoint_every_steps;
  fo.checkpoint_every_seconds = t.checkpoint_every_seconds;
  fo.progress = t.progress;
  fo.kill_after_step = t.kill_after_step;
  fo.resume_key = {{"data", t.data_dir},
                   {"cache_key", token_cache_key(t.vqvae_dir, t.data_dir)},
                   {"vocab", vocab.to_json()},
                   {"word_vectors", word_vectors_info},
                   {"min_frames", t.min_frames}};
  const std::string log_path = (out / "train_log.json").string();
  fo.on_epoch = [&](const nlohmann::json& log) { write_file_atomic(log_path, log.dump(2) + "\n"); };
  if (!t.resume && nn::checkpoint_exists(fo.checkpoint_path))
    spdlog::warn("m2t: {} exists; starting afresh (pass --resume to continue it)", fo.checkpoint_path);
  const FitResult fit = fit_m2t(model, train, val, t.train, fo);
  if (fit.rank != 0) return {nlohmann::json::object(), fit.resumed, false, fit.seconds};  // rank 0 writes the model
  write_file_atomic(log_path, fit.log.dump(2) + "\n");

  // Metrics on the held-out splits, then the model folder.
  nlohmann::json metrics = nlohmann::json::object(), examples = nlohmann::json::array();
  if (!val_spans.empty()) {
    auto r = evaluate_spans(model, val_spans, t.eval);
    r.json.erase("examples");
    metrics["val"] = r.json;
  }
  if (!test_spans.empty()) {
    auto r = evaluate_spans(model, test_spans, t.eval);
    examples = r.json["examples"];
    r.json.erase("examples");
    metrics["test"] = r.json;
  }
  const nlohmann::json seed_info = {{"seed", t.train.seed}, {"data", t.data_dir}};
  const nn::ModelFileInfo mf = model.save((out / "model.pt").string(), seed_info);
  nlohmann::json meta = {
      {"format", "oad2d-m2t"},
      {"version", 1},
      {"config", model.config().to_json()},
      {"train", t.train.to_json()},
      {"seed", t.train.seed},
      {"vocabulary", {{"size", vocab.size()}, {"min_freq", t.vocab.min_freq}, {"word_vectors", word_vectors_info}}},
      {"data",
       {{"dir", t.data_dir},
        {"splits", {{"train", t.train_split}, {"val", t.val_split}, {"test", t.test_split}}},
        {"min_frames", t.min_frames},
        {"train_spans", train_spans.size()},
        {"train_samples", train.size()},
        {"val_spans", val_spans.size()},
        {"test_spans", test_spans.size()}}},
      {"vqvae", {{"dir", t.vqvae_dir}, {"model_file", file_key((fs::path(t.vqvae_dir) / "model.pt").string())}}},
      {"metrics", metrics},
      {"eval", {{"beam", t.eval.beam}, {"length_penalty", t.eval.length_penalty}}},
      {"examples", examples},
      {"training",
       {{"seconds", fit.total_seconds},
        {"steps", fit.log.empty() ? 0 : fit.log.back().value("step", 0)},
        {"epochs", fit.log.size()},
        {"threads", nn::torch_threads()},
        {"resumed", fit.resumed},
        {"distributed", fit.distributed}}},
      {"model_file", {{"bytes", mf.bytes}, {"crc32", mf.crc32}}},
      {"request", request},
      {"parameters", model.parameter_count()},
      {"command_line", t.command_line}};
  write_file_atomic((out / "meta.json").string(), meta.dump(2) + "\n");
  if (!t.keep_checkpoint) fs::remove(fo.checkpoint_path);
  return {meta, fit.resumed, false, fit.seconds};
}

// ---- describe ---------------------------------------------------------------------------------

namespace {

struct MotionFeatures {
  motion::Features features;
  std::string kind;
};

MotionFeatures read_motion_features(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path, "no such motion file");
  const auto loaded = datasets::load_motion_as_humanml3d(path);
  MotionFeatures m;
  m.kind = datasets::motion_file_kind_name(loaded.kind);
  if (loaded.kind == datasets::MotionFileKind::Features) {
    m.features = motion::load_features_npy(path);
    return m;
  }
  try {
    m.features = motion::compute_features(loaded.joints);
  } catch (const InputError& e) {
    throw InputError(path, e.what());
  }
  return m;
}

std::int64_t seconds_to_rows(double s) { return static_cast<std::int64_t>(std::llround(s * kFps)); }

}  // namespace

nlohmann::ordered_json describe_motion(const DescribeTask& t) {
  if (!std::isfinite(t.window)) throw UsageError("describe: --window must be a number");
  if (!std::isfinite(t.stride)) throw UsageError("describe: --stride must be a number");
  if (t.window > 0 && seconds_to_rows(t.window) < 1) throw UsageError("describe: --window is shorter than one frame");
  if (t.stride > 0 && seconds_to_rows(t.stride) < 1) throw UsageError("describe: --stride is shorter than one frame");
  if (t.beam < 1) throw UsageError("describe: --beam must be >= 1");
  if (!(t.length_penalty >= 0)) throw UsageError("describe: --length-penalty must be >= 0");
  const std::string m2t_dir = t.m2t_dir.empty() ? model_dir("m2t") : t.m2t_dir;
  const std::string vq_dir = t.vqvae_dir.empty() ? model_dir("vqvae") : t.vqvae_dir;
  const MotionFeatures mf = read_motion_features(t.in);
  Describer describer = Describer::load(m2t_dir, vq_dir);
  describer.set_direction_guard(t.direction_guard);

  std::vector<WindowDescription> described;
  try {
    described = describer.describe(mf.features, t.window, t.stride, t.beam, t.length_penalty);
  } catch (const InputError& e) {
    throw InputError(t.in, e.what());  // bad rows of this motion file
  }
  nlohmann::ordered_json windows = nlohmann::ordered_json::array();
  for (const auto& w : described)
    windows.push_back({{"start_s", w.start_s},
                       {"end_s", w.end_s},
                       {"text", w.text},
                       {"words", w.words},
                       {"tokens", w.tokens},
                       {"log_prob", w.log_prob},
                       {"pelvis_drop_m", w.drop_m},
                       {"pelvis_rise_m", w.rise_m},
                       {"excluded_words", w.excluded_words}});
  const std::int64_t rows = mf.features.frames;
  const auto identity = describer.identity_json();
  nlohmann::ordered_json j;
  j["input"] = t.in;
  j["kind"] = mf.kind;
  j["fps"] = kFps;
  j["rows"] = rows;
  j["duration_s"] = rows / kFps;
  j["window_s"] = t.window;
  j["stride_s"] = t.stride > 0 ? t.stride : t.window;
  j["windows"] = windows;
  j["model"] = {{"m2t", m2t_dir},
                {"vqvae", vq_dir},
                {"beam", t.beam},
                {"length_penalty", t.length_penalty},
                {"direction_guard", t.direction_guard},
                {"m2t_file", {{"bytes", identity["m2t"]["bytes"]}, {"crc32", identity["m2t"]["crc32"]}}},
                {"vqvae_file", {{"bytes", identity["vqvae"]["bytes"]}, {"crc32", identity["vqvae"]["crc32"]}}}};
  j["seed"] = identity["m2t_seed"];
  return j;
}

}  // namespace oad2d::language
