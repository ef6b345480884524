#pragma once
// Skeleton kinematics of the HumanML3D reference (common/skeleton.py and the
// `uniform_skeleton` step of motion_representation.ipynb), on the HumanML3D-22 skeleton
// (humanml3d_skeleton.hpp). All arrays are clips of `frames` × 22 entries, frame-major:
// element (t, j) is at index t * 22 + j. Positions are Y up, metres; quaternions (w,x,y,z).
//
//   forward_directions   per-frame facing direction from hips and shoulders, optionally
//                        smoothed over time like scipy.ndimage.gaussian_filter1d(σ=20, 'nearest')
//   inverse_kinematics   positions → per-joint local quaternions (root = facing rotation)
//   forward_kinematics   local quaternions + root positions + bone offsets → positions
//   uniform_skeleton     re-target a clip to the reference's target bone lengths
//
// These reproduce the reference's two known quirks (docs/features.md):
//   - inverse_kinematics unpacks the facing joints as (l_hip, r_hip, sdr_r, sdr_l) although
//     they are listed as (r_hip, l_hip, sdr_r, sdr_l), so its hip term is p[l_hip] − p[r_hip]
//     while process_file's (and initial_facing_rotation's below) is p[r_hip] − p[l_hip];
//   - every chain, the arms included, starts from the root rotation, not from the accumulated
//     rotation of the spine joint it hangs from (inverse and forward agree on this, so FK
//     reproduces the input bone directions exactly).
// Degenerate input (coincident joints, no defined facing direction) yields NaN here, as in the
// reference; the feature pipeline checks for it and reports an InputError.
#include <cstdint>
#include <vector>

#include "oad2d/motion/humanml3d_quat.hpp"
#include "oad2d/motion/humanml3d_skeleton.hpp"

namespace oad2d::motion::hml3d {

// scipy.ndimage.gaussian_filter1d(x, sigma, axis=0, mode='nearest', truncate=truncate) on an
// (n, channels) row-major array: kernel exp(−k²/2σ²) for |k| ≤ radius = int(truncate·σ + 0.5),
// normalised to sum 1, samples outside [0, n) replaced by the nearest edge sample.
std::vector<double> gaussian_filter1d_nearest(const std::vector<double>& x, std::int64_t n,
                                              int channels, double sigma, double truncate = 4.0);

// The same kernel for |k| ≤ ceil(3σ), but with the weights renormalised over the samples inside
// [0, n) instead of repeating the edge sample: no pull towards the end values (a fall at the end
// of a clip keeps its depth). σ ≤ 0 returns x unchanged. Used for the analyze root path and the
// detector's kinematic checks.
std::vector<double> gaussian_filter1d_renormalized(const std::vector<double>& x, std::int64_t n,
                                                   int channels, double sigma);

// Unit facing direction of every frame as in inverse_kinematics_np: across =
// normalise((p[l_hip] − p[r_hip]) + (p[r_sdr] − p[l_sdr])) (the quirk above),
// forward = Y × across, optionally Gaussian-smoothed (σ = 20 frames), then normalised.
std::vector<Vec3> forward_directions(const std::vector<Vec3>& positions, std::int64_t frames,
                                     bool smooth);

// The single rotation process_file applies to the whole clip so that frame 0 faces +Z:
// across = normalise((p[r_hip] − p[l_hip]) + (p[r_sdr] − p[l_sdr])) of `pose` (22 joints),
// forward = normalise(Y × across), rotation = qbetween(forward, +Z).
Quat initial_facing_rotation(const Vec3* pose);

// inverse_kinematics_np: out(t, 0) = qbetween(forward(t), +Z) with out(0, 0) forced to the
// identity; for each chain, R starts at out(t, 0) and for each bone parent→child
// out(t, child) = R⁻¹ ⊗ qbetween(raw_offset[child], normalise(p[child] − p[parent])),
// R ← R ⊗ out(t, child).
std::vector<Quat> inverse_kinematics(const std::vector<Vec3>& positions, std::int64_t frames,
                                     bool smooth_forward);

// forward_kinematics_np: p(t, 0) = root(t); for each chain, R starts at q(t, 0) and for each
// bone R ← R ⊗ q(t, child), p(t, child) = R·offsets[child] + p(t, parent).
std::vector<Vec3> forward_kinematics(const std::vector<Quat>& quats, const std::vector<Vec3>& root,
                                     std::int64_t frames,
                                     const std::array<Vec3, kJoints>& offsets);

// get_offsets_joints: raw_offset[j] × |p[j] − p[parent j]| for one pose (22 joints).
std::array<Vec3, kJoints> bone_offsets(const Vec3* pose);

// Leg length of the scale ratio: max|offset[5]| + max|offset[8]| (max over xyz components).
double leg_length(const std::array<Vec3, kJoints>& offsets);

// uniform_skeleton: scale = leg_length(target) / leg_length(bone_offsets(frame 0)); root
// positions × scale; IK on the input (no smoothing); FK with target_offsets(). Scale changes of
// the input are normalised away; bone directions are kept, bone lengths become the target's.
std::vector<Vec3> uniform_skeleton(const std::vector<Vec3>& positions, std::int64_t frames);

}  // namespace oad2d::motion::hml3d
