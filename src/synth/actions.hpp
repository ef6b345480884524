#pragma once
// The action catalogue of the synthetic corpus and the programs that perform each action.
//
// 16 normal daily actions and the 12 NTU RGB+D medical conditions (NTU-MC: A41–A49 of NTU-60,
// A103–A105 of NTU-120). Look-alike pairs are deliberate: scratch_head / headache,
// pick_up / nausea_vomiting, sit_down / falling_down, stretch_oneself / yawn,
// wave / fan_self, drink / sneeze_cough, walk / staggering.
//
// A Segment is one action performed from a start Stance: a duration, the BodyFrame at any time
// in [0, duration] (the solver turns it into a pose), the Stance it ends in and the caption
// slots its captions are filled from (side, direction, speed, count...). Every segment starts
// and ends in the neutral base frame of its stances, so segments chain without a jump.
// Randomness: every draw comes from the Rng passed in, in program order (deterministic).
#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "oad2d/synth/stance.hpp"

namespace oad2d::synth {

enum class ActionId : int {
  Walk, Jog, TurnAround, SitDown, StandUp, PickUp, Wave, Drink, PhoneCall, ReachUp, TieShoe,
  Clap, Jump, LookAround, ScratchHead, CheckWatch,
  SneezeCough, Staggering, FallingDown, Headache, ChestPain, BackPain, NeckPain,
  NauseaVomiting, FanSelf, Yawn, StretchOneself, BlowNose
};
constexpr int kNumActions = 28;

struct ActionInfo {
  ActionId id;
  const char* name;       // snake_case class label
  bool abnormal;          // one of the 12 NTU-MC conditions
  int ntu_action;         // NTU RGB+D 120 action number of the closest class, 0 if none
  const char* lookalike;  // the class it is easily confused with, "" if none
};

const std::array<ActionInfo, kNumActions>& action_catalogue();
const ActionInfo& action_info(ActionId a);
std::optional<ActionId> find_action(const std::string& name);

using Slots = std::map<std::string, std::string>;

struct Segment {
  ActionId action = ActionId::Walk;
  double duration = 0.0;
  std::function<BodyFrame(double t)> frame;
  Stance end;
  Slots slots;
};

// Whether `a` can be performed from a body in support state `s`.
bool can_start(ActionId a, Support s);
// Builds the segment. Precondition: can_start(a, start.support) (else Error).
Segment make_segment(ActionId a, const Ctx& c, Rng& rng, const Stance& start);

// A seated body on an (invisible) chair: feet on the floor around `pos`, facing `yaw`.
Stance seated_stance(const Ctx& c, Rng& rng, const Vec3& pos, double yaw);

// Individual programs (one per file group); make_segment dispatches to them.
Segment make_walk(const Ctx& c, Rng& rng, const Stance& st, bool jog);
Segment make_turn(const Ctx& c, Rng& rng, const Stance& st);
Segment make_stagger(const Ctx& c, Rng& rng, const Stance& st);
Segment make_sit_down(const Ctx& c, Rng& rng, const Stance& st);
Segment make_stand_up(const Ctx& c, Rng& rng, const Stance& st);
Segment make_jump(const Ctx& c, Rng& rng, const Stance& st);
Segment make_fall(const Ctx& c, Rng& rng, const Stance& st);  // topples, collapses, falls to the knees
// The knees give way; down onto the knees, forward onto the hands, on all fours (fall_to_knees.cpp).
Segment make_fall_to_knees(const Ctx& c, Rng& rng, const Stance& st);
Segment make_bend(ActionId a, const Ctx& c, Rng& rng, const Stance& st);  // pick up, tie shoe, vomit
Segment make_gesture(ActionId a, const Ctx& c, Rng& rng, const Stance& st);

}  // namespace oad2d::synth
