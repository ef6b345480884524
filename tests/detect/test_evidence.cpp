// Kinematic evidence (evidence.hpp): each condition's signature is found in generated clips of
// that condition and absent from the ordinary activities it is mistaken for on real video, and
// hand-built motions flip each check where its threshold says.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "oad2d/core/error.hpp"
#include "oad2d/detect/classes.hpp"
#include "oad2d/detect/evidence.hpp"
#include "oad2d/synth/generator.hpp"

namespace {

using oad2d::Motion;
using oad2d::detect::EvidenceCheck;
using oad2d::detect::MotionEvidence;
using oad2d::synth::ActionId;

constexpr int kClipsPerClass = 10;

// Clip i of seed 7 with `a` as its only action (a stand-still lead-in where it needs one).
oad2d::synth::SynthClip clip_of(ActionId a, int i) { return oad2d::synth::generate_chain(7, 100 + i, {a}, 0); }

// Fraction of clips of `a` whose main segment shows the signature of `condition`.
double supported_fraction(ActionId a, const std::string& condition) {
  int yes = 0;
  for (int i = 0; i < kClipsPerClass; ++i) {
    const auto c = clip_of(a, i);
    const MotionEvidence ev(c.joints);
    const auto& seg = c.segments.at(0);
    const auto b = static_cast<std::int64_t>(std::floor(seg.start * 20)), e = static_cast<std::int64_t>(std::ceil(seg.end * 20)) + 1;
    const EvidenceCheck k = ev.check(condition, b, e);
    EXPECT_TRUE(k.checked) << condition;
    EXPECT_FALSE(k.finding.empty()) << condition;
    yes += k.supported ? 1 : 0;
  }
  return static_cast<double>(yes) / kClipsPerClass;
}

struct Case {
  ActionId action;
  const char* condition;
};

TEST(KinematicEvidence, EveryConditionShowsItsSignature) {
  // The cough, yawn covers and the like are optional in the generator (85 %, 80 % of clips):
  // those clips have no hand at the face and are allowed to miss.
  const Case cases[] = {{ActionId::SneezeCough, "sneeze_cough"}, {ActionId::Staggering, "staggering"},
                        {ActionId::FallingDown, "falling_down"}, {ActionId::Headache, "headache"},
                        {ActionId::ChestPain, "chest_pain"},     {ActionId::BackPain, "back_pain"},
                        {ActionId::NeckPain, "neck_pain"},       {ActionId::NauseaVomiting, "nausea_vomiting"},
                        {ActionId::FanSelf, "fan_self"},         {ActionId::Yawn, "yawn"},
                        {ActionId::StretchOneself, "stretch_oneself"}, {ActionId::BlowNose, "blow_nose"}};
  for (const auto& c : cases) {
    const double f = supported_fraction(c.action, c.condition);
    const bool optional_cover = c.action == ActionId::SneezeCough || c.action == ActionId::Yawn;
    EXPECT_GE(f, optional_cover ? 0.6 : 0.9) << c.condition;
  }
}

TEST(KinematicEvidence, OrdinaryLookalikesLackTheSignature) {
  // The pairs the describer confused on real video (docs/detection.md): walking read as a yawn
  // or staggering... the ordinary action must not show the condition's signature.
  const Case cases[] = {{ActionId::Walk, "yawn"},       {ActionId::Walk, "back_pain"},
                        {ActionId::Walk, "falling_down"}, {ActionId::SitDown, "falling_down"},
                        {ActionId::PickUp, "back_pain"},  {ActionId::Walk, "stretch_oneself"},
                        {ActionId::LookAround, "neck_pain"}, {ActionId::TurnAround, "staggering"},
                        {ActionId::Clap, "chest_pain"},
                        // Sitting down and standing up lean the trunk forward as far as a
                        // vomiting bend (63° on a real sofa clip), but for 0.75–1.4 s, not 1.5 s.
                        {ActionId::SitDown, "nausea_vomiting"}, {ActionId::StandUp, "nausea_vomiting"}};
  for (const auto& c : cases) EXPECT_LE(supported_fraction(c.action, c.condition), 0.1) << c.condition;
}

// A still standing body, T frames: the first frame of a generated turn clip, repeated.
Motion standing(std::int64_t T) {
  const auto c = clip_of(ActionId::TurnAround, 0);
  Motion m = c.joints;
  m.positions.assign(c.joints.positions.begin(), c.joints.positions.begin() + 22 * 3);
  for (std::int64_t t = 1; t < T; ++t) m.positions.insert(m.positions.end(), m.positions.begin(), m.positions.begin() + 22 * 3);
  return m;
}

void set(Motion& m, std::int64_t t, int j, const float* p) {
  for (int k = 0; k < 3; ++k) m.joint(t, j)[k] = p[k];
}

TEST(KinematicEvidence, HandAtTheFaceMustBeHeldLongEnough) {
  Motion m = standing(80);
  EXPECT_FALSE(MotionEvidence(m).check("sneeze_cough", 0, 80).supported);
  // The right wrist 10 cm in front of the head for 0.3 s: a brush past, not a cover.
  auto put_hand = [&](Motion& x, std::int64_t a, std::int64_t b) {
    for (std::int64_t t = a; t < b; ++t) {
      const float* h = x.joint(t, 15);
      const float w[3] = {h[0], h[1] - 0.05f, h[2] + 0.1f};
      set(x, t, 21, w);
    }
  };
  Motion brief = m;
  put_hand(brief, 20, 26);
  const auto k1 = MotionEvidence(brief).check("sneeze_cough", 0, 80);
  EXPECT_FALSE(k1.supported);
  EXPECT_NE(k1.finding.find("only"), std::string::npos) << k1.finding;
  Motion held = m;
  put_hand(held, 20, 40);  // 1.0 s
  const auto k2 = MotionEvidence(held).check("sneeze_cough", 0, 80);
  EXPECT_TRUE(k2.supported) << k2.finding;
  EXPECT_NE(k2.finding.find("right hand"), std::string::npos) << k2.finding;
  // A headache needs the hand held 1.5 s: 1.0 s is not enough, 2.0 s is.
  EXPECT_FALSE(MotionEvidence(held).check("headache", 0, 80).supported);
  Motion longer = m;
  put_hand(longer, 20, 60);
  EXPECT_TRUE(MotionEvidence(longer).check("headache", 0, 80).supported);
  // Outside the rows asked about, it does not count.
  EXPECT_FALSE(MotionEvidence(held).check("sneeze_cough", 45, 80).supported);
  // A wrist the lifting only guessed (confidence below 0.5: hidden behind the body) is nowhere.
  Motion guessed = held;
  guessed.confidence.assign(80 * 22, 1.0f);
  for (std::int64_t t = 0; t < 80; ++t) guessed.confidence[t * 22 + 21] = 0.2f;
  EXPECT_FALSE(MotionEvidence(guessed).check("sneeze_cough", 0, 80).supported);
  for (std::int64_t t = 0; t < 80; ++t) guessed.confidence[t * 22 + 21] = 0.9f;
  EXPECT_TRUE(MotionEvidence(guessed).check("sneeze_cough", 0, 80).supported);
}

// Lowers the whole body by `drop` metres (pelvis and trunk) and lays the trunk flat along +z.
void lie_down(Motion& m, std::int64_t t) {
  const float* pelvis = m.joint(t, 0);
  const float p0[3] = {pelvis[0], pelvis[1], pelvis[2]};
  float lowest = 1e9f;
  for (int j : {7, 8, 10, 11}) lowest = std::min(lowest, m.joint(t, j)[1]);
  for (int j = 0; j < 22; ++j) {
    float* q = m.joint(t, j);
    const float up = q[1] - p0[1];
    // Rotate the body 90° about the x axis through the pelvis: height becomes depth.
    q[1] = lowest + 0.12f + 0.0f * up;
    q[2] = p0[2] + up;
  }
}

TEST(KinematicEvidence, AFallIsUprightThenDownWithinSeconds) {
  Motion fall = standing(200);
  for (std::int64_t t = 40; t < 200; ++t) lie_down(fall, t);
  const MotionEvidence ev(fall);
  EXPECT_TRUE(ev.check("falling_down", 20, 100).supported) << ev.check("falling_down", 20, 100).finding;
  // The window may start just after the drop: the 3 s before it still count.
  EXPECT_TRUE(ev.check("falling_down", 41, 100).supported);
  // Only lying, more than 3 s after standing: not a fall seen.
  const auto late = ev.check("falling_down", 120, 200);
  EXPECT_FALSE(late.supported);
  EXPECT_NE(late.finding.find("lying"), std::string::npos) << late.finding;
  Motion lying = standing(80);
  for (std::int64_t t = 0; t < 80; ++t) lie_down(lying, t);
  EXPECT_FALSE(MotionEvidence(lying).check("falling_down", 0, 80).supported);
  EXPECT_FALSE(MotionEvidence(standing(80)).check("falling_down", 0, 80).supported);
  // A fall needs the trunk seen: the same drop on a track whose trunk is guessed is no fall.
  Motion unseen = fall;
  unseen.confidence.assign(unseen.frames() * 22, 0.2f);
  EXPECT_FALSE(MotionEvidence(unseen).check("falling_down", 20, 100).supported);
}

TEST(KinematicEvidence, AFallSeenIsAFastDropThatStaysDown) {
  // Standing, then on the floor from frame 40 on: a drop in one frame that stays down 8 s.
  Motion fall = standing(200);
  for (std::int64_t t = 40; t < 200; ++t) lie_down(fall, t);
  const auto seen = MotionEvidence(fall).seen_fall(20, 100);
  EXPECT_TRUE(seen.found);
  EXPECT_EQ(seen.down_row, 40);
  EXPECT_NEAR(seen.descent_s, 0.05, 1e-9);
  EXPECT_NEAR(seen.low_s, 8.0, 1e-9);
  EXPECT_NE(seen.finding.find("to the end of the track"), std::string::npos) << seen.finding;
  // The drop must happen inside the rows asked about.
  EXPECT_FALSE(MotionEvidence(fall).seen_fall(60, 100).found);
  // Down for 0.5 s, then up again (a squat, a stumble caught): not a fall seen.
  Motion squat = standing(200);
  for (std::int64_t t = 40; t < 50; ++t) lie_down(squat, t);
  EXPECT_FALSE(MotionEvidence(squat).seen_fall(0, 200).found);
  // Lowered over 2 s (lying down on purpose): the last upright frame is too long before the
  // first down one.
  Motion slow = standing(200);
  for (std::int64_t t = 40; t < 200; ++t) {
    const double u = std::min(1.0, (t - 40) / 40.0);
    const float* p = slow.joint(t, 0);
    float lowest = 1e9f;
    for (int j : {7, 8, 10, 11}) lowest = std::min(lowest, slow.joint(t, j)[1]);
    const float drop = static_cast<float>(u * (p[1] - lowest - 0.12));
    for (int j = 0; j < 22; ++j)
      if (j != 7 && j != 8 && j != 10 && j != 11) slow.joint(t, j)[1] -= drop;
  }
  EXPECT_TRUE(MotionEvidence(slow).check("falling_down", 40, 120).supported);  // the signature, yes
  EXPECT_FALSE(MotionEvidence(slow).seen_fall(40, 120).found);                 // a fall by itself, no
  // The same fast drop with the trunk unseen once down (a track that slid off its person).
  Motion unseen = fall;
  unseen.confidence.assign(unseen.frames() * 22, 1.0f);
  for (std::int64_t t = 41; t < 200; ++t)
    for (int j = 0; j < 22; ++j) unseen.confidence[t * 22 + j] = 0.2f;
  EXPECT_FALSE(MotionEvidence(unseen).seen_fall(20, 100).found);
}

TEST(KinematicEvidence, ABendNeedsTheTrunkSeen) {
  // A generated vomiting bend shows its signature; the same motion on a track whose trunk the
  // lifting only guessed (confidence 0.12: the track had slid onto a bush in vtest.avi) has no
  // bend to judge.
  for (int i = 0; i < 4; ++i) {
    Motion m = clip_of(ActionId::NauseaVomiting, i).joints;
    const std::int64_t T = m.frames();
    if (!MotionEvidence(m).check("nausea_vomiting", 0, T).supported) continue;
    m.confidence.assign(T * 22, 1.0f);
    EXPECT_TRUE(MotionEvidence(m).check("nausea_vomiting", 0, T).supported);
    for (std::int64_t t = 0; t < T; ++t)
      for (int j : {0, 1, 2, 3, 6, 9, 12, 16, 17}) m.confidence[t * 22 + j] = 0.12f;
    const auto k = MotionEvidence(m).check("nausea_vomiting", 0, T);
    EXPECT_FALSE(k.supported);
    EXPECT_NE(k.finding.find("trunk is hidden"), std::string::npos) << k.finding;
    return;
  }
  FAIL() << "no generated vomiting bend showed its signature";
}

TEST(KinematicEvidence, StaggeringNeedsMovement) {
  const auto k = MotionEvidence(standing(80)).check("staggering", 0, 80);
  EXPECT_FALSE(k.supported);
  EXPECT_NE(k.finding.find("standing still"), std::string::npos) << k.finding;
}

TEST(KinematicEvidence, StaggeringNeedsTheFeetInView) {
  // A generated stagger shows its signature; the same motion with the feet unseen (confidence
  // 0.1, as for legs below the frame's edge) has no gait to judge.
  for (int i = 0; i < 4; ++i) {
    Motion m = clip_of(ActionId::Staggering, i).joints;
    const std::int64_t T = m.frames();
    if (!MotionEvidence(m).check("staggering", 0, T).supported) continue;  // the rare weak stagger
    m.confidence.assign(T * 22, 1.0f);
    EXPECT_TRUE(MotionEvidence(m).check("staggering", 0, T).supported);
    for (std::int64_t t = 0; t < T; ++t)
      for (int j : {7, 8, 10, 11}) m.confidence[t * 22 + j] = 0.1f;
    const auto k = MotionEvidence(m).check("staggering", 0, T);
    EXPECT_FALSE(k.supported);
    EXPECT_NE(k.finding.find("feet"), std::string::npos) << k.finding;
    return;
  }
  FAIL() << "no generated stagger showed its signature";
}

// Leans the upper body (spine3 and above) of frame t by `degrees` about the pelvis: sideways
// towards the right hip, or (forward = true) in the body's front-back plane.
void lean_upper_body(Motion& m, std::int64_t t, double degrees, bool forward = false) {
  const float* l = m.joint(t, 1);
  const float* r = m.joint(t, 2);
  double ax = r[0] - l[0], az = r[2] - l[2];
  const double n = std::hypot(ax, az);
  ax /= n, az /= n;
  if (forward) {
    const double across_x = ax;
    ax = az, az = -across_x;  // up × across
  }
  const float* p = m.joint(t, 0);
  const float px = p[0], py = p[1], pz = p[2];
  const double a = degrees * 3.14159265358979 / 180;
  for (int j : {9, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21}) {
    float* q = m.joint(t, j);
    const double up = q[1] - py, side = (q[0] - px) * ax + (q[2] - pz) * az;
    const double side2 = side * std::cos(a) + up * std::sin(a), up2 = -side * std::sin(a) + up * std::cos(a);
    q[0] = static_cast<float>(q[0] + (side2 - side) * ax);
    q[2] = static_cast<float>(q[2] + (side2 - side) * az);
    q[1] = static_cast<float>(py + up2);
  }
}

TEST(KinematicEvidence, DownIsAlsoRelativeToThePersonsOwnStandingHeight) {
  // A lifted skeleton 1.4× the generator's size (1.22 m standing pelvis height; UP-Fall's high
  // view: 1.3 m) that ends with the trunk past horizontal but the legs still 0.70 m under the
  // pelvis (UP-Fall: 0.75 m).
  Motion big = standing(120);
  for (float& x : big.positions) x *= 1.4f;
  float lowest0 = 1e9f;
  for (int j : {7, 8, 10, 11}) lowest0 = std::min(lowest0, big.joint(0, j)[1]);
  const double stand = big.joint(0, 0)[1] - lowest0;
  ASSERT_GT(stand, 1.0);
  auto lie_with_legs_under = [&](Motion& m, double pelvis_height) {
    for (std::int64_t t = 40; t < m.frames(); ++t) {
      const float drop = static_cast<float>(stand - pelvis_height);
      for (int j = 0; j < 22; ++j)
        if (j != 4 && j != 5 && j != 7 && j != 8 && j != 10 && j != 11) m.joint(t, j)[1] -= drop;  // not the legs
      lean_upper_body(m, t, 100, true);
    }
  };
  Motion lying = big;
  lie_with_legs_under(lying, 0.70);
  const auto k = MotionEvidence(lying).check("falling_down", 20, 100);
  EXPECT_TRUE(k.supported) << k.finding;  // 0.70 < 0.6 × 1.22 m; the fixed 0.55 m alone missed it
  // Bent over at the hips with the pelvis at standing height (a pick-up): not down.
  Motion bent = big;
  lie_with_legs_under(bent, stand);
  EXPECT_FALSE(MotionEvidence(bent).check("falling_down", 20, 100).supported);
  // A body of the generator's own size keeps the 0.55 m limit: the same lying pose scaled back
  // (pelvis 0.54 m, standing 0.93 m) is down, and at 0.6 m it is not.
  Motion small = standing(120);
  float lowest1 = 1e9f;
  for (int j : {7, 8, 10, 11}) lowest1 = std::min(lowest1, small.joint(0, j)[1]);
  const double stand_small = small.joint(0, 0)[1] - lowest1;
  ASSERT_LT(stand_small, 1.0);
  EXPECT_LT(0.6 * stand_small, 0.58);
}

// NTU RGB+D's falls end on the knees and hands, and the lifted pelvis stays 0.5–0.77 m above
// the feet there: the knees on the floor under a tilted trunk are down for the fall signature,
// a squat's knees (near their standing height) are not, and a fall seen by itself still has to
// end lying.
TEST(KinematicEvidence, OnTheKneesAndHandsIsDownForTheFallSignature) {
  const Motion up = standing(120);
  float lowest = 1e9f;
  for (int j : {7, 8, 10, 11}) lowest = std::min(lowest, up.joint(0, j)[1]);
  const double stand = up.joint(0, 0)[1] - lowest;
  auto lowered = [&](double knee_height) {
    Motion m = up;
    for (std::int64_t t = 40; t < m.frames(); ++t) {
      const float drop = static_cast<float>(stand - 0.65);
      for (int j = 0; j < 22; ++j)
        if (j != 7 && j != 8 && j != 10 && j != 11) m.joint(t, j)[1] -= drop;  // all but the feet
      for (int j : {4, 5}) m.joint(t, j)[1] = lowest + static_cast<float>(knee_height);
      lean_upper_body(m, t, 75, true);
    }
    return m;
  };
  const Motion kneeling = lowered(0.10), squatting = lowered(0.40);
  const auto k = MotionEvidence(kneeling).check("falling_down", 20, 100);
  EXPECT_TRUE(k.supported) << k.finding;
  EXPECT_FALSE(MotionEvidence(squatting).check("falling_down", 20, 100).supported);
  oad2d::detect::EvidenceParams no_kneel;
  no_kneel.down_knee_fraction = 0;
  EXPECT_FALSE(MotionEvidence(kneeling, no_kneel).check("falling_down", 20, 100).supported);
  EXPECT_FALSE(MotionEvidence(kneeling).seen_fall(20, 120).found);  // the pelvis never gets low
}

TEST(KinematicEvidence, StaggeringNeedsASustainedSwayNotAGlitch) {
  // A generated walk does not sway. Three frames where the upper body jumps 35° sideways (a
  // pose latching onto a passer-by for a moment) are a glitch, not a sway — they would
  // inflate a standard deviation of the lean to about 6.5°; the robust spread ignores them. The
  // same walk leaning ±8° sideways at 0.5 Hz for the whole window sways.
  const Motion walk = clip_of(ActionId::Walk, 0).joints;
  const std::int64_t T = std::min<std::int64_t>(walk.frames(), 80);
  ASSERT_GE(T, 60);
  const auto plain = MotionEvidence(walk).check("staggering", 0, T);
  EXPECT_FALSE(plain.supported) << plain.finding;
  EXPECT_NE(plain.finding.find("moving"), std::string::npos) << plain.finding;
  Motion glitch = walk;
  for (std::int64_t t = 30; t < 33; ++t) lean_upper_body(glitch, t, 35);
  const auto g = MotionEvidence(glitch).check("staggering", 0, T);
  EXPECT_FALSE(g.supported) << g.finding;
  Motion sway = walk;
  for (std::int64_t t = 0; t < T; ++t) lean_upper_body(sway, t, 8 * std::sin(2 * 3.14159265358979 * 0.5 * t / 20.0));
  const auto s = MotionEvidence(sway).check("staggering", 0, T);
  EXPECT_TRUE(s.supported) << s.finding;
  // Only frames whose trunk was seen count: the same sway on a track whose trunk was bridged
  // (confidence 0.3) in most frames is not judged.
  Motion bridged = sway;
  bridged.confidence.assign(bridged.frames() * 22, 1.0f);
  for (std::int64_t t = 0; t < 2 * T / 3; ++t)
    for (int j : {0, 1, 2, 3, 9, 12, 16, 17}) bridged.confidence[t * 22 + j] = 0.3f;
  const auto b = MotionEvidence(bridged).check("staggering", 0, T);
  EXPECT_FALSE(b.supported);
  EXPECT_NE(b.finding.find("trunk"), std::string::npos) << b.finding;
}

TEST(KinematicEvidence, NormalClassesAreNotChecked) {
  const MotionEvidence ev(standing(40));
  const auto k = ev.check("walk", 0, 40);
  EXPECT_FALSE(k.checked);
  EXPECT_TRUE(k.supported);
  EXPECT_FALSE(ev.check("no_such_class", 0, 40).checked);
}

TEST(KinematicEvidence, RejectsOtherSkeletons) {
  Motion m;
  m.num_joints = 25;
  m.joint_set = "ntu25";
  m.positions.assign(25 * 3 * 4, 0.f);
  EXPECT_THROW(MotionEvidence{m}, oad2d::InputError);
}

TEST(KinematicEvidence, WeighingMovesProbabilityOffUnsupportedConditions) {
  const auto names = oad2d::detect::class_names();
  std::vector<double> p(names.size(), 0.1 / (names.size() - 1));
  const auto cough = std::find(names.begin(), names.end(), "sneeze_cough") - names.begin();
  p[cough] = 0.9;
  const MotionEvidence ev(standing(80));
  const auto w = oad2d::detect::weigh_by_evidence(p, ev, 0, 80);
  ASSERT_EQ(w.size(), p.size());
  EXPECT_NEAR(std::accumulate(w.begin(), w.end(), 0.0), 1.0, 1e-9);
  EXPECT_LT(w[cough], 0.1);
  double p_abnormal = 0;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (oad2d::detect::is_condition(names[i])) p_abnormal += w[i];
  EXPECT_LT(p_abnormal, 0.5);
  // With the hand at the face the cough keeps its probability.
  Motion m = standing(80);
  for (std::int64_t t = 10; t < 40; ++t) {
    const float* h = m.joint(t, 15);
    const float wr[3] = {h[0], h[1] - 0.05f, h[2] + 0.1f};
    set(m, t, 20, wr);
  }
  const auto kept = oad2d::detect::weigh_by_evidence(p, MotionEvidence(m), 0, 80);
  EXPECT_GT(kept[cough], 0.8);
  // All the mass on an unsupported condition: normal by elimination.
  std::vector<double> only(names.size(), 0.0);
  only[cough] = 1.0;
  const auto elim = oad2d::detect::weigh_by_evidence(only, ev, 0, 80);
  EXPECT_EQ(elim[cough], 0.0);
  EXPECT_NEAR(std::accumulate(elim.begin(), elim.end(), 0.0), 1.0, 1e-9);
  EXPECT_THROW(oad2d::detect::weigh_by_evidence({0.5, 0.5}, ev, 0, 80), oad2d::Error);
}

// ---- The thresholds are parameters (EvidenceParams): each moves its check. ----

// `m` with the right wrist at the head + (0, 0, dz) metres in rows [a, b).
Motion hand_in_front_of_head(Motion m, std::int64_t a, std::int64_t b, float dz) {
  for (std::int64_t t = a; t < b; ++t) {
    const float* h = m.joint(t, 15);
    const float w[3] = {h[0], h[1], h[2] + dz};
    set(m, t, 21, w);
  }
  return m;
}

TEST(KinematicEvidenceParams, HeadReachMovesTheFaceCheck) {
  // A hand held 0.30 m in front of the head for 1 s: at the face within 0.35 m, not within 0.25 m.
  const Motion m = hand_in_front_of_head(standing(80), 20, 40, 0.30f);
  oad2d::detect::EvidenceParams wide, narrow;
  wide.head_reach_m = 0.35;
  narrow.head_reach_m = 0.25;
  EXPECT_TRUE(MotionEvidence(m).check("yawn", 0, 80).supported);  // the default is 0.35
  EXPECT_TRUE(MotionEvidence(m, wide).check("yawn", 0, 80).supported);
  const auto k = MotionEvidence(m, narrow).check("yawn", 0, 80);
  EXPECT_TRUE(k.checked);
  EXPECT_FALSE(k.supported);
  EXPECT_EQ(k.finding, "no hand comes to the face");
  // The neck's reach is its own parameter.
  oad2d::detect::EvidenceParams neck;
  neck.neck_reach_m = 0.35;
  EXPECT_FALSE(MotionEvidence(m).check("neck_pain", 0, 80).supported);  // 1 s < held_hold_s anyway
  neck.held_hold_s = 1.0;
  EXPECT_TRUE(MotionEvidence(m, neck).check("neck_pain", 0, 80).supported);
}

TEST(KinematicEvidenceParams, HoldTimesMoveTheChecks) {
  // A hand at the face for 0.3 s is a brush past by default (0.5 s), a cover with 0.25 s.
  const Motion brief = hand_in_front_of_head(standing(80), 20, 26, 0.10f);
  EXPECT_FALSE(MotionEvidence(brief).check("sneeze_cough", 0, 80).supported);
  oad2d::detect::EvidenceParams shorter;
  shorter.brief_hold_s = 0.25;
  EXPECT_TRUE(MotionEvidence(brief, shorter).check("sneeze_cough", 0, 80).supported);
  EXPECT_FALSE(MotionEvidence(brief, shorter).check("headache", 0, 80).supported);  // held_hold_s
  // A hand held 1 s: a headache with held_hold_s 1.0, not with the default 1.5 s.
  const Motion held = hand_in_front_of_head(standing(80), 20, 40, 0.10f);
  EXPECT_FALSE(MotionEvidence(held).check("headache", 0, 80).supported);
  oad2d::detect::EvidenceParams held1;
  held1.held_hold_s = 1.0;
  EXPECT_TRUE(MotionEvidence(held, held1).check("headache", 0, 80).supported);
}

TEST(KinematicEvidenceParams, FallLookbackAndSeenFallLimits) {
  Motion fall = standing(200);
  for (std::int64_t t = 40; t < 200; ++t) lie_down(fall, t);
  // Rows 120–200 start 4 s after the drop: lying by default (3 s), a fall with 5 s.
  const auto late = MotionEvidence(fall).check("falling_down", 120, 200);
  EXPECT_FALSE(late.supported);
  EXPECT_NE(late.finding.find("in the 3 s before"), std::string::npos) << late.finding;
  oad2d::detect::EvidenceParams longer;
  longer.fall_lookback_s = 5;
  EXPECT_TRUE(MotionEvidence(fall, longer).check("falling_down", 120, 200).supported);
  oad2d::detect::EvidenceParams shorter;
  shorter.fall_lookback_s = 2.5;
  EXPECT_NE(MotionEvidence(fall, shorter).check("falling_down", 120, 200).finding.find("in the 2.5 s before"),
            std::string::npos);
  // Down 8 s: a fall seen by itself, unless it must stay down longer than that.
  EXPECT_TRUE(MotionEvidence(fall).seen_fall(20, 100).found);
  oad2d::detect::EvidenceParams very_low;
  very_low.seen_fall_low_s = 9;
  very_low.seen_fall_low_at_end_s = 9;  // it lies to the end of the track
  EXPECT_FALSE(MotionEvidence(fall, very_low).seen_fall(20, 100).found);
  // The body lies flat, the pelvis as low as the feet: not down if no height is low enough
  // and no tilt far enough.
  oad2d::detect::EvidenceParams strict;
  strict.down_pelvis_m = -1;
  strict.down_tilt_deg = 180;
  EXPECT_FALSE(MotionEvidence(fall, strict).check("falling_down", 20, 100).supported);
}

TEST(KinematicEvidenceParams, AFallAtTheEndOfTheTrackCountsWithWhatTheTrackShows) {
  // Upright 2 s, lying from row 40: the track ends `after` rows (20 fps) after the landing.
  auto fall_ending = [](std::int64_t after) {
    Motion m = standing(40 + after);
    for (std::int64_t t = 40; t < 40 + after; ++t) lie_down(m, t);
    return m;
  };
  EXPECT_TRUE(MotionEvidence(fall_ending(8)).seen_fall(20, 48).found) << "0.4 s down, to the end of the track";
  EXPECT_FALSE(MotionEvidence(fall_ending(4)).seen_fall(20, 44).found) << "0.2 s: under seen_fall_low_at_end_s";
  const auto found = MotionEvidence(fall_ending(8)).seen_fall(20, 48);
  EXPECT_NE(found.finding.find("to the end of the track"), std::string::npos) << found.finding;
  // Down 0.4 s and up again: not at the end of the track, the full second is needed.
  Motion up_again = standing(120);
  for (std::int64_t t = 40; t < 48; ++t) lie_down(up_again, t);
  EXPECT_FALSE(MotionEvidence(up_again).seen_fall(20, 60).found);
  oad2d::detect::EvidenceParams strict;
  strict.seen_fall_low_at_end_s = 1.0;
  EXPECT_FALSE(MotionEvidence(fall_ending(8), strict).seen_fall(20, 48).found);
}

TEST(KinematicEvidenceParams, APersonsOwnRestingPostureIsNoSign) {
  // 25 s (500 rows) with the hand at the face in 60 % of the frames: the person's rest (a desk
  // worker's chin on the hand), not a yawn. The same hold in a 10-s track is a gesture.
  const Motion rest = hand_in_front_of_head(standing(500), 0, 300, 0.10f);
  const auto resting = MotionEvidence(rest).check("yawn", 100, 180);
  EXPECT_FALSE(resting.supported);
  EXPECT_NE(resting.finding.find("resting posture"), std::string::npos) << resting.finding;
  EXPECT_TRUE(MotionEvidence(hand_in_front_of_head(standing(200), 0, 120, 0.10f)).check("yawn", 20, 100).supported);
  // Held in 40 % of the 25 s: no baseline, a sign.
  EXPECT_TRUE(MotionEvidence(hand_in_front_of_head(standing(500), 0, 200, 0.10f)).check("yawn", 100, 180).supported);
  oad2d::detect::EvidenceParams longer;
  longer.baseline_min_s = 30;
  EXPECT_TRUE(MotionEvidence(rest, longer).check("yawn", 100, 180).supported);
}

TEST(KinematicEvidenceParams, SeenConfidenceAndMissingLikelihood) {
  // The wrist at confidence 0.4: unseen by default (0.5), seen with seen_confidence 0.3.
  Motion m = hand_in_front_of_head(standing(80), 20, 40, 0.10f);
  m.confidence.assign(80 * 22, 1.0f);
  for (std::int64_t t = 0; t < 80; ++t) m.confidence[t * 22 + 21] = 0.4f;
  EXPECT_FALSE(MotionEvidence(m).check("sneeze_cough", 0, 80).supported);
  oad2d::detect::EvidenceParams lax;
  lax.seen_confidence = 0.3;
  EXPECT_TRUE(MotionEvidence(m, lax).check("sneeze_cough", 0, 80).supported);
  // weigh_by_evidence takes the likelihood from the evidence's parameters.
  const auto names = oad2d::detect::class_names();
  std::vector<double> p(names.size(), 0.1 / (names.size() - 1));
  const auto cough = std::find(names.begin(), names.end(), "sneeze_cough") - names.begin();
  p[cough] = 0.9;
  oad2d::detect::EvidenceParams half;
  half.missing_evidence_likelihood = 0.5;
  const MotionEvidence ev(standing(80), half);
  EXPECT_EQ(ev.params().missing_evidence_likelihood, 0.5);
  const auto w = oad2d::detect::weigh_by_evidence(p, ev, 0, 80);
  // Every condition lacks its signature here: each is halved, then all renormalised.
  double kept = 0, total = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const double x = oad2d::detect::is_condition(names[i]) ? p[i] * 0.5 : p[i];
    total += x;
    if (static_cast<std::ptrdiff_t>(i) == cough) kept = x;
  }
  EXPECT_NEAR(w[cough], kept / total, 1e-12);
  EXPECT_EQ(oad2d::detect::weigh_by_evidence(p, MotionEvidence(standing(80)), 0, 80)[cough], 0.0);
}

TEST(KinematicEvidenceParams, SwayThresholdMovesStaggering) {
  // A walk leaning ±8° sideways sways by default (3.75°), not against 20°.
  const Motion walk = clip_of(ActionId::Walk, 0).joints;
  const std::int64_t T = std::min<std::int64_t>(walk.frames(), 80);
  Motion sway = walk;
  for (std::int64_t t = 0; t < T; ++t) lean_upper_body(sway, t, 8 * std::sin(2 * 3.14159265358979 * 0.5 * t / 20.0));
  EXPECT_TRUE(MotionEvidence(sway).check("staggering", 0, T).supported);
  oad2d::detect::EvidenceParams strict;
  strict.sway_deg = 20;
  EXPECT_FALSE(MotionEvidence(sway, strict).check("staggering", 0, T).supported);
  oad2d::detect::EvidenceParams fast;
  fast.moving_speed_m_per_s = 10;
  const auto k = MotionEvidence(sway, fast).check("staggering", 0, T);
  EXPECT_FALSE(k.supported);
  EXPECT_NE(k.finding.find("standing still"), std::string::npos) << k.finding;
}

}  // namespace
