// A fall onto the knees and hands (contract in actions.hpp).
//
// Why a program of its own: the topples of make_fall are near free falls (0.15–0.3 s) that end
// lying. Real falls are often not: the knees give way, the body drops over 0.4–1.2 s, lands on
// the knees and goes forward onto the hands. NTU RGB+D's A043 "falling down" is this fall in
// every take (docs/benchmark.md), and the describer, which had only seen topples, read it as
// "rises from a chair": a forward lean with bent knees is how its stand-ups begin.
//
// Geometry, in the heading frame: the knees land about under where the feet stood (a little
// ahead), the shins lie on the floor behind them with the feet stretched (toes back), the
// thighs end near vertical under the hips, the trunk pitches forward until the hands reach the
// floor below the shoulders. The body then stays on all fours, breathing.
#include <algorithm>
#include <cmath>

#include "oad2d/synth/action_util.hpp"
#include "oad2d/synth/actions.hpp"

namespace oad2d::synth {

namespace {

using util::goal;

// The knee joint centre when kneeling: about the kneecap's half thickness above the floor
// (the solver keeps knees ≥ 5 cm up).
constexpr double kKneelKneeHeight = 0.06;
// The stretched foot's ankle joint above the floor, toes back (between prone lying's 3 cm over
// ankle height and the flat foot's).
constexpr double kKneelAnkleLift = 0.02;

// Frame `a` moved towards `b` by k ∈ [0,1]: positions and the arms' FK description
// interpolated, rotations slerped; the arms take b's goals with b's weight scaled by arm_k.
BodyFrame blend_frames(const BodyFrame& a, const BodyFrame& b, double k, double arm_k) {
  BodyFrame f = b;
  f.lower_pelvis_to_reach = false;
  f.pelvis = a.pelvis + k * (b.pelvis - a.pelvis);
  f.pelvis_rot = slerp_mat(a.pelvis_rot, b.pelvis_rot, k);
  for (int i = 0; i < 3; ++i) f.spine[i] = slerp_mat(a.spine[i], b.spine[i], k);
  f.neck = slerp_mat(a.neck, b.neck, k);
  for (int s = 0; s < 2; ++s) {
    f.collar[s] = slerp_mat(a.collar[s], b.collar[s], k);
    ArmSpec& arm = f.arm[s];
    const Vec3 dir = a.arm[s].dir + k * (b.arm[s].dir - a.arm[s].dir);
    const Vec3 bend = a.arm[s].bend + k * (b.arm[s].bend - a.arm[s].bend);
    arm.dir = dir.norm() > 1e-6 ? Vec3(dir.normalized()) : b.arm[s].dir;
    arm.bend = bend.norm() > 1e-6 ? Vec3(bend.normalized()) : b.arm[s].bend;
    arm.flex = lerp(a.arm[s].flex, b.arm[s].flex, k);
    arm.w = arm_k * b.arm[s].w;
  }
  return f;
}

struct KneelPlan {
  BodyFrame knees;  // just landed on the knees: trunk part-way forward, hands reaching
  BodyFrame fours;  // on all fours
};

// The two landing frames, from the stance the fall starts in.
KneelPlan plan_kneel(const Body& b, Rng& r, const Stance& st) {
  const Mat3 H = heading(st.yaw);
  const Vec3 fwd = forward_dir(st.yaw);
  const double ahead = r.uniform(0.0, 0.15), trunk = r.uniform(1.0, 1.35);
  KneelPlan plan;
  BodyFrame& F = plan.fours;
  F.lower_pelvis_to_reach = false;
  F.pelvis_rot = H * rot_x(trunk);
  set_spine(F, r.uniform(0.1, 0.35), r.uniform(-0.05, 0.05), r.uniform(-0.1, 0.1));
  set_neck(F, -r.uniform(0.2, 0.6), 0.0, r.uniform(-0.3, 0.3));
  Vec3 hips_mid = Vec3::Zero(), offsets_mid = Vec3::Zero();
  Vec3 knee[2];
  for (int s = 0; s < 2; ++s) {
    knee[s] = st.ankle[s] + ahead * fwd;
    knee[s].y() = kKneelKneeHeight;
    // Thighs near vertical (a little forward of the hips), shins flat behind the knees.
    const Vec3 hip = knee[s] + Vec3(0, b.thigh[s] * 0.97, 0) - 0.2 * b.thigh[s] * fwd;
    hips_mid += 0.5 * hip;
    offsets_mid += 0.5 * (F.pelvis_rot * b.offsets[kLHip + s]);
    const double drop = b.ankle_height + kKneelAnkleLift - kKneelKneeHeight;
    Vec3 ankle = knee[s] - std::sqrt(std::max(0.0, b.shank[s] * b.shank[s] - drop * drop)) * fwd;
    ankle.y() = b.ankle_height + kKneelAnkleLift;
    F.leg[s].ankle = ankle;
    F.leg[s].foot = H * rot_x(r.uniform(2.3, 2.7));  // toes back along the floor
    F.leg[s].knee_dir = fwd;
    F.leg[s].contact = FootContact::Swing;
  }
  F.pelvis = hips_mid - offsets_mid;
  // Hands on the floor below the shoulders, a little ahead, elbows out and back.
  const Pose P = solve_frame(b, F);
  for (int s = 0; s < 2; ++s) {
    Vec3 w = P.p[kLShoulder + s] + r.uniform(0.0, 0.12) * fwd;
    w.y() = 0.04;
    F.arm[s].goal = goal(-1, w, -fwd + side_sign(s) * (H * Vec3::UnitX()));
    F.arm[s].w = 1.0;
  }
  // Landing on the knees: the same legs, the trunk only part-way forward, hands not down yet.
  BodyFrame& K = plan.knees;
  K = F;
  K.pelvis_rot = H * rot_x(0.45 * trunk);
  for (int i = 0; i < 3; ++i) K.spine[i] = slerp_mat(Mat3::Identity(), F.spine[i], 0.5);
  const Vec3 hips_k = hips_mid + 0.1 * b.thigh[0] * fwd;
  Vec3 off_k = Vec3::Zero();
  for (int s = 0; s < 2; ++s) off_k += 0.5 * (K.pelvis_rot * b.offsets[kLHip + s]);
  K.pelvis = hips_k - off_k;
  for (int s = 0; s < 2; ++s) {  // the arms reach forward and down to break the fall
    K.arm[s].dir = (fwd - Vec3::UnitY()).normalized();
    K.arm[s].flex = 0.3;
    K.arm[s].bend = (fwd + Vec3::UnitY()).normalized();
  }
  return plan;
}

// Pelvis descent fraction over the drop: accelerating, landing with speed (a fall, not a kneel).
double drop_fraction(double u) { return 1.0 - std::cos(0.5 * kPi * clamp01(u)); }

}  // namespace

Segment make_fall_to_knees(const Ctx& c, Rng& r, const Stance& st) {
  const Body& b = *c.body;
  const Style& S = *c.style;
  const double pre = r.uniform(0.3, 0.9), buckle = r.uniform(0.1, 0.3) * S.tempo;
  const double drop_s = r.uniform(0.4, 1.2), forward_s = r.uniform(0.15, 0.5);
  const double post = r.uniform(0.8, 2.0);
  const KneelPlan plan = plan_kneel(b, r, st);

  // The knees give way: a small squat and a forward lean by the end of the buckle.
  auto buckle_posture = [=](double t) {
    const double k = ramp(t, pre, pre + buckle);
    Posture q;
    q.squat = 0.05 * k;
    q.hinge = 0.1 * k;
    q.neck_flex = 0.2 * k;
    return q;
  };
  const double t_d = pre + buckle, t_k = t_d + drop_s, t_h = t_k + forward_s;

  Segment seg;
  seg.duration = t_h + post;
  seg.end.support = Support::Lying;
  seg.end.yaw = st.yaw;
  seg.end.rest = plan.fours;
  seg.frame = [=](double t) {
    if (t <= t_d) return stand_frame(c, st, buckle_posture(t), t);
    const BodyFrame A = stand_frame(c, st, buckle_posture(t_d), t);
    if (t <= t_k) {
      BodyFrame f = blend_frames(A, plan.knees, drop_fraction((t - t_d) / drop_s), 0.0);
      // Feet leave the floor in the second half of the drop, sliding back as the shins come
      // down; the knees point forward throughout.
      const double k_feet = smoothstep(ramp(t, t_d + 0.5 * drop_s, t_k));
      for (int s = 0; s < 2; ++s) {
        LegSpec& leg = f.leg[s];
        leg.ankle = A.leg[s].ankle + k_feet * (plan.knees.leg[s].ankle - A.leg[s].ankle);
        leg.foot = slerp_mat(A.leg[s].foot, plan.knees.leg[s].foot, k_feet);
        leg.contact = k_feet <= 0 ? FootContact::Flat : FootContact::Swing;
      }
      return f;
    }
    BodyFrame f = blend_frames(plan.knees, plan.fours, smoothstep((t - t_k) / forward_s),
                               smoothstep(ramp(t, t_k, t_h)));
    if (t > t_h) {  // on all fours, breathing
      const double br = 0.01 * std::sin(2 * kPi * 0.35 * (t + c.t0));
      f.spine[2] = f.spine[2] * rot_x(-br);
    }
    return f;
  };
  seg.slots = {{"dir", "knees"}, {"end", "knees"}};
  return seg;
}

}  // namespace oad2d::synth
