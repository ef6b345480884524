// Clip generation: body draw, action chain, frame loop, captions (contract in generator.hpp).
#include "oad2d/synth/generator.hpp"

#include <algorithm>
#include <cmath>

#include "oad2d/core/error.hpp"

namespace oad2d::synth {

namespace {

BodyProportions draw_proportions(Rng& r) {
  BodyProportions p;
  p.overall = std::clamp(r.normal(1.0, 0.06), 0.86, 1.14);
  p.legs = r.normal_clamped(1.0, 0.04);
  p.torso = r.normal_clamped(1.0, 0.04);
  p.arms = r.normal_clamped(1.0, 0.04);
  p.shoulders = r.normal_clamped(1.0, 0.06);
  p.hips = r.normal_clamped(1.0, 0.06);
  p.feet = r.normal_clamped(1.0, 0.05);
  return p;
}

bool is_seatable_gesture(ActionId a) {
  return a != ActionId::StandUp && can_start(a, Support::Seated);
}

// The chain of actions for a clip whose class is `main`; returns the index of the main one.
int draw_chain(ActionId main, Rng& r, double p_chain, std::vector<ActionId>& chain) {
  chain.clear();
  const bool chained = r.chance(p_chain);
  const double u = r.uniform();
  using A = ActionId;
  auto single = [&] {
    chain = {main};
    return 0;
  };
  if (!chained) {
    // Seated variants of gestures are "single" clips too: they start on a chair.
    return single();
  }
  switch (main) {
    case A::Walk:
      chain = u < 0.5 ? std::vector<A>{A::Walk, A::TurnAround} : std::vector<A>{A::LookAround, A::Walk};
      return u < 0.5 ? 0 : 1;
    case A::Jog: chain = {A::Walk, A::Jog}; return 1;
    case A::TurnAround: chain = {A::TurnAround, A::Walk}; return 0;
    case A::SitDown:
      if (u < 0.6) { chain = {A::Walk, A::SitDown}; return 1; }
      chain = {A::SitDown, r.chance(0.5) ? A::Drink : A::PhoneCall};
      return 0;
    case A::StandUp:
      if (u < 0.6) { chain = {A::StandUp, A::Walk}; return 0; }
      chain = {A::LookAround, A::StandUp};
      return 1;
    case A::PickUp: chain = {A::Walk, A::PickUp}; return 1;
    case A::Staggering: chain = {A::Walk, A::Staggering}; return 1;
    case A::FallingDown:
      if (u < 0.5) chain = {A::Walk, A::FallingDown};
      else if (u < 0.75) chain = {A::Staggering, A::FallingDown};
      else chain = {r.chance(0.5) ? A::Headache : A::ChestPain, A::FallingDown};
      return 1;
    case A::Jump: chain = {A::Jump, A::Jump}; return 0;
    default:
      if (u < 0.55) { chain = {A::Walk, main}; return 1; }
      if (u < 0.8) { chain = {main, A::Walk}; return 0; }
      if (is_seatable_gesture(main) && main != A::LookAround) { chain = {A::SitDown, main}; return 1; }
      chain = {main, A::TurnAround};
      return 0;
  }
}

// Whether the clip starts seated (a stand-up before any sit-down, or a gesture performed on
// a chair).
bool starts_seated(const std::vector<ActionId>& chain, Rng& r) {
  for (ActionId a : chain) {
    if (a == ActionId::SitDown) break;
    if (a == ActionId::StandUp) return true;
  }
  if (chain.size() == 1 && is_seatable_gesture(chain.front())) return r.chance(0.15);
  return false;
}

SynthClip build(std::uint64_t seed, std::uint64_t index, std::vector<ActionId> chain, int main,
                Rng& r, const GeneratorOptions& o) {
  SynthClip clip;
  clip.seed = seed;
  clip.index = index;
  clip.proportions = draw_proportions(r);
  const Body body = make_body(clip.proportions);
  const Style style = make_style(r, body);
  const Vec3 pos(r.uniform(-1.5, 1.5), 0, r.uniform(-1.5, 1.5));
  const double yaw = r.uniform(-kPi, kPi);
  const bool seated = starts_seated(chain, r);

  // Segments, dropping leading non-main actions while the clip is too long.
  // Segments start on frame boundaries (a segment's last pose is held for the fraction of a
  // frame that rounding adds), so that labels and caption times are whole frames.
  std::vector<Segment> segs;
  std::vector<int> start_frame;
  const int max_frame = o.max_frames - 1;
  for (int attempt = 0;; ++attempt) {
    segs.clear();
    start_frame.clear();
    Ctx ctx{&body, &style, 0.0, o.knee_fall_share};
    Stance st = seated ? seated_stance(ctx, r, pos, yaw) : standing_stance(body, style, pos, yaw);
    int f0 = 0;
    for (std::size_t i = 0; i < chain.size(); ++i) {
      if (!can_start(chain[i], st.support))
        throw Error(std::string("synth: chain cannot perform '") + action_info(chain[i]).name + "'");
      ctx.t0 = f0 / o.fps;
      segs.push_back(make_segment(chain[i], ctx, r, st));
      start_frame.push_back(f0);
      f0 += static_cast<int>(std::ceil(segs.back().duration * o.fps - 1e-9));
      st = segs.back().end;
    }
    if (f0 <= max_frame || chain.size() == 1 || attempt >= 4) break;
    if (attempt < 2) continue;  // redraw the same chain (durations are random) ...
    if (main > 0) {             // ... then drop the first or the last non-main action
      chain.erase(chain.begin());
      --main;
    } else {
      chain.pop_back();
    }
  }
  std::vector<double> starts;
  for (int f : start_frame) starts.push_back(f / o.fps);
  const int last_frame = start_frame.back() + static_cast<int>(std::ceil(segs.back().duration * o.fps - 1e-9));
  const int T = std::max(2, std::min(o.max_frames, last_frame + 1));
  clip.action = chain[main];
  clip.abnormal = false;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    SegmentLabel l;
    l.action = chain[i];
    l.start = starts[i];
    const int end_frame = i + 1 < segs.size() ? start_frame[i + 1] : T - 1;
    l.end = std::min(end_frame, T - 1) / o.fps;
    l.main = static_cast<int>(i) == main;
    l.slots = segs[i].slots;
    clip.abnormal = clip.abnormal || action_info(chain[i]).abnormal;
    clip.segments.push_back(l);
  }

  clip.joints.fps = o.fps;
  clip.joints.joint_set = "humanml3d22";
  clip.joints.num_joints = kJoints;
  clip.joints.positions.resize(static_cast<std::size_t>(T) * kJoints * 3);
  clip.contact.resize(T);
  std::size_t k = 0;
  for (int i = 0; i < T; ++i) {
    const double t = i / o.fps;
    while (k + 1 < segs.size() && t >= starts[k + 1]) ++k;
    BodyFrame f = segs[k].frame(std::min(t - starts[k], segs[k].duration));
    Pose pose = solve_frame(body, f);
    // Floor guard: a pose reaching below the floor lifts the whole body (should be rare: the
    // programs keep clear of the floor by construction; counted for the tests).
    double lowest = 1e9;
    for (const auto& p : pose.p) lowest = std::min(lowest, p.y());
    if (lowest < -0.005) {
      f.pelvis.y() = pose.root.y() - lowest;
      f.lower_pelvis_to_reach = false;
      pose = solve_frame(body, f);
      ++clip.floor_fixes;
    }
    for (int j = 0; j < kJoints; ++j)
      for (int a = 0; a < 3; ++a)
        clip.joints.positions[(static_cast<std::size_t>(i) * kJoints + j) * 3 + a] =
            static_cast<float>(pose.p[j][a]);
    clip.contact[i] = {f.leg[0].contact, f.leg[1].contact};
  }

  std::vector<CaptionSegment> cs;
  for (const auto& l : clip.segments) cs.push_back({l.action, l.slots, l.start, l.end});
  clip.captions = clip_captions(cs, r, 3 + r.index(2));
  return clip;
}

}  // namespace

SynthClip generate_clip(std::uint64_t seed, std::uint64_t index, const GeneratorOptions& o) {
  std::vector<ActionId> classes = o.classes;
  if (classes.empty())
    for (const auto& a : action_catalogue()) classes.push_back(a.id);
  const std::uint64_t offset = splitmix64(seed ^ 0x5eedC1a55ULL) % classes.size();
  const ActionId main = classes[(index + offset) % classes.size()];
  Rng r(clip_seed(seed, index));
  std::vector<ActionId> chain;
  const int m = draw_chain(main, r, o.chain_probability, chain);
  return build(seed, index, chain, m, r, o);
}

SynthClip generate_chain(std::uint64_t seed, std::uint64_t index,
                         const std::vector<ActionId>& actions, int main, const GeneratorOptions& o) {
  if (actions.empty() || main < 0 || main >= static_cast<int>(actions.size()))
    throw UsageError("generate_chain: empty chain or main index out of range");
  Rng r(clip_seed(seed, index));
  return build(seed, index, actions, main, r, o);
}

}  // namespace oad2d::synth
