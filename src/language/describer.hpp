#pragma once
// Motion → time-stamped text, as a library: the VQ-VAE tokenizer and the M2T transformer
// loaded once, then any number of motions described window by window. `oad2d describe`
// (describe_motion, train/m2t_tasks.hpp) is a thin wrapper around it; the pipeline reaches it
// through detect/window_describer.hpp.
// Torch-free header.
//
//   auto d = oad2d::language::Describer::load("models/m2t", "models/vqvae");
//   for (const auto& w : d.describe(features, 4.0, 2.0))   // raw (T,263) features, 20 fps
//     std::cout << w.start_s << "–" << w.end_s << " s: " << w.text << "\n";
//   result["models"] = d.identity_json();                  // which model files said it
//
// Windows (plan): rows [begin, end) with starts 0, stride, 2·stride, … while the previous
// window has not reached the last row; each min(window, T − start) rows long; a last piece
// shorter than one motion token (frames_per_token() rows) joins the window before it;
// window_s ≤ 0 → the whole motion as one window; stride_s ≤ 0 → stride = window. Seconds
// become rows by rounding s × 20 (feature rows are 20 per second, HumanML3D's rate).
//
// Each window is tokenised on its own (its rows only, so a window's tokens and text do not
// depend on its neighbours), then decoded: beam = 1 with no length penalty runs greedy
// decoding over batches of batch_size() windows at once (one padded batch through the
// decoder); otherwise a beam search per window. Results are the same as decoding each window
// alone, to float round-off.
//
// Direction: a window whose body only goes down (the pelvis, above the lowest foot, drops ≥
// kDescentDropM and never climbs more than kDescentRiseM: motion/vertical_course.hpp) is never
// put in words of rising. When its greedy or beam words hold one of kRisingLemmas ("rise",
// "stand", "get" as in "gets up", "jump", "leap"), the window is decoded again with those words
// banned, and WindowDescription::excluded_words says so. The describer learned words from
// posture sequences, and a forward lean with bent knees starts a stand-up as well as a fall;
// the motion's direction is measured, so the words may not contradict it (issue #20).
// set_direction_guard(false) turns this off (to measure what it changes).
//
// Errors: load — a missing folder/model file, a corrupt file or an M2T model made for a
// different codebook size → InputError naming the file. describe — features whose data size is
// not frames × 263 → InputError("features", …); a non-finite window/stride, a window or stride
// shorter than one row (when > 0), beam < 1, length_penalty < 0, windows outside [0, T) →
// UsageError. Features with no rows give no windows.
//
// Not for several threads at once: use one Describer per thread (the networks keep mode flags).
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/motion/humanml3d_features.hpp"

namespace oad2d::tokens {
class VqVaeModel;
}

namespace oad2d::language {

class M2TModel;

// Windows [begin, end) over `rows` feature rows: starts 0, stride, 2·stride, … while the
// previous window has not reached the end; each is min(window, rows − start) long; a last
// piece shorter than `min_rows` is merged into the window before it. window ≤ 0 → one window.
// (Describer::plan in rows; also `oad2d describe`'s.)
std::vector<std::pair<std::int64_t, std::int64_t>> plan_describe_windows(std::int64_t rows, std::int64_t window,
                                                                         std::int64_t stride, std::int64_t min_rows);

struct WindowDescription {
  double start_s = 0, end_s = 0;        // begin_row / 20, end_row / 20
  std::int64_t begin_row = 0, end_row = 0;  // feature rows [begin_row, end_row)
  std::string text;                     // readable sentence ("A person walks forward.")
  std::vector<std::string> words;       // the generated word tokens, <eos> excluded
  std::vector<int> tokens;              // the window's VQ-VAE motion tokens
  double log_prob = 0;                  // summed natural-log probability of the words (+ <eos>)
  // The direction guard (above): the pelvis course over the window, and the words kept out of
  // it because they read a descent as rising (empty when nothing was excluded).
  double drop_m = 0, rise_m = 0;
  std::vector<std::string> excluded_words;
};

// The direction guard's limits and words. Where the numbers come from (synthetic corpus, 4-s
// windows every 2 s, scripts/descent_windows.py, docs/models.md "Direction"): a descent-only window is 0 of 44 stand-up
// windows and 0 of 45 jump windows, against 0.88 of the falls' and 0.94 of the sit-downs'; a
// walk's bob climbs at most 0.17 m, so it is never descent-only either.
constexpr double kDescentDropM = 0.25;  // metres the pelvis must drop ...
constexpr double kDescentRiseM = 0.10;  // ... while climbing no more than this
const std::vector<std::string>& rising_lemmas();
bool only_descends(double drop_m, double rise_m);

// Which model file produced a result (for result files): the folder, its model.pt and that
// file's size and CRC-32 (the same numbers meta.json's "model_file" records).
struct ModelIdentity {
  std::string dir;
  std::string file;
  std::uint64_t bytes = 0;
  std::uint32_t crc32 = 0;

  nlohmann::json to_json() const;  // {"dir", "file", "bytes", "crc32"}
};

class Describer {
 public:
  // "" = the default model folders (model_dir("m2t") / ("vqvae"), core/model_dir.hpp).
  static Describer load(const std::string& m2t_dir = "", const std::string& vqvae_dir = "");
  Describer(Describer&&) noexcept;
  Describer& operator=(Describer&&) noexcept;
  ~Describer();

  // Windows of window_s seconds every stride_s seconds over `features` (see above).
  std::vector<WindowDescription> describe(const motion::Features& features, double window_s, double stride_s,
                                          int beam = 1, double length_penalty = 0) const;
  // Caller-chosen windows (feature rows [begin, end), 0 ≤ begin < end ≤ features.frames).
  std::vector<WindowDescription> describe_rows(const motion::Features& features,
                                               const std::vector<std::pair<std::int64_t, std::int64_t>>& windows,
                                               int beam = 1, double length_penalty = 0) const;
  // Windows of several motions at once, in order: windows of different motions share the
  // tokenizer's and the decoder's batches (what a back end with several people to judge
  // wants). Item k equals describe_rows(*windows[k].features, {window k}) to float round-off.
  struct MotionWindow {
    const motion::Features* features = nullptr;
    std::int64_t begin = 0, end = 0;
  };
  std::vector<WindowDescription> describe_windows(const std::vector<MotionWindow>& windows, int beam = 1,
                                                  double length_penalty = 0) const;
  // The windows describe() would use for a motion of `rows` feature rows.
  std::vector<std::pair<std::int64_t, std::int64_t>> plan(std::int64_t rows, double window_s, double stride_s) const;

  // Windows decoded together by greedy decoding (default 32; ≥ 1, else UsageError).
  void set_batch_size(int windows);
  int batch_size() const;
  // The direction guard (above), on by default.
  void set_direction_guard(bool on);

  int frames_per_token() const;
  static constexpr double kFps = motion::kMotionFps;

  const ModelIdentity& m2t_identity() const;
  const ModelIdentity& vqvae_identity() const;
  // {"m2t": ModelIdentity, "vqvae": ModelIdentity, "m2t_seed": training seed or null}
  nlohmann::json identity_json() const;

  const M2TModel& m2t() const;
  const tokens::VqVaeModel& vqvae() const;

 private:
  struct Impl;
  explicit Describer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace oad2d::language
