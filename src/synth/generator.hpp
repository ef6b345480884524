#pragma once
// One synthetic clip: a person with drawn body proportions and style performs one action, or
// a short chain of actions (walk → fall, stand → sit → drink, ...), rendered as HumanML3D-22
// joint positions at 20 fps with captions and labels.
//
// Determinism: clip `index` of corpus `seed` draws everything from one std::mt19937_64 seeded
// with clip_seed(seed, index), so it does not depend on the clip count or on threads. The main
// class of clip i is classes[(i + offset(seed)) mod |classes|]: a corpus of N ≥ |classes|
// clips contains every class.
//
// Output conventions: world frame Y up, metres, floor y = 0; the person starts at a random
// position and facing (the HumanML3D processing canonicalises both later). Positions are
// forward kinematics of per-joint rotations on the clip's skeleton, so bone lengths are
// constant within a clip.
//
//   oad2d::synth::SynthClip c = oad2d::synth::generate_clip(42, 7);
//   c.joints                  // Motion (T,22,3), "humanml3d22", 20 fps
//   c.captions                // ≥ 3 whole-clip captions + per-segment ones for chains
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "oad2d/core/motion.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/synth/actions.hpp"
#include "oad2d/synth/captions.hpp"

namespace oad2d::synth {

struct GeneratorOptions {
  double fps = motion::kMotionFps;
  int max_frames = 200;                 // HumanML3D clips are at most 10 s
  double chain_probability = 0.35;      // chance that a clip chains actions
  std::vector<ActionId> classes;        // main classes to draw from (empty = all)
  // Share (0–1) of falls that are onto the knees and hands (fall_to_knees.cpp). 0 keeps the
  // corpus the shipped models were trained on; see docs/synthetic-corpus.md for what 0.4 did.
  double knee_fall_share = 0.0;
};

struct SegmentLabel {
  ActionId action = ActionId::Walk;
  double start = 0, end = 0;  // seconds
  bool main = false;          // the segment that gives the clip its class
  Slots slots;
};

struct SynthClip {
  std::uint64_t seed = 0, index = 0;
  ActionId action = ActionId::Walk;  // class of the main segment
  bool abnormal = false;             // any segment is an NTU-MC condition
  std::vector<SegmentLabel> segments;
  BodyProportions proportions;
  Motion joints;                     // (T,22,3) world positions
  std::vector<std::array<FootContact, 2>> contact;  // per frame, left/right
  std::vector<ClipCaption> captions;
  int floor_fixes = 0;               // frames in which the floor guard had to lift the body
};

SynthClip generate_clip(std::uint64_t seed, std::uint64_t index, const GeneratorOptions& o = {});

// The same with a given chain of actions (main = index into `actions`); for tests and tools.
// The chain must be feasible: each action startable from the support state the previous
// one ends in (a chain starting with stand_up or a seated gesture starts seated).
SynthClip generate_chain(std::uint64_t seed, std::uint64_t index,
                         const std::vector<ActionId>& actions, int main,
                         const GeneratorOptions& o = {});

}  // namespace oad2d::synth
