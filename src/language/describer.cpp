// Describer: VQ-VAE + M2T loaded once, motions described window by window (describer.hpp).
// Torch-free: both networks are reached through their model classes.
#include "oad2d/language/describer.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "oad2d/core/error.hpp"
#include "oad2d/core/model_dir.hpp"
#include "oad2d/language/m2t_model.hpp"
#include "oad2d/motion/vertical_course.hpp"
#include "oad2d/motion/windows.hpp"
#include "oad2d/nn/checkpoint.hpp"
#include "oad2d/tokens/vqvae.hpp"

namespace oad2d::language {

namespace fs = std::filesystem;

namespace {

constexpr int kFeatureWidth = 263;

ModelIdentity identify(const std::string& dir, const std::string& file) {
  ModelIdentity id;
  id.dir = dir;
  id.file = file;
  const auto info = nn::file_info(file);
  id.bytes = info.bytes;
  id.crc32 = info.crc32;
  return id;
}

// Seconds → feature rows, rounded (a window of 4 s is 80 rows).
std::int64_t seconds_to_rows(double s) { return static_cast<std::int64_t>(std::llround(s * Describer::kFps)); }

}  // namespace

const std::vector<std::string>& rising_lemmas() {
  static const std::vector<std::string> lemmas = {"rise", "stand", "get", "jump", "leap"};
  return lemmas;
}

bool only_descends(double drop_m, double rise_m) { return drop_m >= kDescentDropM && rise_m <= kDescentRiseM; }

std::vector<std::pair<std::int64_t, std::int64_t>> plan_describe_windows(std::int64_t rows, std::int64_t window,
                                                                         std::int64_t stride, std::int64_t min_rows) {
  std::vector<std::pair<std::int64_t, std::int64_t>> w;
  if (rows <= 0) return w;
  if (window <= 0 || window >= rows) return {{0, rows}};
  if (stride <= 0) stride = window;
  for (std::int64_t start = 0; start < rows; start += stride) {
    const std::int64_t end = std::min(rows, start + window);
    if (end - start < min_rows && !w.empty()) {
      w.back().second = end;  // too short to describe alone
    } else {
      w.emplace_back(start, end);
    }
    if (end == rows) break;
  }
  return w;
}

nlohmann::json ModelIdentity::to_json() const {
  return {{"dir", dir}, {"file", file}, {"bytes", bytes}, {"crc32", crc32}};
}

struct Describer::Impl {
  tokens::VqVaeModel vq;
  M2TModel model;
  ModelIdentity m2t_id, vq_id;
  int batch = 32;
  bool direction_guard = true;
};

Describer::Describer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Describer::Describer(Describer&&) noexcept = default;
Describer& Describer::operator=(Describer&&) noexcept = default;
Describer::~Describer() = default;

Describer Describer::load(const std::string& m2t_dir_in, const std::string& vqvae_dir_in) {
  const std::string m2t_dir = m2t_dir_in.empty() ? model_dir("m2t") : m2t_dir_in;
  const std::string vq_dir = vqvae_dir_in.empty() ? model_dir("vqvae") : vqvae_dir_in;
  auto vq = tokens::VqVaeModel::load(vq_dir);
  const std::string m2t_file = (fs::path(m2t_dir) / "model.pt").string();
  if (!fs::exists(m2t_file)) throw InputError(m2t_file, "no M2T model here (train one with oad2d train-m2t)");
  auto model = M2TModel::load(m2t_file);
  if (model.config().motion_codes != vq.codebook_size())
    throw InputError(m2t_file, "M2T model expects " + std::to_string(model.config().motion_codes) +
                                   " motion codes, the VQ-VAE in " + vq_dir + " has " +
                                   std::to_string(vq.codebook_size()));
  auto m2t_id = identify(m2t_dir, m2t_file);
  auto vq_id = identify(vq_dir, (fs::path(vq_dir) / "model.pt").string());
  return Describer(std::unique_ptr<Impl>(new Impl{std::move(vq), std::move(model), std::move(m2t_id),
                                                  std::move(vq_id), 32}));
}

std::vector<std::pair<std::int64_t, std::int64_t>> Describer::plan(std::int64_t rows, double window_s,
                                                                   double stride_s) const {
  if (!std::isfinite(window_s)) throw UsageError("describe: the window must be a number of seconds");
  if (!std::isfinite(stride_s)) throw UsageError("describe: the stride must be a number of seconds");
  if (window_s > 0 && seconds_to_rows(window_s) < 1) throw UsageError("describe: the window is shorter than one frame");
  if (stride_s > 0 && seconds_to_rows(stride_s) < 1) throw UsageError("describe: the stride is shorter than one frame");
  return plan_describe_windows(rows, window_s > 0 ? seconds_to_rows(window_s) : 0,
                               stride_s > 0 ? seconds_to_rows(stride_s) : 0, frames_per_token());
}

namespace {

// A descent's words: when `h` holds a rising lemma, decode again with every rising lemma of
// the vocabulary banned and put the result in `h`. Returns the lemmas banned (none when the
// words were already right).
std::vector<std::string> guard_descent(const M2TModel& model, const std::vector<int>& codes,
                                       const DecodeOptions& d, Hypothesis& h) {
  const std::vector<std::string> said = model.words(h.tokens);
  const auto& rising = rising_lemmas();
  const bool contradicts = std::any_of(said.begin(), said.end(), [&](const std::string& w) {
    return std::find(rising.begin(), rising.end(), w) != rising.end();
  });
  if (!contradicts) return {};
  DecodeOptions banned = d;
  std::vector<std::string> excluded;
  for (const auto& lemma : rising)
    if (model.vocabulary().contains(lemma)) {
      banned.banned.push_back(model.vocabulary().id(lemma));
      excluded.push_back(lemma);
    }
  h = model.describe(codes, banned);
  return excluded;
}

void check_features(const motion::Features& f) {
  if (f.frames < 0 || f.data.size() != static_cast<std::size_t>(f.frames) * kFeatureWidth)
    throw InputError("features", "expected " + std::to_string(f.frames) + " rows of 263 values, got " +
                                     std::to_string(f.data.size()) + " values");
}

}  // namespace

std::vector<WindowDescription> Describer::describe(const motion::Features& features, double window_s,
                                                   double stride_s, int beam, double length_penalty) const {
  const auto windows = plan(features.frames, window_s, stride_s);
  return describe_rows(features, windows, beam, length_penalty);
}

std::vector<WindowDescription> Describer::describe_rows(
    const motion::Features& f, const std::vector<std::pair<std::int64_t, std::int64_t>>& windows, int beam,
    double length_penalty) const {
  std::vector<MotionWindow> all;
  all.reserve(windows.size());
  for (const auto& [b, e] : windows) all.push_back({&f, b, e});
  if (all.empty()) check_features(f);  // a bad motion is an error even with no window
  return describe_windows(all, beam, length_penalty);
}

std::vector<WindowDescription> Describer::describe_windows(const std::vector<MotionWindow>& windows, int beam,
                                                           double length_penalty) const {
  if (beam < 1) throw UsageError("describe: the beam width must be >= 1");
  if (!(length_penalty >= 0) || !std::isfinite(length_penalty))
    throw UsageError("describe: the length penalty must be a number >= 0");
  const motion::Features* checked = nullptr;
  for (const auto& w : windows) {
    if (!w.features) throw UsageError("describe: a window without its motion");
    if (w.features != checked) check_features(*w.features);
    checked = w.features;
    if (w.begin < 0 || w.end <= w.begin || w.end > w.features->frames)
      throw UsageError("describe: window [" + std::to_string(w.begin) + ", " + std::to_string(w.end) +
                       ") is not inside the motion's " + std::to_string(w.features->frames) + " rows");
  }

  const auto& model = impl_->model;
  DecodeOptions d = model.default_decode_options();
  d.beam = beam;
  d.length_penalty = length_penalty;
  const bool greedy = beam == 1 && length_penalty == 0;

  std::vector<WindowDescription> out;
  out.reserve(windows.size());
  const std::size_t chunk = static_cast<std::size_t>(impl_->batch);
  for (std::size_t first = 0; first < windows.size(); first += chunk) {
    const std::size_t last = std::min(windows.size(), first + chunk);
    std::vector<motion::Features> clips;
    for (std::size_t i = first; i < last; ++i)
      clips.push_back(motion::slice_frames(*windows[i].features, {windows[i].begin, windows[i].end}));
    const auto tok = impl_->vq.encode_batch(clips);
    std::vector<std::vector<int>> codes;
    for (const auto& t : tok) codes.emplace_back(t.begin(), t.end());
    std::vector<Hypothesis> hyps;
    if (greedy) {
      hyps = model.greedy_batch_hypotheses(codes, d);
    } else {
      for (const auto& c : codes) hyps.push_back(model.describe(c, d));
    }
    for (std::size_t k = 0; k < codes.size(); ++k) {
      const MotionWindow& mw = windows[first + k];
      const motion::VerticalCourse course = motion::vertical_course(motion::pelvis_above_feet(clips[k]));
      std::vector<std::string> excluded;
      if (impl_->direction_guard && only_descends(course.drop_m, course.rise_m))
        excluded = guard_descent(model, codes[k], d, hyps[k]);
      WindowDescription w;
      w.drop_m = course.drop_m;
      w.rise_m = course.rise_m;
      w.excluded_words = std::move(excluded);
      w.begin_row = mw.begin;
      w.end_row = mw.end;
      w.start_s = static_cast<double>(mw.begin) / kFps;
      w.end_s = static_cast<double>(mw.end) / kFps;
      w.text = model.readable(hyps[k].tokens);
      w.words = model.words(hyps[k].tokens);
      w.tokens = std::move(codes[k]);
      w.log_prob = hyps[k].log_prob;
      out.push_back(std::move(w));
    }
  }
  return out;
}

void Describer::set_direction_guard(bool on) { impl_->direction_guard = on; }

void Describer::set_batch_size(int windows) {
  if (windows < 1) throw UsageError("describe: the batch size must be >= 1");
  impl_->batch = windows;
}
int Describer::batch_size() const { return impl_->batch; }
int Describer::frames_per_token() const { return impl_->vq.frames_per_token(); }

const ModelIdentity& Describer::m2t_identity() const { return impl_->m2t_id; }
const ModelIdentity& Describer::vqvae_identity() const { return impl_->vq_id; }

nlohmann::json Describer::identity_json() const {
  return {{"m2t", impl_->m2t_id.to_json()},
          {"vqvae", impl_->vq_id.to_json()},
          {"m2t_seed", impl_->model.file_info().value("seed", nlohmann::json(nullptr))}};
}

const M2TModel& Describer::m2t() const { return impl_->model; }
const tokens::VqVaeModel& Describer::vqvae() const { return impl_->vq; }

}  // namespace oad2d::language
