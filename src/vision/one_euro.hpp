#pragma once
// Temporal smoothing of pose landmarks, as MediaPipe's LandmarksSmoothingCalculator (one-euro
// filter) and VisibilitySmoothingCalculator (low-pass) do it in the BlazePose graph.
//
// One-euro filter (Casiez et al. 2012), MediaPipe's variant (util/filtering/one_euro_filter.cc):
//   frequency   = 1 / (t − t_prev) once two time stamps are known (the configured frequency,
//                 30 Hz, before that)
//   alpha(fc)   = 1 / (1 + tau / te),  te = 1 / frequency,  tau = 1 / (2π fc)
//   dx          = (x − x_prev_raw) · value_scale · frequency     (0 on the first sample)
//   edx         = lowpass(dx, alpha(derivate_cutoff))
//   cutoff      = min_cutoff + beta · |edx|
//   x_filtered  = lowpass(x, alpha(cutoff))
// A time stamp that does not increase returns the raw value and leaves the state alone.
// value_scale = 1 / object_scale makes the speed term size-independent: MediaPipe filters the
// landmarks in pixels and takes object_scale = (roi_width + roi_height) / 2 in pixels (the
// OBJECT_SCALE_ROI input of the pose graph).
//
// Parameters of the @mediapipe/pose package (decoded from its graph; identical in tfjs-models'
// blazepose constants):
//   landmarks            min_cutoff 0.05, beta 80, derivate_cutoff 1, value scaling on
//   auxiliary landmarks  min_cutoff 0.01, beta 10, derivate_cutoff 1, value scaling on
//   world landmarks      min_cutoff 0.1,  beta 40, derivate_cutoff 1, value scaling off
//   visibility           low-pass, alpha 0.1
#include <cstddef>
#include <vector>

namespace oad2d::vision {

// First-order low-pass y = a·x + (1 − a)·y_prev; the first sample passes through.
class LowPassFilter {
 public:
  float apply(float value, float alpha);
  bool has_last_raw_value() const { return initialized_; }
  float last_raw_value() const { return raw_; }
  float last_value() const { return stored_; }
  void reset() { initialized_ = false; }

 private:
  bool initialized_ = false;
  float raw_ = 0.0f, stored_ = 0.0f;
};

struct OneEuroParams {
  double frequency = 30.0;  // Hz, used until two time stamps give the real rate
  double min_cutoff = 0.05;
  double beta = 80.0;
  double derivate_cutoff = 1.0;
  bool disable_value_scaling = false;
  double min_allowed_object_scale = 1e-6;  // smaller objects are passed through unfiltered
};

// The three parameter sets of the BlazePose graph (see the header comment).
OneEuroParams pose_landmark_filter_params();
OneEuroParams pose_auxiliary_filter_params();
OneEuroParams pose_world_filter_params();
constexpr float kPoseVisibilityAlpha = 0.1f;

class OneEuroFilter {
 public:
  explicit OneEuroFilter(const OneEuroParams& params = {});
  // `time_s` in seconds, strictly increasing across calls.
  double apply(double time_s, double value_scale, double value);
  void reset();
  double frequency() const { return frequency_; }

 private:
  double alpha(double cutoff) const;

  OneEuroParams params_;
  double frequency_;
  bool has_time_ = false;
  double last_time_ = 0.0;
  LowPassFilter x_, dx_;
};

// Smooths a set of 3-D points (x, y, z per point, interleaved) with one filter per coordinate.
// For image landmarks pass pixel coordinates (z in the same pixel scale) and object_scale in
// pixels; for world landmarks use pose_world_filter_params() (object_scale is ignored).
class LandmarksSmoother {
 public:
  explicit LandmarksSmoother(const OneEuroParams& params = pose_landmark_filter_params());
  // values: n_points × 3, filtered in place. The point count must stay the same between
  // calls (reset() to change it).
  void apply(double time_s, float object_scale, std::vector<float>& values);
  void reset();

 private:
  OneEuroParams params_;
  std::vector<OneEuroFilter> filters_;
};

// Low-pass of per-landmark visibility (alpha 0.1 in the BlazePose graph).
class VisibilitySmoother {
 public:
  explicit VisibilitySmoother(float alpha = kPoseVisibilityAlpha) : alpha_(alpha) {}
  void apply(std::vector<float>& visibility);
  void reset() { filters_.clear(); }

 private:
  float alpha_;
  std::vector<LowPassFilter> filters_;
};

}  // namespace oad2d::vision
