#pragma once
// Whole-body base postures the action programs build on: the person's style, the support
// state carried from one action segment to the next (standing on two feet, seated, lying),
// and the BodyFrames of a standing or seated body with posture offsets (trunk hinge, squat,
// spine bend, head turn, heels raised, ...), idle sway and low-frequency noise applied.
//
// Contract: stand_frame keeps both feet planted exactly on the Stance's ankle positions (the
// solver lowers the pelvis if a posture would pull a foot off the floor), so every standing
// action is free of foot sliding by construction. seated_frame keeps the hips on the seat.
#include <functional>

#include "oad2d/synth/body.hpp"
#include "oad2d/synth/curves.hpp"
#include "oad2d/synth/random.hpp"

namespace oad2d::synth {

// One person's motion style, drawn once per clip.
struct Style {
  double arm_abduct = 0.1;   // neutral arms away from the body (rad)
  double arm_forward = 0.03; // neutral arms slightly forward (rad)
  double elbow = 0.25;       // neutral elbow flexion (rad)
  double trunk_flex = 0.0;   // habitual trunk flexion (rad)
  double neck_flex = 0.0;    // habitual head pitch (rad, + = down)
  double half_width = 0.09;  // standing ankle offset from the midline (m)
  double toe_out = 0.1;      // feet turned out (rad)
  int hand = 1;              // dominant hand: 0 left, 1 right
  double tempo = 1.0;        // duration multiplier (> 1 slower)
  double amp = 1.0;          // gesture amplitude multiplier
  double noise = 1.0;        // noise amplitude multiplier
  Wobble spine_flex, spine_lat, spine_twist, neck_flex_w, neck_yaw, neck_lat, sway_x, sway_z;
  Wobble arm_swing[2], arm_out[2], elbow_w[2];
};
Style make_style(Rng& rng, const Body& body);

enum class Support { Standing, Seated, Lying };

// Where and how the body stands between two segments.
struct Stance {
  Support support = Support::Standing;
  double yaw = 0.0;                                  // facing
  Vec3 ankle[2] = {Vec3::Zero(), Vec3::Zero()};      // flat-foot ankle positions (world)
  double foot_yaw[2] = {0.0, 0.0};
  BodyFrame rest;                                    // seated: the seated frame to build on
};

// Standing with feet at the style's width, centred on `pos` (y ignored), facing `yaw`.
Stance standing_stance(const Body& body, const Style& style, const Vec3& pos, double yaw);

// Offsets from the neutral posture. Angles in radians, distances in metres.
struct Posture {
  double hinge = 0;         // pelvis + trunk pitched forward about the hips
  double squat = 0;         // pelvis lowered by bending the knees
  double fwd = 0, side = 0; // pelvis shift in the heading frame (side: + = left)
  double rise = 0;          // pelvis raised (on tiptoe)
  double pelvis_yaw = 0, pelvis_roll = 0;
  double spine_flex = 0, spine_lat = 0, spine_twist = 0;  // summed over spine1..3
  double neck_flex = 0, neck_lat = 0, neck_yaw = 0;
  double heel[2] = {0, 0};  // heel raised, pivoting on the toes (rad of foot pitch)
  double shrug[2] = {0, 0}; // collar lift (rad)
  double noise = 1.0;       // scale of the style's idle noise
};

struct Ctx {
  const Body* body = nullptr;
  const Style* style = nullptr;
  double t0 = 0.0;  // clip time at which the segment starts: noise is a function of clip time
                    // so that consecutive segments join without a jump
  double knee_fall_share = 0.0;  // GeneratorOptions::knee_fall_share
};

// Neutral hanging arm of `side` in a frame facing `yaw`.
void neutral_arm(const Style& style, int side, double yaw, ArmSpec& arm);
// Foot pose pivoting on the toe (pitch > 0 raises the heel) or on the heel (pitch < 0 raises
// the toes), from the flat-foot ankle position.
void foot_on_toe(const Body& body, int side, const Vec3& ankle_flat, double yaw, double pitch,
                 Vec3& ankle, Mat3& rot);
void foot_on_heel(const Body& body, int side, const Vec3& ankle_flat, double yaw, double pitch,
                  Vec3& ankle, Mat3& rot);
// Spine locals for a total flexion / lateral bend / twist spread over spine1..3.
void set_spine(BodyFrame& f, double flex, double lat, double twist);
void set_neck(BodyFrame& f, double flex, double lat, double yaw);

// Spine, neck, collars and neutral arms of a frame: the posture's offsets plus the style's
// habitual posture, breathing and noise (amplitude n) at clip time tc; arms hang in a frame
// facing arm_yaw.
void upper_body(const Style& s, const Posture& q, double tc, double n, double arm_yaw, BodyFrame& f);

BodyFrame stand_frame(const Ctx& c, const Stance& st, const Posture& q, double t);
BodyFrame seated_frame(const Ctx& c, const Stance& st, const Posture& q, double t);

// The base a gesture is performed on: standing or seated, chosen by the start stance.
using BaseFn = std::function<BodyFrame(double t, const Posture& q)>;
BaseFn base_for(const Ctx& c, const Stance& st);

}  // namespace oad2d::synth
