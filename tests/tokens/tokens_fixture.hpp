#pragma once
// A tiny HumanML3D-layout dataset for the tokenizer tests, made here (no dependency on the
// synthetic-corpus generator): the SMPL rest pose walking along a random heading with swinging
// limbs, processed by motion::process_motion, written with HumanML3DWriter, plus splits and
// per-dimension Mean/Std. Deterministic in `seed`.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "oad2d/core/motion.hpp"
#include "oad2d/datasets/humanml3d_dataset.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/motion/humanml3d_io.hpp"
#include "skeleton/smpl_rest_pose.hpp"

namespace oad2d::test {

// A (frames, 22, 3) walking clip; `seed` picks heading, speed, swing amplitude and phase.
inline Motion walking_clip(std::int64_t frames, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double heading = 2 * M_PI * u(rng), speed = 0.02 + 0.04 * u(rng);
  const double amp = 0.05 + 0.15 * u(rng), phase = 2 * M_PI * u(rng), freq = 0.15 + 0.2 * u(rng);
  const std::vector<float> rest = smpl_rest_pose();
  Motion m;
  m.fps = 20;
  m.joint_set = "humanml3d22";
  m.num_joints = 22;
  m.positions.resize(static_cast<std::size_t>(frames) * 22 * 3);
  const double c = std::cos(heading), s = std::sin(heading);
  for (std::int64_t t = 0; t < frames; ++t) {
    const double w = std::sin(freq * t + phase);
    for (int j = 0; j < 22; ++j) {
      double x = rest[j * 3], y = rest[j * 3 + 1] + 0.92, z = rest[j * 3 + 2];
      // Legs (1,2,4,5,7,8,10,11) and arms (16..21) swing forward/back in opposite phase.
      const bool left = j == 1 || j == 4 || j == 7 || j == 10 || j == 16 || j == 18 || j == 20;
      const bool limb = left || j == 2 || j == 5 || j == 8 || j == 11 || j == 17 || j == 19 || j == 21;
      if (limb) z += (left ? 1 : -1) * amp * w * (j >= 16 ? 0.6 : 1.0) * (j >= 4 ? 1.0 : 0.3);
      y += 0.02 * std::cos(2 * freq * t);
      z += speed * t;
      m.positions[(t * 22 + j) * 3 + 0] = static_cast<float>(c * x + s * z);
      m.positions[(t * 22 + j) * 3 + 1] = static_cast<float>(y);
      m.positions[(t * 22 + j) * 3 + 2] = static_cast<float>(-s * x + c * z);
    }
  }
  return m;
}

struct TinyDatasetSpec {
  int train = 6, val = 2, test = 2;
  std::int64_t min_frames = 40, max_frames = 80;
  std::uint64_t seed = 7;
};

// Writes the dataset into `dir`; returns the ids in order (train, val, test).
inline std::vector<std::string> make_tiny_dataset(const std::string& dir, const TinyDatasetSpec& spec = {}) {
  datasets::HumanML3DWriter w(dir);
  std::mt19937_64 rng(spec.seed);
  std::vector<std::string> ids;
  std::vector<double> sum(motion::kFeatureDim, 0.0), sq(motion::kFeatureDim, 0.0);
  double n = 0;
  const int total = spec.train + spec.val + spec.test;
  for (int i = 0; i < total; ++i) {
    const std::int64_t frames = spec.min_frames + static_cast<std::int64_t>(rng() % (spec.max_frames - spec.min_frames + 1));
    const auto pm = motion::process_motion(walking_clip(frames, spec.seed * 1000 + i));
    char id[16];
    std::snprintf(id, sizeof id, "%06d", i);
    datasets::Caption cap;
    cap.text = "a person walks";
    cap.tokens = {"a/DET", "person/NOUN", "walk/VERB"};
    w.add_clip(id, pm.positions, &pm.features, {cap});
    ids.push_back(id);
    for (std::int64_t t = 0; t < pm.features.frames; ++t)
      for (int d = 0; d < motion::kFeatureDim; ++d) {
        const double v = pm.features.data[t * motion::kFeatureDim + d];
        sum[d] += v;
        sq[d] += v * v;
      }
    n += static_cast<double>(pm.features.frames);
  }
  std::vector<float> mean(motion::kFeatureDim), std_dev(motion::kFeatureDim);
  for (int d = 0; d < motion::kFeatureDim; ++d) {
    mean[d] = static_cast<float>(sum[d] / n);
    std_dev[d] = static_cast<float>(std::sqrt(std::max(1e-4, sq[d] / n - (sum[d] / n) * (sum[d] / n))));
  }
  w.write_mean_std(mean, std_dev);
  w.write_split("train", {ids.begin(), ids.begin() + spec.train});
  w.write_split("val", {ids.begin() + spec.train, ids.begin() + spec.train + spec.val});
  w.write_split("test", {ids.begin() + spec.train + spec.val, ids.end()});
  w.write_split("all", ids);
  return ids;
}

}  // namespace oad2d::test
