#pragma once
// Ego-centric ↔ global root trajectories (GLAMR's EgoToGlobal and its inverse), torch-free.
//
// World frame: Y up, metres (DESIGN.md §3). Heading θ is a yaw about +Y; a body with heading θ
// faces (sin θ, 0, cos θ), so θ = 0 faces +Z (HumanML3D's canonical facing). Ry(θ) is the rotation
// by θ about +Y (x' = cos θ x + sin θ z, z' = −sin θ x + cos θ z).
//
// Global trajectory, per frame t:  root position p_t = (x, y, z), heading θ_t, root orientation
// R_t (3×3, columns = the pelvis frame's axes in world coordinates; see root_frame()).
// Ego-centric trajectory, per frame t (GLAMR's per-frame decoder output, 11 numbers):
//   dx, dz      Ry(θ_t)⁻¹ (p_t − p_{t−1}), x and z: the root's step in the frame's heading frame
//   height      p_t.y
//   orient6d    first two columns of Ry(θ_t)⁻¹ R_t (the "local" root orientation: pitch / roll
//               of the pelvis relative to its heading; 6D layout of core/rotations: R00 R10 R20
//               R01 R11 R21)
//   cos_dh, sin_dh  of Δθ_t = θ_t − θ_{t−1} wrapped to (−π, π]
// Frame 0 carries no step: dx = dz = 0 and Δθ_0 = θ_0 (the absolute initial heading); the initial
// ground position (x_0, z_0) is kept in EgoTrajectory::origin_xz so the inverse is exact.
//
// ego_to_global integrates θ_t = θ_{t−1} + atan2(sin_dh, cos_dh), then p_t = p_{t−1} +
// Ry(θ_t)(dx, 0, dz), y = height, R_t = Ry(θ_t) · R(orient6d) (Gram–Schmidt of the 6D).
// global_to_ego ∘ ego_to_global and ego_to_global ∘ global_to_ego are the identity up to float
// rounding (tested on random and corpus trajectories). Computation is in double.
//
//   auto traj = oad2d::trajectory::trajectory_from_joints(global_motion);   // (T,22,3) Y up
//   auto ego  = oad2d::trajectory::global_to_ego(traj);
//   auto back = oad2d::trajectory::ego_to_global(ego);                       // == traj
#include <array>
#include <cstdint>
#include <vector>

#include "oad2d/core/motion.hpp"

namespace oad2d::trajectory {

inline constexpr int kEgoDims = 11;  // dx dz height orient6d[6] cos_dh sin_dh

struct GlobalTrajectory {
  std::vector<std::array<double, 3>> root;    // p_t
  std::vector<double> heading;                // θ_t, radians (unwrapped: continuous in t)
  std::vector<std::array<double, 9>> orient;  // R_t row-major
  std::int64_t frames() const { return static_cast<std::int64_t>(root.size()); }
};

struct EgoFrame {
  double dx = 0, dz = 0, height = 0;
  std::array<double, 6> orient6d{1, 0, 0, 0, 1, 0};
  double cos_dh = 1, sin_dh = 0;
};

struct EgoTrajectory {
  std::vector<EgoFrame> frames;
  std::array<double, 2> origin_xz{0, 0};
  std::int64_t size() const { return static_cast<std::int64_t>(frames.size()); }
  // Flattened (T, 11) in the field order above (float, for the network).
  std::vector<float> to_array() const;
  static EgoTrajectory from_array(const std::vector<float>& a, std::array<double, 2> origin = {0, 0});
};

EgoTrajectory global_to_ego(const GlobalTrajectory& g);
GlobalTrajectory ego_to_global(const EgoTrajectory& e);

// ---- from / to HumanML3D-22 joints ----------------------------------------------------------

// Heading of one pose (22 joints × 3, Y up), HumanML3D's definition: across = (r_hip − l_hip) +
// (r_shoulder − l_shoulder), forward = normalise(Y × across), θ = atan2(forward.x, forward.z).
// When the across vector is (nearly) vertical (e.g. lying on one side), `fallback` is returned.
double pose_heading(const float* joints22, double fallback = 0.0);
// Per-frame headings, unwrapped so consecutive values differ by at most π; degenerate frames
// keep the previous heading.
std::vector<double> joint_headings(const Motion& m);
// Pelvis frame: x = normalise(l_hip − r_hip) (the body's left, +X in HumanML3D's canonical
// pose), y = spine1 − pelvis orthogonalised against x, z = x × y (forward). Row-major 3×3 whose
// columns are those axes.
std::array<double, 9> root_frame(const float* joints22);

// Global joints → trajectory (root = joint 0, heading = joint_headings, orient = root_frame).
GlobalTrajectory trajectory_from_joints(const Motion& global);

// Local pose: Ry(θ_t)⁻¹ (J_t − p_t), joints (T,22,3), the root at the origin, facing +Z.
// `heading` gives θ_t (size T).
Motion local_pose(const Motion& joints, const std::vector<double>& heading);
// Inverse: global joints = Ry(θ_t) · local_t + p_t for a local pose and a trajectory.
Motion compose_global(const Motion& local, const GlobalTrajectory& traj);

// Rotation about +Y by theta, row-major.
std::array<double, 9> yaw_matrix(double theta);

}  // namespace oad2d::trajectory
