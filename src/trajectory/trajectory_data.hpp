#pragma once
// Torch-free data side of the trajectory CVAE: what the network sees (pose features) and what it
// must output (ego-centric targets), and loading a HumanML3D-layout folder.
//
// Pose features, per frame t (kInputDims = 126): the local pose ℓ_t = Ry(θ_t)⁻¹ (J_t − root_t)
// of joints 1..21 (63 numbers; θ_t = joint_headings of the input), then ℓ_t − ℓ_{t−1} (63; zero
// at t = 0). They are invariant to where the person is and which way they face, as GLAMR's
// context is: the trajectory has to come from the body's own motion.
// Targets, per frame (kEgoDims = 11): global_to_ego(trajectory_from_joints(J)), except that frame
// 0's Δheading is set to 0 (its absolute heading is not a property of the body motion).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "oad2d/core/motion.hpp"
#include "oad2d/trajectory/ego_trajectory.hpp"

namespace oad2d::trajectory {

inline constexpr int kInputDims = 126;

// rr: (T,22,3) with any root position (the root is subtracted). heading: θ_t (size T).
std::vector<float> pose_features(const Motion& rr, const std::vector<double>& heading);
std::vector<float> ego_targets(const Motion& global);

struct TrajectoryClip {
  std::string id;
  std::string cls;              // labels.jsonl "class" when present, else ""
  Motion global;                // (T,22,3) new_joints
  std::vector<float> features;  // (T,126)
  std::vector<float> targets;   // (T,11)
  std::vector<double> heading;  // θ_t of the global joints
};

// Ids of ROOT/<split>.txt (blank lines skipped); InputError naming the file when missing/empty.
std::vector<std::string> read_split_ids(const std::string& root, const std::string& split);
// class per id from ROOT/labels.jsonl (empty map when the file is absent).
std::map<std::string, std::string> read_clip_classes(const std::string& root);
// ROOT/new_joints/<id>.npy → clip; InputError naming the file for a bad shape / non-finite value.
TrajectoryClip load_trajectory_clip(const std::string& root, const std::string& id,
                                    const std::string& cls = "");

}  // namespace oad2d::trajectory
