// HumanML3D reference kinematics (contract in humanml3d_kinematics.hpp).
#include "oad2d/motion/humanml3d_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace oad2d::motion::hml3d {
namespace {

const Vec3 kUp(0, 1, 0);
const Vec3 kFacing(0, 0, 1);

inline std::size_t at(std::int64_t t, int j) { return static_cast<std::size_t>(t * kJoints + j); }

std::vector<double> gaussian_kernel(double sigma, int radius) {
  std::vector<double> w(2 * radius + 1);
  double sum = 0;
  for (int k = -radius; k <= radius; ++k) {
    w[k + radius] = sigma > 0 ? std::exp(-0.5 * k * k / (sigma * sigma)) : 1.0;
    sum += w[k + radius];
  }
  for (double& v : w) v /= sum;
  return w;
}

// Y × a for the facing direction: (a_z, 0, −a_x), i.e. `a` turned −90° about Y and flattened.
Vec3 up_cross(const Vec3& a) { return kUp.cross(a); }

}  // namespace

std::vector<double> gaussian_filter1d_nearest(const std::vector<double>& x, std::int64_t n,
                                              int channels, double sigma, double truncate) {
  const int radius = static_cast<int>(truncate * sigma + 0.5);
  const std::vector<double> w = gaussian_kernel(sigma, radius);
  std::vector<double> y(x.size(), 0.0);
  for (std::int64_t i = 0; i < n; ++i) {
    for (int k = -radius; k <= radius; ++k) {
      // mode 'nearest': the edge sample repeats indefinitely past either end.
      const std::int64_t src = std::clamp<std::int64_t>(i + k, 0, n - 1);
      const double wk = w[k + radius];
      for (int c = 0; c < channels; ++c) y[i * channels + c] += wk * x[src * channels + c];
    }
  }
  return y;
}

std::vector<double> gaussian_filter1d_renormalized(const std::vector<double>& x, std::int64_t n,
                                                   int channels, double sigma) {
  if (!(sigma > 0) || n < 1) return x;
  const int radius = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> kernel(2 * radius + 1);
  for (int k = -radius; k <= radius; ++k) kernel[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
  std::vector<double> y(x.size(), 0.0);
  for (std::int64_t i = 0; i < n; ++i) {
    double w = 0;
    for (int k = -radius; k <= radius; ++k) {
      const std::int64_t src = i + k;
      if (src < 0 || src >= n) continue;
      const double wk = kernel[k + radius];
      for (int c = 0; c < channels; ++c) y[i * channels + c] += wk * x[src * channels + c];
      w += wk;
    }
    for (int c = 0; c < channels; ++c) y[i * channels + c] /= w;
  }
  return y;
}

std::vector<Vec3> forward_directions(const std::vector<Vec3>& positions, std::int64_t frames,
                                     bool smooth) {
  std::vector<double> fwd(static_cast<std::size_t>(frames) * 3);
  for (std::int64_t t = 0; t < frames; ++t) {
    // The reference's hip-order quirk: hip term p[l_hip] − p[r_hip] (see the header).
    const Vec3 across1 = positions[at(t, kLeftHip)] - positions[at(t, kRightHip)];
    const Vec3 across2 = positions[at(t, kRightShoulder)] - positions[at(t, kLeftShoulder)];
    const Vec3 across = (across1 + across2) / (across1 + across2).norm();
    const Vec3 f = up_cross(across);
    for (int c = 0; c < 3; ++c) fwd[t * 3 + c] = f[c];
  }
  // Smoothing acts on the unnormalised-after-cross vectors; normalisation comes after it.
  if (smooth) fwd = gaussian_filter1d_nearest(fwd, frames, 3, 20.0);
  std::vector<Vec3> out(static_cast<std::size_t>(frames));
  for (std::int64_t t = 0; t < frames; ++t) {
    const Vec3 f(fwd[t * 3], fwd[t * 3 + 1], fwd[t * 3 + 2]);
    out[t] = f / f.norm();
  }
  return out;
}

Quat initial_facing_rotation(const Vec3* pose) {
  const Vec3 across1 = pose[kRightHip] - pose[kLeftHip];
  const Vec3 across2 = pose[kRightShoulder] - pose[kLeftShoulder];
  const Vec3 across = (across1 + across2) / (across1 + across2).norm();
  const Vec3 f = up_cross(across);
  return qbetween(f / f.norm(), kFacing);
}

std::vector<Quat> inverse_kinematics(const std::vector<Vec3>& positions, std::int64_t frames,
                                     bool smooth_forward) {
  const std::vector<Vec3> forward = forward_directions(positions, frames, smooth_forward);
  const auto& raw = raw_offsets();
  std::vector<Quat> q(positions.size());
  for (std::int64_t t = 0; t < frames; ++t) {
    // Frame 0's root is the identity by construction (the clip was turned to face +Z there).
    const Quat root = t == 0 ? quat_identity() : qbetween(forward[t], kFacing);
    q[at(t, 0)] = root;
    for (const auto& chain : kinematic_chain()) {
      Quat R = root;  // every chain starts from the root rotation (quirk, see the header)
      for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
        const int parent = chain[i], child = chain[i + 1];
        const Vec3 d = positions[at(t, child)] - positions[at(t, parent)];
        const Quat global = qbetween(raw[child], d / d.norm());
        const Quat local = qmul(qinv(R), global);
        q[at(t, child)] = local;
        R = qmul(R, local);
      }
    }
  }
  return q;
}

std::vector<Vec3> forward_kinematics(const std::vector<Quat>& quats, const std::vector<Vec3>& root,
                                     std::int64_t frames,
                                     const std::array<Vec3, kJoints>& offsets) {
  std::vector<Vec3> p(static_cast<std::size_t>(frames) * kJoints, Vec3::Zero());
  for (std::int64_t t = 0; t < frames; ++t) {
    p[at(t, 0)] = root[t];
    for (const auto& chain : kinematic_chain()) {
      Quat R = quats[at(t, 0)];
      for (std::size_t i = 1; i < chain.size(); ++i) {
        R = qmul(R, quats[at(t, chain[i])]);
        p[at(t, chain[i])] = qrot(R, offsets[chain[i]]) + p[at(t, chain[i - 1])];
      }
    }
  }
  return p;
}

std::array<Vec3, kJoints> bone_offsets(const Vec3* pose) {
  std::array<Vec3, kJoints> o;
  o[0] = raw_offsets()[0];
  for (int j = 1; j < kJoints; ++j)
    o[j] = raw_offsets()[j] * (pose[j] - pose[parents()[j]]).norm();
  return o;
}

double leg_length(const std::array<Vec3, kJoints>& offsets) {
  return offsets[kLegBone1].cwiseAbs().maxCoeff() + offsets[kLegBone2].cwiseAbs().maxCoeff();
}

std::vector<Vec3> uniform_skeleton(const std::vector<Vec3>& positions, std::int64_t frames) {
  const double scale = leg_length(target_offsets()) / leg_length(bone_offsets(&positions[0]));
  std::vector<Vec3> root(static_cast<std::size_t>(frames));
  for (std::int64_t t = 0; t < frames; ++t) root[t] = positions[at(t, 0)] * scale;
  const std::vector<Quat> q = inverse_kinematics(positions, frames, /*smooth_forward=*/false);
  return forward_kinematics(q, root, frames, target_offsets());
}

}  // namespace oad2d::motion::hml3d
