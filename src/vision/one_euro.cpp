// One-euro and low-pass smoothing of landmarks (see one_euro.hpp for the equations).
#include "oad2d/vision/one_euro.hpp"

#include <cmath>

#include "oad2d/core/error.hpp"

namespace oad2d::vision {

float LowPassFilter::apply(float value, float alpha) {
  const float out = initialized_ ? alpha * value + (1.0f - alpha) * stored_ : value;
  raw_ = value;
  stored_ = out;
  initialized_ = true;
  return out;
}

OneEuroParams pose_landmark_filter_params() {
  OneEuroParams p;
  p.min_cutoff = 0.05;
  p.beta = 80.0;
  p.derivate_cutoff = 1.0;
  return p;
}

OneEuroParams pose_auxiliary_filter_params() {
  OneEuroParams p;
  p.min_cutoff = 0.01;
  p.beta = 10.0;
  p.derivate_cutoff = 1.0;
  return p;
}

OneEuroParams pose_world_filter_params() {
  OneEuroParams p;
  p.min_cutoff = 0.1;
  p.beta = 40.0;
  p.derivate_cutoff = 1.0;
  p.disable_value_scaling = true;
  return p;
}

OneEuroFilter::OneEuroFilter(const OneEuroParams& params)
    : params_(params), frequency_(params.frequency) {
  if (!(params.frequency > 0) || !(params.min_cutoff > 0) || !(params.derivate_cutoff > 0))
    throw UsageError("OneEuroFilter: frequency, min_cutoff and derivate_cutoff must be > 0");
}

double OneEuroFilter::alpha(double cutoff) const {
  const double te = 1.0 / frequency_;
  const double tau = 1.0 / (2.0 * M_PI * cutoff);
  return 1.0 / (1.0 + tau / te);
}

double OneEuroFilter::apply(double time_s, double value_scale, double value) {
  if (has_time_ && time_s <= last_time_) return value;  // as MediaPipe: no time, no filter
  if (has_time_) frequency_ = 1.0 / (time_s - last_time_);
  has_time_ = true;
  last_time_ = time_s;

  const double dvalue =
      x_.has_last_raw_value() ? (value - x_.last_raw_value()) * value_scale * frequency_ : 0.0;
  const double edvalue = dx_.apply(static_cast<float>(dvalue),
                                   static_cast<float>(alpha(params_.derivate_cutoff)));
  const double cutoff = params_.min_cutoff + params_.beta * std::fabs(edvalue);
  return x_.apply(static_cast<float>(value), static_cast<float>(alpha(cutoff)));
}

void OneEuroFilter::reset() {
  frequency_ = params_.frequency;
  has_time_ = false;
  last_time_ = 0.0;
  x_.reset();
  dx_.reset();
}

LandmarksSmoother::LandmarksSmoother(const OneEuroParams& params) : params_(params) {}

void LandmarksSmoother::apply(double time_s, float object_scale, std::vector<float>& values) {
  if (values.size() % 3 != 0) throw Error("LandmarksSmoother: values must be n × 3");
  double value_scale = 1.0;
  if (!params_.disable_value_scaling) {
    // MediaPipe passes landmarks through unchanged (and keeps the filter state) when the
    // object is too small to define a scale.
    if (!(object_scale >= params_.min_allowed_object_scale)) return;
    value_scale = 1.0 / object_scale;
  }
  if (filters_.empty()) filters_.assign(values.size(), OneEuroFilter(params_));
  if (filters_.size() != values.size())
    throw Error("LandmarksSmoother: point count changed from " +
                std::to_string(filters_.size() / 3) + " to " + std::to_string(values.size() / 3));
  for (std::size_t i = 0; i < values.size(); ++i)
    values[i] = static_cast<float>(filters_[i].apply(time_s, value_scale, values[i]));
}

void LandmarksSmoother::reset() { filters_.clear(); }

void VisibilitySmoother::apply(std::vector<float>& visibility) {
  if (filters_.size() != visibility.size()) filters_.assign(visibility.size(), LowPassFilter());
  for (std::size_t i = 0; i < visibility.size(); ++i)
    visibility[i] = filters_[i].apply(visibility[i], alpha_);
}

}  // namespace oad2d::vision
