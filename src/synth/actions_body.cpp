// Whole-body action programs: walking, jogging, turning, staggering, sitting down, standing
// up, jumping, falling and bending down (contract in actions.hpp).
#include <algorithm>
#include <cmath>
#include <memory>

#include "oad2d/core/error.hpp"
#include "oad2d/synth/action_util.hpp"
#include "oad2d/synth/actions.hpp"
#include "oad2d/synth/locomotion.hpp"

namespace oad2d::synth {

namespace {

using util::goal;
using util::mir;

const char* side_word(int side) { return side == 0 ? "left" : "right"; }
double leg_scale(const Body& b) { return b.leg_length / 0.82; }

// ---- gait parameters ------------------------------------------------------------------------

GaitParams walk_params(const Body& b, const Style& s, Rng& r, double speed) {
  GaitParams g;
  g.step_time = r.uniform(0.48, 0.58) * std::sqrt(s.tempo) / std::sqrt(speed);
  g.swing = r.uniform(0.8, 0.88);
  // Tuned against real walks (docs/synthetic-corpus.md): knee, hip and elbow ranges, cadence.
  g.lift = r.uniform(0.06, 0.10) * leg_scale(b);
  g.heel_strike = r.uniform(0.15, 0.3);
  g.toe_off = r.uniform(0.35, 0.55);
  g.heel_rocker = 0.12;
  g.toe_rocker = 0.35;
  g.bob = r.uniform(0.02, 0.035);
  g.drop = r.uniform(0.0, 0.02);
  g.follow = r.uniform(0.15, 0.3);
  g.arm_swing = r.uniform(0.25, 0.45) * s.amp;
  g.elbow = r.uniform(0.45, 0.6);
  g.elbow_amp = r.uniform(0.2, 0.3);
  g.lean = r.uniform(0.0, 0.04);
  g.pelvis_yaw = r.uniform(0.05, 0.1);
  return g;
}

GaitParams jog_params(const Body& b, const Style& s, Rng& r) {
  GaitParams g;
  g.step_time = r.uniform(0.33, 0.4) * std::sqrt(s.tempo);
  g.swing = r.uniform(1.25, 1.4);
  g.lift = r.uniform(0.2, 0.28) * leg_scale(b);
  g.heel_strike = r.uniform(0.1, 0.2);
  g.toe_off = r.uniform(0.6, 0.8);
  g.heel_rocker = 0.08;
  g.toe_rocker = 0.3;
  g.drop = r.uniform(0.03, 0.06);
  g.follow = 0.1;
  g.arm_swing = r.uniform(0.4, 0.6) * s.amp;
  g.elbow = r.uniform(1.3, 1.6);
  g.elbow_amp = 0.15;
  g.lean = r.uniform(0.1, 0.2);
  g.pelvis_yaw = 0.08;
  g.run = true;
  return g;
}

Segment gait_segment(const Gait& gait, Slots slots) {
  auto shared = std::make_shared<Gait>(gait);
  Segment s;
  s.duration = shared->duration();
  s.frame = [shared](double t) { return shared->frame(t); };
  s.end = shared->end_stance();
  s.slots = std::move(slots);
  return s;
}

// Straight run of n steps: a half step, full steps, a closing step.
std::vector<StepSpec> straight_steps(int n, double L) {
  std::vector<StepSpec> v(n);
  for (int k = 0; k < n; ++k) v[k].length = (k == 0) ? 0.5 * L : (k == n - 1 ? 0.0 : L);
  return v;
}

}  // namespace

Segment make_walk(const Ctx& c, Rng& r, const Stance& st, bool jog) {
  const Body& b = *c.body;
  const Style& s = *c.style;
  double speed = 1.0;
  std::string speed_word;
  if (!jog) {
    const double u = r.uniform();
    if (u < 0.25) { speed = 0.7; speed_word = "slowly"; }
    else if (u > 0.8) { speed = 1.3; speed_word = "quickly"; }
  }
  GaitParams g = jog ? jog_params(b, s, r) : walk_params(b, s, r, speed);
  const double L = (jog ? r.uniform(0.85, 1.15) : r.uniform(0.66, 0.8) * std::sqrt(speed)) * leg_scale(b);
  const double u = r.uniform();
  std::vector<StepSpec> steps;
  std::string dir = "forward";
  if (u < 0.55 || (jog && u < 0.7)) {
    steps = straight_steps(jog ? 8 + r.index(7) : 6 + r.index(7), L);
  } else if (u < 0.78 || jog) {
    const int n = jog ? 8 + r.index(5) : 7 + r.index(5);
    steps = straight_steps(n, L);
    const double total = r.sign() * r.uniform(0.6, 1.6);
    for (int k = 1; k + 1 < n; ++k) steps[k].turn = total / (n - 2);
    dir = total > 0 ? "left" : "right";
  } else if (u < 0.86) {
    const int n = 12 + r.index(3);
    steps = straight_steps(n, 0.85 * L);
    const double total = r.sign() * 2 * kPi;
    for (int k = 1; k + 1 < n; ++k) steps[k].turn = total / (n - 2);
    dir = "circle";
  } else {
    const int n1 = 3 + r.index(3), n2 = 2 + r.index(3);
    const double turn_dir = r.sign();
    steps = straight_steps(n1 + 3 + n2 + 1, L);
    for (int k = n1; k < n1 + 3; ++k) {
      steps[k].length = 0.25 * L;
      steps[k].turn = turn_dir * kPi / 3;
    }
    dir = "back";
  }
  const int lead = r.index(2);
  const double delay = r.uniform(0.2, 0.6);
  Gait gait(c, st, g, steps, lead, delay);
  return gait_segment(gait, {{"speed", speed_word}, {"dir", dir},
                             {"steps", std::to_string(steps.size())}});
}

Segment make_turn(const Ctx& c, Rng& r, const Stance& st) {
  const Body& b = *c.body;
  const Style& s = *c.style;
  GaitParams g = walk_params(b, s, r, 0.8);
  g.step_time = r.uniform(0.5, 0.7) * s.tempo;
  g.swing = 0.75;
  g.lift = 0.06;
  g.toe_off = 0.25;
  g.heel_strike = 0.05;
  g.bob = 0.005;
  g.drop = 0.0;
  g.arm_swing = 0.05;
  g.pelvis_yaw = 0.0;
  g.lean = 0.0;
  const bool around = r.chance(0.5);
  const double dir = r.sign();
  const double angle = dir * (around ? r.uniform(2.9, 3.3) : r.uniform(1.35, 1.75));
  const int turning = around ? 4 + r.index(3) : 2 + r.index(2);
  std::vector<StepSpec> steps(turning + 1);
  for (int k = 0; k < turning; ++k) {
    steps[k].length = 0.0;
    steps[k].turn = angle / turning;
  }
  steps[turning].length = 0.0;
  // Turning left, the left foot opens first.
  const int lead = dir > 0 ? 0 : 1;
  Gait gait(c, st, g, steps, lead, r.uniform(0.2, 0.5));
  return gait_segment(gait, {{"dir", dir > 0 ? "left" : "right"},
                             {"amount", around ? "around" : "quarter"}});
}

Segment make_stagger(const Ctx& c, Rng& r, const Stance& st) {
  const Body& b = *c.body;
  const Style& s = *c.style;
  GaitParams g = walk_params(b, s, r, 0.7);
  g.swing = 0.75;
  g.lift = 0.07;
  g.bob = 0.012;
  g.arm_swing = 0.1;
  g.arm_abduct = r.uniform(0.3, 0.7);
  g.follow = 0.45;
  g.lean = r.uniform(0.05, 0.2);
  const double L = r.uniform(0.45, 0.6) * leg_scale(b);
  const int n = 6 + r.index(5);
  std::vector<StepSpec> steps(n);
  for (int k = 0; k < n; ++k) {
    steps[k].length = (k == n - 1) ? 0.0 : L * r.uniform(0.4, 1.1) * (k == 0 ? 0.6 : 1.0);
    steps[k].lateral = (k == n - 1) ? 0.0 : r.uniform(-0.12, 0.1);
    steps[k].turn = (k == n - 1) ? 0.0 : r.normal_clamped(0.0, 0.22);
    steps[k].duration = g.step_time * r.uniform(0.8, 1.5);
  }
  const int lead = r.index(2);
  auto gait = std::make_shared<Gait>(c, st, g, steps, lead, r.uniform(0.2, 0.5));
  const double sway_hz = r.uniform(0.35, 0.6), sway = r.uniform(0.12, 0.22);
  const double ph = r.uniform(0, 2 * kPi);
  const bool hand_to_head = r.chance(0.3);
  const int hand = s.hand;
  Segment seg;
  seg.duration = gait->duration();
  seg.end = gait->end_stance();
  seg.frame = [=](double t) {
    BodyFrame f = gait->frame(t);
    const double w = ramp(t, gait->start_time(), gait->start_time() + 0.5) *
                     (1 - ramp(t, gait->end_time(), gait->duration()));
    const double lat = w * sway * std::sin(2 * kPi * sway_hz * t + ph);
    for (int k = 0; k < 3; ++k) f.spine[k] = f.spine[k] * rot_z(-lat / 3);
    f.neck = f.neck * rot_z(0.6 * lat) * rot_x(0.15 * w * std::sin(2 * kPi * 0.7 * sway_hz * t));
    f.pelvis_rot = f.pelvis_rot * rot_z(-0.3 * lat);
    if (hand_to_head) {
      f.arm[hand].goal = goal(kHead, mir(hand, 0.10, 0.05, 0.06), mir(hand, 1, -0.3, 0.3));
      f.arm[hand].w = w;
    }
    return f;
  };
  seg.slots = {{"hand", hand_to_head ? "head" : ""}};
  return seg;
}

// ---- sitting --------------------------------------------------------------------------------

namespace {

// The seated rest frame on a chair: feet where `feet` has them, shanks inclined by `incline`
// (feet ahead of the knees), thighs from the knees back to a pelvis at `pelvis_h`, hands on
// the thighs.
BodyFrame seated_rest(const Body& b, const Stance& feet, double pelvis_h, double incline,
                      double tilt) {
  BodyFrame f;
  const Vec3 fwd = forward_dir(feet.yaw);
  Vec3 mid = 0.5 * (feet.ankle[0] + feet.ankle[1]);
  mid.y() = 0;
  const Vec3 hip_off = 0.5 * (b.offsets[kLHip] + b.offsets[kRHip]);
  const double thigh = 0.5 * (b.thigh[0] + b.thigh[1]), shank = 0.5 * (b.shank[0] + b.shank[1]);
  const double hip_h = pelvis_h + hip_off.y();
  const double knee_h = b.ankle_height + shank * std::cos(incline);
  const double dz = knee_h - hip_h;
  const double along = std::sqrt(std::max(0.01, thigh * thigh - dz * dz));
  const double back = along + shank * std::sin(incline);
  f.pelvis = mid - fwd * back - fwd * hip_off.z();
  f.pelvis.y() = pelvis_h;
  f.pelvis_rot = heading(feet.yaw) * rot_x(tilt);
  for (int s = 0; s < 2; ++s) {
    f.leg[s].ankle = feet.ankle[s];
    f.leg[s].foot = rot_y(feet.foot_yaw[s]);
    f.leg[s].knee_dir = forward_dir(feet.foot_yaw[s]);
    f.leg[s].contact = FootContact::Flat;
    f.arm[s].goal = goal(kPelvis, mir(s, 0.14, -0.03, 0.30), mir(s, 0.6, 0.2, -1.0));
    f.arm[s].w = 1.0;
  }
  return f;
}

Stance seated_from(const Body& b, const Stance& feet, Rng& r) {
  Stance st = feet;
  st.support = Support::Seated;
  // Chairs have a fixed height; longer legs sit a little higher on them.
  const double pelvis_h = std::clamp(r.uniform(0.46, 0.56) * (0.5 + 0.5 * leg_scale(b)), 0.42, 0.58);
  st.rest = seated_rest(b, feet, pelvis_h, r.uniform(-0.05, 0.25), r.uniform(-0.15, 0.0));
  return st;
}

}  // namespace

Stance seated_stance(const Ctx& c, Rng& r, const Vec3& pos, double yaw) {
  return seated_from(*c.body, standing_stance(*c.body, *c.style, pos, yaw), r);
}

Segment make_sit_down(const Ctx& c, Rng& r, const Stance& st) {
  const Style& S = *c.style;
  const Stance end = seated_from(*c.body, st, r);
  const double pre = r.uniform(0.2, 0.5), D = r.uniform(1.1, 1.9) * S.tempo;
  const double post = r.uniform(0.8, 2.0);
  const double lean = r.uniform(0.45, 0.75);
  const bool hands_back = r.chance(0.3);
  const Track hinge = {{0.0, 0.0}, {0.45, lean}, {1.0, 0.0}};
  Segment seg;
  seg.duration = pre + D + post;
  seg.end = end;
  seg.frame = [=](double t) {
    const double u = (t - pre) / D;
    const BodyFrame A = stand_frame(c, st, Posture{}, t);
    BodyFrame f = seated_frame(c, end, Posture{}, t);
    if (u <= 0) return A;
    if (u >= 1) return f;
    const double ph = ramp(u, 0.0, 0.8), pv = ramp(u, 0.2, 1.0);
    const Vec3 P = A.pelvis + ph * (f.pelvis - A.pelvis);
    f.pelvis = Vec3(P.x(), A.pelvis.y() + pv * (f.pelvis.y() - A.pelvis.y()), P.z());
    const double h = hinge(u);
    f.pelvis_rot = slerp_mat(A.pelvis_rot, f.pelvis_rot, ramp(u, 0.3, 1.0)) * rot_x(h);
    for (int k = 0; k < 3; ++k) f.spine[k] = f.spine[k] * rot_x(0.25 * h / 3);
    f.neck = f.neck * rot_x(0.2 * h);
    const double w_end = ramp(u, 0.6, 1.0);
    const double w_back = hands_back ? envelope(u, 0.15, 0.45, 0.7, 0.95) : 0.0;
    for (int s = 0; s < 2; ++s) {
      ArmSpec& a = f.arm[s];
      a.goal2 = goal(-1, end.rest.pelvis + side_sign(s) * 0.25 * left_dir(st.yaw) -
                             0.05 * forward_dir(st.yaw) - Vec3(0, 0.06, 0),
                     side_sign(s) * left_dir(st.yaw) - forward_dir(st.yaw));
      a.w = std::max(w_end * end.rest.arm[s].w, w_back);
      a.mix = a.w > 1e-6 ? w_back / a.w : 0.0;
    }
    return f;
  };
  seg.slots = {};
  return seg;
}

Segment make_stand_up(const Ctx& c, Rng& r, const Stance& st) {
  const Style& S = *c.style;
  Stance end = st;
  end.support = Support::Standing;
  end.rest = BodyFrame();
  const double pre = r.uniform(0.4, 1.2), D = r.uniform(1.0, 1.7) * S.tempo;
  const double post = r.uniform(0.3, 0.8);
  const double lean = r.uniform(0.5, 0.8);
  const bool push = r.chance(0.5);
  const Track hinge = {{0.0, 0.0}, {0.35, lean}, {0.7, 0.5 * lean}, {1.0, 0.0}};
  Segment seg;
  seg.duration = pre + D + post;
  seg.end = end;
  seg.frame = [=](double t) {
    const double u = (t - pre) / D;
    const BodyFrame A = seated_frame(c, st, Posture{}, t);
    BodyFrame f = stand_frame(c, end, Posture{}, t);
    if (u <= 0) return A;
    if (u >= 1) return f;
    const double ph = ramp(u, 0.1, 0.75), pv = ramp(u, 0.3, 1.0);
    const Vec3 P = A.pelvis + ph * (f.pelvis - A.pelvis);
    f.pelvis = Vec3(P.x(), A.pelvis.y() + pv * (f.pelvis.y() - A.pelvis.y()), P.z());
    const double h = hinge(u);
    f.pelvis_rot = slerp_mat(A.pelvis_rot, f.pelvis_rot, ramp(u, 0.0, 0.7)) * rot_x(h);
    for (int k = 0; k < 3; ++k) f.spine[k] = f.spine[k] * rot_x(0.25 * h / 3);
    for (int s = 0; s < 2; ++s) {
      ArmSpec& a = f.arm[s];
      a.goal = A.arm[s].goal;
      a.w = A.arm[s].w * (1 - ramp(u, push ? 0.35 : 0.05, push ? 0.7 : 0.35));
    }
    return f;
  };
  seg.slots = {{"push", push ? "yes" : "no"}};
  return seg;
}

// ---- jumping --------------------------------------------------------------------------------

Segment make_jump(const Ctx& c, Rng& r, const Stance& st) {
  const Body& b = *c.body;
  const Style& S = *c.style;
  const bool fwd_jump = r.chance(0.3);
  const double dist = fwd_jump ? r.uniform(0.3, 0.8) : 0.0;
  const double squat1 = r.uniform(0.12, 0.22) * leg_scale(b), hinge1 = r.uniform(0.3, 0.6);
  const double height = r.uniform(0.12, 0.3);
  const double pre = r.uniform(0.3, 0.6), crouch = r.uniform(0.4, 0.6) * S.tempo;
  const double push = r.uniform(0.22, 0.3);
  const double p_to = r.uniform(0.6, 0.8), p_ld = r.uniform(0.35, 0.5);
  const double squat2 = r.uniform(0.08, 0.18) * leg_scale(b), hinge2 = r.uniform(0.2, 0.4);
  const double absorb = r.uniform(0.25, 0.35), recover = r.uniform(0.5, 0.8) * S.tempo;
  const double post = r.uniform(0.3, 0.6);
  const double tuck = r.uniform(0.05, 0.15);

  const Vec3 fwd = forward_dir(st.yaw);
  Stance end = st;
  for (int s = 0; s < 2; ++s) end.ankle[s] += dist * fwd;

  // Heights from the base frames themselves so that each phase joins the next.
  Posture q_crouch;
  q_crouch.squat = squat1;
  q_crouch.hinge = hinge1;
  Posture q_to;
  q_to.heel[0] = q_to.heel[1] = p_to;
  Posture q_ld;
  q_ld.heel[0] = q_ld.heel[1] = p_ld;
  Posture q_absorb;
  q_absorb.squat = squat2;
  q_absorb.hinge = hinge2;
  const double y_c = solve_frame(b, stand_frame(c, st, q_crouch, 0)).root.y();
  const double y_to = solve_frame(b, stand_frame(c, st, q_to, 0)).root.y();
  const double y_ld = solve_frame(b, stand_frame(c, end, q_ld, 0)).root.y();
  const double y_ab = solve_frame(b, stand_frame(c, end, q_absorb, 0)).root.y();
  const double v0 = std::sqrt(2 * kGravity * height);
  const double flight = (v0 + std::sqrt(v0 * v0 + 2 * kGravity * (y_to - y_ld))) / kGravity;
  const double v_land = v0 - kGravity * flight;  // negative
  const double x_to = fwd_jump ? 0.08 : 0.0;
  const double vx = fwd_jump ? dist / flight : 0.0;  // the feet land `dist` ahead

  const double t_c0 = pre, t_c1 = pre + crouch, t_to = t_c1 + push, t_ld = t_to + flight;
  const double t_a = t_ld + absorb, t_r = t_a + recover, t_end = t_r + post;
  // Arm swing angle (+ forward/up): back in the crouch, up through take-off and flight.
  const Track arms = {{t_c0, 0.0}, {t_c1, -0.7}, {t_to, 1.5}, {t_ld, 0.5}, {t_a, 0.6}, {t_r, 0.0}};

  auto arm_swing = [=](BodyFrame& f, double t, double yaw) {
    const double a = arms(t);
    const Mat3 H = heading(yaw);
    for (int s = 0; s < 2; ++s)
      f.arm[s].dir = (H * rot_x(-a) * H.transpose() * f.arm[s].dir).normalized();
  };

  Segment seg;
  seg.duration = t_end;
  seg.end = end;
  seg.frame = [=](double t) {
    if (t < t_c1) {
      const double k = ramp(t, t_c0, t_c1);
      Posture q;
      q.squat = squat1 * k;
      q.hinge = hinge1 * k;
      BodyFrame f = stand_frame(c, st, q, t);
      arm_swing(f, t, st.yaw);
      return f;
    }
    if (t < t_to) {
      const double u = (t - t_c1) / push;
      Posture q;
      q.squat = squat1 * (1 - smoothstep(u));
      q.hinge = hinge1 * (1 - smoothstep(u));
      q.heel[0] = q.heel[1] = p_to * smoothstep(u);
      BodyFrame f = stand_frame(c, st, q, t);
      // Cubic Hermite from the crouch (at rest) to take-off height with upward speed v0.
      const double y = (2 * u * u * u - 3 * u * u + 1) * y_c + (-2 * u * u * u + 3 * u * u) * y_to +
                       (u * u * u - u * u) * push * v0;
      f.pelvis.y() = std::min(f.pelvis.y(), y);
      f.pelvis += fwd * (x_to * smoothstep(u));
      arm_swing(f, t, st.yaw);
      return f;
    }
    const BodyFrame Fto = stand_frame(c, st, q_to, t_to);
    const BodyFrame Fld = stand_frame(c, end, q_ld, t_ld);
    if (t < t_ld) {
      const double tau = t - t_to, u = tau / flight;
      BodyFrame f = Fto;
      const Vec3 base = Fto.pelvis + fwd * x_to;
      f.pelvis = base + fwd * (vx * tau);
      f.pelvis.y() = y_to + v0 * tau - 0.5 * kGravity * tau * tau;
      const Vec3 P_to(base.x(), y_to, base.z());
      const Vec3 p_end = base + fwd * (vx * flight);
      for (int s = 0; s < 2; ++s) {
        const Vec3 rel0 = Fto.leg[s].ankle - P_to;
        const Vec3 rel1 = Fld.leg[s].ankle - Vec3(p_end.x(), y_ld, p_end.z());
        Vec3 rel = rel0 + smoothstep(u) * (rel1 - rel0);
        rel.y() += tuck * std::sin(kPi * u);
        f.leg[s].ankle = f.pelvis + rel;
        f.leg[s].foot = slerp_mat(Fto.leg[s].foot, Fld.leg[s].foot, smoothstep(u));
        f.leg[s].contact = FootContact::Swing;
      }
      f.spine[0] = f.spine[0] * rot_x(-0.05 * std::sin(kPi * u));
      arm_swing(f, t, st.yaw);
      return f;
    }
    if (t < t_r) {
      // Landing on the toes, heels down, absorbing; then back up to standing.
      const double ua = (t - t_ld) / absorb;
      Posture q;
      const double k_ab = t < t_a ? smoothstep(ua) : 1 - ramp(t, t_a, t_r);
      q.squat = squat2 * k_ab;
      q.hinge = hinge2 * k_ab;
      q.heel[0] = q.heel[1] = p_ld * (1 - smoothstep(std::min(1.0, ua / 0.4)));
      BodyFrame f = stand_frame(c, end, q, t);
      if (t < t_a) {
        const double uu = ua, h = absorb;
        const double y = (2 * uu * uu * uu - 3 * uu * uu + 1) * y_ld +
                         (uu * uu * uu - 2 * uu * uu + uu) * h * v_land +
                         (-2 * uu * uu * uu + 3 * uu * uu) * y_ab;
        f.pelvis.y() = std::min(f.pelvis.y(), y);
        // Carry the forward velocity into the landing.
        const Vec3 p_land = Fto.pelvis + fwd * (x_to + vx * flight);
        const Vec3 target = f.pelvis;
        const double x0 = (p_land - target).dot(fwd);
        const double x = (2 * uu * uu * uu - 3 * uu * uu + 1) * x0 + (uu * uu * uu - 2 * uu * uu + uu) * h * vx;
        f.pelvis += fwd * x;
      }
      arm_swing(f, t, end.yaw);
      return f;
    }
    return stand_frame(c, end, Posture{}, t);
  };
  seg.slots = {{"dir", fwd_jump ? "forward" : "up"}};
  return seg;
}

// ---- falling --------------------------------------------------------------------------------

namespace {

enum class FallKind { Forward, Backward, SideLeft, SideRight, Collapse };

// Pelvis drop after t seconds of falling: downward acceleration rising smoothly to a_max over
// tau, then constant (a_max ≤ g: the legs and arms still brake a little).
double fall_drop(double t, double a_max, double tau) {
  if (t <= 0) return 0;
  if (t <= tau) {
    const double u = t / tau;
    return a_max * tau * tau * (std::pow(u, 4) / 4 - std::pow(u, 5) / 10);
  }
  const double vr = 0.5 * a_max * tau, dr = 0.15 * a_max * tau * tau, d = t - tau;
  return dr + vr * d + 0.5 * a_max * d * d;
}

double fall_time(double drop, double a_max, double tau) {
  double lo = 0, hi = 5;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (fall_drop(mid, a_max, tau) < drop ? lo : hi) = mid;
  }
  return hi;
}

// Lowest of the pelvis, spine, neck, head, collar, shoulder and hip joints.
double min_torso_height(const Pose& p) {
  double m = 1e9;
  for (int j : {kPelvis, kLHip, kRHip, kSpine1, kSpine2, kSpine3, kNeck, kHead, kLCollar, kRCollar,
                kLShoulder, kRShoulder})
    m = std::min(m, p.p[j].y());
  return m;
}

}  // namespace

Segment make_fall(const Ctx& c, Rng& r, const Stance& st) {
  // A share of the falls (GeneratorOptions::knee_fall_share) are onto the knees and hands, the
  // way NTU RGB+D's A043 performers fall (12 of 12 reachable takes; docs/synthetic-corpus.md).
  // The choice is a hash of the generator's next output, read from a copy, so the other falls
  // draw exactly what they drew before this kind existed (the corpus changes only where a fall
  // became one onto the knees).
  if (c.knee_fall_share > 0) {
    Rng peek = r;
    const double u_knees = static_cast<double>(splitmix64(peek.bits() ^ 0x6b6e656573ULL) >> 11) * 0x1.0p-53;
    if (u_knees < c.knee_fall_share) return make_fall_to_knees(c, r, st);
  }
  const Body& b = *c.body;
  const Style& S = *c.style;
  const double u = r.uniform();
  FallKind kind = u < 0.35 ? FallKind::Forward
                  : u < 0.6 ? FallKind::Backward
                  : u < 0.72 ? FallKind::SideLeft
                  : u < 0.85 ? FallKind::SideRight
                             : FallKind::Collapse;
  const Mat3 H = heading(st.yaw);
  const Vec3 fwd = forward_dir(st.yaw), left = left_dir(st.yaw);
  const double pre = r.uniform(0.3, 0.9), imbalance = r.uniform(0.25, 0.45) * S.tempo;
  const double a_max = r.uniform(0.55, 0.9) * kGravity, tau = r.uniform(0.15, 0.3);
  const double post = r.uniform(0.8, 2.0);
  const double ls = leg_scale(b);

  // Final lying pose.
  Vec3 dir;
  Mat3 R_lie;
  double dist;
  bool supine = false, prone = false;
  int down_side = 0;  // side lying: which side touches the floor
  const bool collapse_side = r.chance(0.5);
  switch (kind) {
    case FallKind::Forward:
      dir = fwd; R_lie = H * rot_x(kPi / 2); dist = r.uniform(0.6, 0.85) * ls; prone = true; break;
    case FallKind::Backward:
      dir = -fwd; R_lie = H * rot_x(-kPi / 2); dist = r.uniform(0.35, 0.6) * ls; supine = true; break;
    case FallKind::SideLeft:
      dir = left; R_lie = H * rot_z(-kPi / 2); dist = r.uniform(0.7, 0.9) * ls; down_side = 0; break;
    case FallKind::SideRight:
      dir = -left; R_lie = H * rot_z(kPi / 2); dist = r.uniform(0.7, 0.9) * ls; down_side = 1; break;
    default:
      if (collapse_side) {
        down_side = r.index(2);
        dir = down_side == 0 ? left : -left;
        R_lie = H * rot_z(down_side == 0 ? -kPi / 2 : kPi / 2);
      } else {
        dir = -fwd;
        R_lie = H * rot_x(-kPi / 2);
        supine = true;
      }
      dist = r.uniform(0.15, 0.35) * ls;
  }
  R_lie = rot_y(r.uniform(-0.3, 0.3)) * R_lie;
  const bool side_lying = !supine && !prone;
  const bool knees_up = (kind == FallKind::Collapse) || (supine && r.chance(0.5));

  Vec3 c0 = 0.5 * (st.ankle[0] + st.ankle[1]);
  c0.y() = 0;
  BodyFrame L;  // lying frame, pelvis height fixed below
  L.pelvis = c0 + dist * dir;
  L.pelvis_rot = R_lie;
  L.lower_pelvis_to_reach = false;
  const Vec3 axis_down = R_lie * Vec3(0, -1, 0), body_front = R_lie * Vec3(0, 0, 1);
  const double head_yaw = prone ? r.sign() * r.uniform(0.8, 1.2) : r.uniform(-0.4, 0.4);
  // The skeleton's spine and head joints sit in front of the pelvis (≈ 0.1–0.25 m along the
  // body's forward axis): a body lying flat on its front or back has its spine extended by
  // ~20° relative to that rest shape, the head turned to a side when face down.
  // On a side, the shoulders are wider than the hips: the trunk bends up towards the shoulders.
  const double flat = (supine || prone) ? -0.35 : 0.0;
  const double side_bend = side_lying ? (down_side == 0 ? -0.2 : 0.2) : 0.0;
  set_spine(L, flat + r.uniform(-0.05, 0.1), side_bend + r.uniform(-0.1, 0.1), r.uniform(-0.2, 0.2));
  set_neck(L, prone ? -0.5 : (supine ? -0.3 : 0.0), side_lying ? (down_side == 0 ? 0.2 : -0.2) : 0.0,
           head_yaw);
  for (int s = 0; s < 2; ++s) {
    const Vec3 hip_rel = R_lie * b.offsets[kLHip + s];
    Vec3 ankle = L.pelvis + hip_rel;
    if (knees_up) ankle += axis_down * (0.55 * b.leg_length) + body_front * (supine ? 0.0 : 0.2);
    else if (side_lying && s != down_side) ankle += axis_down * (0.75 * b.leg_length) + body_front * 0.25;
    else ankle += axis_down * (0.97 * b.leg_length);
    ankle.y() = b.ankle_height + (prone ? 0.03 : 0.02);
    L.leg[s].ankle = ankle;
    L.leg[s].foot = R_lie * rot_x(prone ? 1.2 : 0.4);
    L.leg[s].knee_dir = supine && knees_up ? Vec3::UnitY() : body_front;
    L.leg[s].contact = FootContact::Swing;
    L.arm[s].w = 0.0;
  }
  // Rest on the floor: torso joint centres (inside the body) about 7 cm up.
  L.pelvis.y() = 0.3;
  const double h_lie = 0.3 - min_torso_height(solve_frame(b, L)) + 0.07;
  L.pelvis.y() = h_lie;
  // Hands on the floor around the body (body-frame spots projected to the floor), elbows up.
  for (int s = 0; s < 2; ++s) {
    Vec3 spot;
    if (supine) spot = mir(s, 0.32, 0.15, 0.0);
    else if (prone) spot = mir(s, 0.3, 0.5, 0.0);
    else if (s == down_side) spot = mir(s, 0.0, 0.62, 0.15);
    else spot = mir(s, 0.0, 0.3, 0.35);
    Vec3 w = L.pelvis + R_lie * spot;
    w.y() = 0.04;
    ArmSpec& a = L.arm[s];
    a.goal = goal(-1, w, Vec3::UnitY() + side_sign(s) * (R_lie * Vec3::UnitX()));
    a.w = 1.0;
  }

  // Start of the fall: the solved standing height at the end of the imbalance phase.
  const double t_d = pre + imbalance;
  auto imbalance_posture = [=](double t) {
    // Slow enough (≥ 0.25 s, ≤ 4 cm) that the pelvis accelerates far less than g here.
    const double k = ramp(t, pre, t_d);
    Posture q;
    q.squat = 0.02 * k;
    const double lean = 0.12 * k;
    switch (kind) {
      case FallKind::Forward: q.hinge = lean; break;
      case FallKind::Backward: q.hinge = -lean; q.spine_flex = -lean; break;
      case FallKind::SideLeft: q.spine_lat = 1.5 * lean; q.side = 0.03 * k; break;
      case FallKind::SideRight: q.spine_lat = -1.5 * lean; q.side = -0.03 * k; break;
      default: q.squat = 0.04 * k; q.neck_flex = 0.3 * k; break;
    }
    return q;
  };
  const BodyFrame F0 = stand_frame(c, st, imbalance_posture(t_d), t_d);
  const Pose P0 = solve_frame(b, F0);
  const double y0 = P0.root.y();
  const double drop = std::max(0.05, y0 - h_lie);
  const double t_fall = fall_time(drop, a_max, tau);
  const double t_imp = t_d + t_fall;
  const double settle = r.uniform(0.3, 0.6);
  const double reach = b.max_extension * b.leg_length;

  Segment seg;
  seg.duration = t_imp + settle + post;
  seg.end.support = Support::Lying;
  seg.end.yaw = st.yaw;
  seg.end.rest = L;
  seg.frame = [=](double t) {
    if (t <= t_d) {
      BodyFrame f = stand_frame(c, st, imbalance_posture(t), t);
      // Arms come up to protect: forwards for forward and sideways falls.
      const double k = ramp(t, pre, t_d);
      for (int s = 0; s < 2; ++s)
        f.arm[s].dir = (f.arm[s].dir + k * (kind == FallKind::Backward ? 0.6 : 0.9) * (fwd + 0.3 * dir)).normalized();
      return f;
    }
    BodyFrame A = stand_frame(c, st, imbalance_posture(t_d), t);
    for (int s = 0; s < 2; ++s)
      A.arm[s].dir = (A.arm[s].dir + (kind == FallKind::Backward ? 0.6 : 0.9) * (fwd + 0.3 * dir)).normalized();
    const double tf = std::min(t - t_d, t_fall);
    const double y = y0 - std::min(drop, fall_drop(tf, a_max, tau));
    const double p = clamp01((y0 - y) / drop);
    const double rot_p = kind == FallKind::Collapse ? smoothstep((p - 0.35) / 0.65) : std::pow(p, 0.8);
    const double move_p = std::pow(p, 1.2);
    BodyFrame f = L;
    f.lower_pelvis_to_reach = false;
    const Vec3 xz = A.pelvis + move_p * (L.pelvis - A.pelvis);
    f.pelvis = Vec3(xz.x(), y, xz.z());
    f.pelvis_rot = slerp_mat(A.pelvis_rot, L.pelvis_rot, rot_p);
    for (int k = 0; k < 3; ++k) f.spine[k] = slerp_mat(A.spine[k], L.spine[k], rot_p);
    f.neck = slerp_mat(A.neck, L.neck, rot_p);
    for (int s = 0; s < 2; ++s) {
      f.collar[s] = slerp_mat(A.collar[s], L.collar[s], rot_p);
      ArmSpec& a = f.arm[s];
      a.dir = A.arm[s].dir;
      a.flex = A.arm[s].flex;
      a.bend = A.arm[s].bend;
      a.w = ramp(p, 0.35, 1.0);
    }
    // Feet: planted until the body is well on its way down, then they slide / lift into the
    // lying pose (no longer bearing weight).
    const double t_rel = t_d + 0.6 * t_fall;
    const double k_feet = ramp(t, t_rel, t_imp + settle);
    for (int s = 0; s < 2; ++s) {
      LegSpec& leg = f.leg[s];
      const LegSpec& a = A.leg[s];
      Vec3 ankle = a.ankle + k_feet * (L.leg[s].ankle - a.ankle);
      ankle.y() = std::max(ankle.y(), std::min(a.ankle.y(), L.leg[s].ankle.y()));
      leg.ankle = ankle;
      leg.foot = slerp_mat(a.foot, L.leg[s].foot, k_feet);
      const Vec3 kd = (1 - rot_p) * a.knee_dir + rot_p * L.leg[s].knee_dir;
      leg.knee_dir = kd.norm() > 1e-6 ? Vec3(kd.normalized()) : L.leg[s].knee_dir;
      const Vec3 hip = f.pelvis + f.pelvis_rot * b.offsets[kLHip + s];
      const bool reachable = (hip - a.ankle).norm() < reach * 0.995;
      leg.contact = (k_feet <= 0 && reachable) ? FootContact::Flat : FootContact::Swing;
    }
    if (t > t_imp) {
      // Lying still, breathing.
      const double br = 0.01 * std::sin(2 * kPi * 0.3 * (t + c.t0));
      f.spine[2] = f.spine[2] * rot_x(-br);
    }
    return f;
  };
  const char* dir_word = kind == FallKind::Forward ? "forward"
                         : kind == FallKind::Backward ? "backward"
                         : kind == FallKind::Collapse ? "down"
                                                      : "sideways";
  seg.slots = {{"dir", dir_word}, {"side", side_word(down_side)},
               {"end", supine ? "back" : (prone ? "front" : "side")}};
  return seg;
}

// ---- bending down ---------------------------------------------------------------------------

namespace {

struct BendPose {
  double squat_k, hinge_k, flex_k;  // per unit of bend β
};

// Smallest bend β in [0.2, 1.15] with which every goal is reached (wrist within 1.5 cm).
double solve_bend(const Ctx& c, const Stance& st, const BendPose& bp, const HandGoal* goals,
                  const bool* use, double neck) {
  auto reached = [&](double beta) {
    Posture q;
    q.squat = bp.squat_k * beta;
    q.hinge = bp.hinge_k * beta;
    q.spine_flex = bp.flex_k * beta;
    q.neck_flex = neck * beta;
    q.noise = 0;
    BodyFrame f = stand_frame(c, st, q, 0);
    for (int s = 0; s < 2; ++s) {
      if (!use[s]) continue;
      f.arm[s].goal = goals[s];
      f.arm[s].w = 1.0;
    }
    const Pose p = solve_frame(*c.body, f);
    for (int s = 0; s < 2; ++s)
      if (use[s] && (p.p[kLWrist + s] - goals[s].offset).norm() > 0.015) return false;
    return true;
  };
  double lo = 0.2, hi = 1.15;
  if (!reached(hi)) return hi;  // as deep as it goes; the hand stops short of the goal
  for (int i = 0; i < 14; ++i) {
    const double mid = 0.5 * (lo + hi);
    (reached(mid) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

Segment make_bend(ActionId a, const Ctx& c, Rng& r, const Stance& st) {
  const Body& b = *c.body;
  const Style& S = *c.style;
  const double ls = leg_scale(b);
  const Vec3 fwd = forward_dir(st.yaw), left = left_dir(st.yaw);
  Vec3 mid = 0.5 * (st.ankle[0] + st.ankle[1]);
  mid.y() = 0;
  const int hand = S.hand;
  const bool squat_style = r.chance(a == ActionId::TieShoe ? 0.55 : 0.4);
  // Per unit bend: at β = 1 a squat puts the hips near knee height with the trunk ~65° forward;
  // a stoop keeps the knees straighter (hips down ~0.2 m) with the trunk ~85° forward.
  BendPose bp = squat_style ? BendPose{0.5 * ls, 0.85, 0.3} : BendPose{0.25 * ls, 1.2, 0.5};
  Segment seg;
  seg.end = st;

  if (a == ActionId::NauseaVomiting) {
    const double hinge = r.uniform(0.45, 0.85), squat = r.uniform(0.03, 0.12) * ls;
    const double flex = r.uniform(0.2, 0.35), neck = r.uniform(0.25, 0.4);
    const bool mouth = r.chance(0.6), knee = r.chance(0.6);
    const int n = 2 + r.index(3);
    const double pre = r.uniform(0.2, 0.5), down = r.uniform(0.7, 1.0) * S.tempo;
    std::vector<double> heaves;
    double t = pre + down + r.uniform(0.2, 0.5);
    for (int i = 0; i < n; ++i) {
      heaves.push_back(t);
      t += r.uniform(0.8, 1.4);
    }
    const double up0 = t, up1 = t + r.uniform(0.8, 1.2) * S.tempo, end = up1 + r.uniform(0.3, 0.6);
    seg.duration = end;
    seg.frame = [=](double t) {
      const double e = envelope(t, pre, pre + down, up0, up1);
      double p = 0;
      for (double h : heaves) p = std::max(p, util::pulse(t, h, 0.2, 0.5));
      Posture q;
      q.hinge = hinge * e + 0.1 * p;
      q.squat = squat * e;
      q.spine_flex = flex * e + 0.2 * p;
      q.neck_flex = neck * e + 0.15 * p;
      q.shrug[0] = q.shrug[1] = 0.1 * p;
      BodyFrame f = stand_frame(c, st, q, t);
      f.arm[hand].goal = mouth ? goal(kHead, mir(hand, 0.03, -0.05, 0.15), mir(hand, 0.6, -1, 0))
                               : goal(kSpine1, mir(hand, 0.06, -0.02, 0.15), mir(hand, 0.8, -1, -0.2));
      f.arm[hand].w = e;
      if (knee) {
        const int o = 1 - hand;
        f.arm[o].goal = goal(kLKnee + o, Vec3(0, 0.10, 0.08), mir(o, 0.6, 0.3, -1));
        f.arm[o].w = e;
      }
      return f;
    };
    seg.slots = {{"hand", mouth ? "mouth" : "stomach"}, {"knee", knee ? "yes" : "no"}};
    return seg;
  }

  // Pick up / tie shoe: hands reach world goals near the floor.
  HandGoal goals[2];
  bool use[2] = {false, false};
  Slots slots;
  double hold;
  int foot = 0;
  bool both = false;
  if (a == ActionId::PickUp) {
    both = r.chance(0.35);
    // The object lies in front of the feet; the wrist grasps it 11–16 cm above the floor (the
    // hand reaches further down than the wrist joint).
    const Vec3 obj = mid + fwd * (squat_style ? r.uniform(0.15, 0.3) : r.uniform(0.2, 0.38)) * ls +
                     left * (both ? 0.0 : side_sign(hand) * r.uniform(0.0, 0.12));
    const double grasp = r.uniform(0.11, 0.16);
    for (int s = 0; s < 2; ++s) {
      if (!both && s != hand) continue;
      use[s] = true;
      Vec3 g = obj + (both ? Vec3(side_sign(s) * 0.13 * left) : Vec3(Vec3::Zero()));
      g.y() = grasp;
      goals[s] = goal(-1, g, side_sign(s) * 0.5 * left - fwd + 0.3 * Vec3::UnitY());
    }
    hold = r.uniform(0.25, 0.5);
    slots = {{"side", both ? "both" : side_word(hand)}};
  } else {
    foot = r.index(2);
    // Hands around the shoe: wrists ~17 cm above the floor, fingers at the laces.
    const Vec3 f = st.ankle[foot] + forward_dir(st.foot_yaw[foot]) * 0.06 + Vec3(0, 0.11, 0);
    for (int s = 0; s < 2; ++s) {
      use[s] = true;
      goals[s] = goal(-1, f + side_sign(s) * 0.045 * left_dir(st.foot_yaw[foot]),
                      side_sign(s) * left - 0.5 * fwd + 0.3 * Vec3::UnitY());
    }
    hold = r.uniform(2.0, 3.5) * S.tempo;
    slots = {{"side", side_word(foot)}};
  }
  const double neck = 0.35;
  const double beta = solve_bend(c, st, bp, goals, use, neck);
  const double pre = r.uniform(0.2, 0.5), down = r.uniform(0.7, 1.1) * S.tempo;
  const double up = r.uniform(0.7, 1.1) * S.tempo;
  const double carry = a == ActionId::PickUp ? r.uniform(0.4, 1.0) : 0.0;
  const double lower = a == ActionId::PickUp ? r.uniform(0.4, 0.7) : 0.0;
  const double t_down = pre + down, t_up0 = t_down + hold, t_up1 = t_up0 + up;
  const double t_carry = t_up1 + carry, t_low = t_carry + lower;
  seg.duration = t_low + r.uniform(0.2, 0.5);
  const bool pick = a == ActionId::PickUp;
  const double tie_hz = r.uniform(2.0, 3.0);
  seg.frame = [=](double t) {
    const double e = envelope(t, pre, t_down, t_up0, t_up1);
    Posture q;
    q.squat = bp.squat_k * beta * e;
    q.hinge = bp.hinge_k * beta * e;
    q.spine_flex = bp.flex_k * beta * e;
    q.neck_flex = neck * beta * e;
    BodyFrame f = stand_frame(c, st, q, t);
    const double w = pick ? envelope(t, pre + 0.3 * down, t_down, t_carry, t_low)
                          : envelope(t, pre + 0.3 * down, t_down, t_up0, t_up0 + 0.7 * up);
    for (int s = 0; s < 2; ++s) {
      if (!use[s]) continue;
      ArmSpec& arm = f.arm[s];
      arm.goal = goals[s];
      if (!pick) {
        const double k = ramp(t, t_down, t_down + 0.3) * (1 - ramp(t, t_up0 - 0.3, t_up0));
        arm.goal.offset += k * 0.015 * Vec3(std::sin(2 * kPi * tie_hz * t + s), std::cos(2 * kPi * tie_hz * t), 0);
      }
      if (pick) {
        arm.goal2 = goal(kSpine3, both ? mir(s, 0.13, -0.15, 0.30) : mir(s, 0.08, -0.15, 0.30),
                         mir(s, 1, -1, -0.3));
        arm.mix = ramp(t, t_up0 + 0.2 * up, t_up1);
      }
      arm.w = w;
    }
    return f;
  };
  seg.slots = slots;
  return seg;
}

}  // namespace oad2d::synth
