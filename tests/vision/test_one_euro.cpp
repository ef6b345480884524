// One-euro filter (MediaPipe's variant) on steps, ramps and noise; landmark/visibility
// smoothers.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "oad2d/core/error.hpp"

#include "oad2d/vision/one_euro.hpp"

namespace ov = oad2d::vision;

namespace {
// alpha(fc) at rate f, written out independently of the filter.
double alpha(double cutoff, double rate) { return 1.0 / (1.0 + rate / (2 * M_PI * cutoff)); }
}  // namespace

TEST(OneEuro, FirstStepOfAStepInputByHand) {
  ov::OneEuroFilter f(ov::pose_landmark_filter_params());  // 0.05 / 80 / 1
  for (int i = 0; i < 10; ++i) EXPECT_DOUBLE_EQ(f.apply(i / 30.0, 1.0, 0.0), 0.0);
  // Step to 1 at 30 Hz: speed 30/s, low-passed with alpha(1 Hz) from 0; cutoff = 0.05 + 80·|edx|.
  const double ad = alpha(1.0, 30.0);
  const double edx = ad * 30.0;
  const double expected = alpha(0.05 + 80 * edx, 30.0) * 1.0;
  EXPECT_NEAR(f.apply(10 / 30.0, 1.0, 1.0), expected, 1e-6);
  EXPECT_NEAR(expected, 0.98864, 1e-4);  // the step nearly passes: beta 80 is responsive
}

TEST(OneEuro, StepConvergesMonotonically) {
  ov::OneEuroParams p = ov::pose_auxiliary_filter_params();  // the heavy one: 0.01 / 10
  ov::OneEuroFilter f(p);
  double prev = 0;
  for (int i = 0; i < 5; ++i) f.apply(i / 30.0, 1.0, 0.0);
  for (int i = 5; i < 400; ++i) {
    const double y = f.apply(i / 30.0, 1.0, 1.0);
    EXPECT_GE(y, prev - 1e-9);
    EXPECT_LE(y, 1.0 + 1e-9);
    prev = y;
  }
  EXPECT_GT(prev, 0.97);
}

TEST(OneEuro, RampLagShrinksWithBeta) {
  auto lag_at_end = [](double beta) {
    ov::OneEuroParams p;
    p.min_cutoff = 0.05;
    p.beta = beta;
    ov::OneEuroFilter f(p);
    double y = 0;
    for (int i = 0; i < 120; ++i) y = f.apply(i / 30.0, 1.0, 3.0 * i / 30.0);  // 3 units/s
    return 3.0 * 119 / 30.0 - y;
  };
  const double slow = lag_at_end(0.0), fast = lag_at_end(80.0);
  EXPECT_GT(slow, 0.0);
  EXPECT_GT(fast, 0.0);
  EXPECT_LT(fast, 0.05 * slow);  // the speed term opens the cutoff on a fast ramp
}

TEST(OneEuro, ValueScaleMakesSpeedRelative) {
  // The same motion in a 10× larger object (values and scale both ×10) filters identically.
  ov::OneEuroFilter a(ov::pose_landmark_filter_params()), b(ov::pose_landmark_filter_params());
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.01);
  for (int i = 0; i < 60; ++i) {
    const double v = std::sin(i * 0.1) + n(rng);
    const double ya = a.apply(i / 30.0, 1.0 / 1.0, v);
    const double yb = b.apply(i / 30.0, 1.0 / 10.0, 10 * v);
    EXPECT_NEAR(yb, 10 * ya, 1e-4 * (1 + std::fabs(yb)));
  }
}

TEST(OneEuro, NoiseOnAStillPointIsDamped) {
  ov::OneEuroFilter f(ov::pose_landmark_filter_params());
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  double in_var = 0, out_var = 0;
  const int N = 600;
  for (int i = 0; i < N; ++i) {
    const double x = 100 + 0.2 * n(rng);  // 0.2 px jitter on a 100 px object
    const double y = f.apply(i / 30.0, 1.0 / 100.0, x);
    if (i >= 60) {
      in_var += (x - 100) * (x - 100);
      out_var += (y - 100) * (y - 100);
    }
  }
  EXPECT_LT(out_var, 0.2 * in_var);
}

TEST(OneEuro, IrregularTimeAndNonIncreasingStamps) {
  ov::OneEuroFilter f(ov::pose_landmark_filter_params());
  EXPECT_DOUBLE_EQ(f.apply(1.0, 1.0, 5.0), 5.0);
  EXPECT_DOUBLE_EQ(f.frequency(), 30.0);  // configured until a second stamp arrives
  f.apply(1.1, 1.0, 5.0);
  EXPECT_NEAR(f.frequency(), 10.0, 1e-9);
  // The same or an older stamp: raw value, state untouched.
  EXPECT_DOUBLE_EQ(f.apply(1.1, 1.0, 42.0), 42.0);
  EXPECT_DOUBLE_EQ(f.apply(0.5, 1.0, -3.0), -3.0);
  EXPECT_NEAR(f.frequency(), 10.0, 1e-9);
  EXPECT_NEAR(f.apply(1.2, 1.0, 5.0), 5.0, 1e-9);
}

TEST(OneEuro, RejectsBadParams) {
  ov::OneEuroParams p;
  p.min_cutoff = 0;
  EXPECT_THROW(ov::OneEuroFilter{p}, oad2d::UsageError);
}

TEST(LandmarksSmoother, PerCoordinateAndScaleGate) {
  ov::LandmarksSmoother s;
  std::vector<float> v = {10, 20, 0, 30, 40, 1};
  s.apply(0.0, 50.0f, v);
  EXPECT_FLOAT_EQ(v[0], 10);  // first sample passes
  std::vector<float> w = {11, 20, 0, 30, 45, 1};
  s.apply(1 / 30.0, 50.0f, w);
  EXPECT_GT(w[0], 10.0f);
  EXPECT_LT(w[0], 11.0f);
  EXPECT_FLOAT_EQ(w[1], 20.0f);
  EXPECT_GT(w[4], 40.0f);
  // Object too small: passed through unchanged.
  std::vector<float> u = {0, 0, 0, 99, 99, 99};
  s.apply(2 / 30.0, 0.0f, u);
  EXPECT_FLOAT_EQ(u[3], 99.0f);
  std::vector<float> bad = {1, 2, 3};
  EXPECT_THROW(s.apply(3 / 30.0, 50.0f, bad), oad2d::Error);
}

TEST(VisibilitySmoother, LowPassAlpha) {
  ov::VisibilitySmoother s;  // alpha 0.1
  std::vector<float> v = {1.0f, 0.0f};
  s.apply(v);
  std::vector<float> w = {0.0f, 1.0f};
  s.apply(w);
  EXPECT_NEAR(w[0], 0.9f, 1e-6);
  EXPECT_NEAR(w[1], 0.1f, 1e-6);
}
