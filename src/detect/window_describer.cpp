// The detector's describer (contract in window_describer.hpp): a thin layer over
// language::Describer (VQ-VAE + M2T), so that detect, train-detector and eval-detect describe
// windows exactly as `oad2d describe` and the analyze pipeline do.
#include "oad2d/detect/window_describer.hpp"

#include "oad2d/core/error.hpp"
#include "oad2d/language/describer.hpp"

namespace oad2d::detect {

struct WindowDescriber::Impl {
  language::Describer d;
  explicit Impl(language::Describer x) : d(std::move(x)) {}
};

WindowDescriber::WindowDescriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
WindowDescriber::WindowDescriber(WindowDescriber&&) noexcept = default;
WindowDescriber& WindowDescriber::operator=(WindowDescriber&&) noexcept = default;
WindowDescriber::~WindowDescriber() = default;

WindowDescriber WindowDescriber::load(const std::string& m2t_dir, const std::string& vqvae_dir) {
  return WindowDescriber(std::make_unique<Impl>(language::Describer::load(m2t_dir, vqvae_dir)));
}

std::vector<WindowText> WindowDescriber::describe(const motion::Features& features,
                                                  const std::vector<std::pair<std::int64_t, std::int64_t>>& windows) const {
  std::vector<WindowText> out;
  for (auto& w : impl_->d.describe_rows(features, windows)) out.push_back({std::move(w.text), std::move(w.tokens), std::move(w.excluded_words)});
  return out;
}

std::vector<WindowText> WindowDescriber::describe_many(const std::vector<Request>& requests, std::size_t batch) const {
  if (batch > 0) impl_->d.set_batch_size(static_cast<int>(batch));
  std::vector<WindowText> out;
  out.reserve(requests.size());
  // Consecutive requests on the same clip are one describe_rows call (one decoding batch).
  for (std::size_t s = 0; s < requests.size();) {
    std::size_t e = s;
    std::vector<std::pair<std::int64_t, std::int64_t>> rows;
    while (e < requests.size() && requests[e].features == requests[s].features) {
      rows.emplace_back(requests[e].begin, requests[e].end);
      ++e;
    }
    for (auto& w : describe(*requests[s].features, rows)) out.push_back(std::move(w));
    s = e;
  }
  return out;
}

std::vector<WindowText> WindowDescriber::describe_together(const std::vector<Request>& requests) const {
  std::vector<language::Describer::MotionWindow> windows;
  windows.reserve(requests.size());
  for (const auto& r : requests) windows.push_back({r.features, r.begin, r.end});
  std::vector<WindowText> out;
  out.reserve(requests.size());
  for (auto& w : impl_->d.describe_windows(windows)) out.push_back({std::move(w.text), std::move(w.tokens), std::move(w.excluded_words)});
  return out;
}

nlohmann::ordered_json WindowDescriber::info() const {
  nlohmann::ordered_json j;
  j["m2t"] = impl_->d.m2t_identity().to_json();
  j["vqvae"] = impl_->d.vqvae_identity().to_json();
  return j;
}

}  // namespace oad2d::detect
