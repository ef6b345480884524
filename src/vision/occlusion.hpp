#pragma once
// Occlusion completion for one tracked person: joints that the landmark model marks as hidden
// (visibility below a threshold), that fall outside the frame, or — when the whole person is
// lost for a few frames — all joints, are carried forward from the previous frame instead of
// taken from the model's guess.
//
// For a hidden joint j with previous position q (image pixels):
//   flow        d_flow  = propagate(q) − q, with the BACKWARD flow of the current frame
//                         (optical_flow.hpp: solves q' + F(q') = q); unavailable outside the
//                         flow field
//   kinematics  d_prior = the displacement of the nearest observed joint along the skeleton
//                         (breadth-first over BlazePose-33's bones), else the median
//                         displacement of all observed joints, else the joint's own damped
//                         constant velocity
//   fusion      d = w·d_flow + (1 − w)·d_prior,  w = exp(−|d_flow − d_prior|² / 2σ²),
//                         σ = flow_sigma × person size (≥ 1.5 px): flow that disagrees with the
//                         body's motion is flow of the occluder, not of the limb
//   p_prop = q + d; the model's own estimate comes back in as the occlusion lasts:
//               p = (1 − γ)·p_prop + γ·p_model,  γ = 1 − keep^age
//   bones       the length to the joint it was propagated from is kept within ± bone_slack of
//               that bone's running length (EMA over frames where both ends were observed)
//   confidence  the last observed visibility × decay^age; inferred = true
// Observed joints pass through (confidence = visibility). A joint hidden for more than
// max_inferred_frames is no longer propagated: the model's estimate is used, still flagged
// inferred with its (small) confidence.
//
// Appearance check (when the grey frame is given): BlazePose often still calls a joint
// visible when something has moved in front of it. Each trusted joint keeps a template, the
// (2r+1)² grey patch around it (r = 3 % of the person's size, up to 8 px; people for whom r
// would be under appearance_min_radius are not checked), updated as an EMA
// while it stays consistent; a joint whose best match within ±r/2 px of its position differs
// from the template by more than `appearance_threshold` grey levels (RMS) is treated as
// hidden whatever its visibility. Comparing with the template, not with the previous frame, keeps an occluder
// that stays over the joint from becoming "the joint's appearance" a frame later.
#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "oad2d/vision/optical_flow.hpp"

namespace oad2d::vision {

struct OcclusionOptions {
  float visibility_threshold = 0.5f;  // below: the joint is treated as occluded
  float presence_threshold = 0.3f;    // below: the joint is out of the frame / absent
  int max_inferred_frames = 30;
  float confidence_decay = 0.9f;      // per inferred frame
  float model_keep = 0.85f;           // γ = 1 − model_keep^age
  float velocity_damping = 0.7f;      // constant-velocity prior, per frame
  float flow_sigma = 0.015f;          // fraction of the person's size (≥ 1.5 px)
  float bone_slack = 0.25f;
  float bone_ema = 0.2f;              // weight of the newest observed bone length
  int flow_iterations = 5;
  bool appearance_check = true;
  float appearance_threshold = 40.0f; // RMS patch − template at the best shift, grey levels
  // The patch radius is 3 % of the person's size (box diagonal), at most 8 px; below this
  // radius (people under ~117 px) the check is skipped: on vtest.avi's 50–100 px people it
  // hid 33 % of the joints the model saw, and the occlusion benchmark improved without it.
  int appearance_min_radius = 4;
  float template_ema = 0.2f;          // weight of the newest trusted patch
};

// BlazePose-33 bones used for kinematics (undirected; torso, arms, legs, head).
const std::vector<std::pair<int, int>>& pose_bones();

// Per-person state. The arrays are 33 long (any J works; bones then are ignored beyond J).
class OcclusionCompleter {
 public:
  explicit OcclusionCompleter(const OcclusionOptions& options = {});

  // points: model landmarks of this frame (x, y pixels; z kept), visibility/presence their
  // scores. Rewrites the hidden joints' x, y in place and fills inferred / confidence.
  // `flow` may be null or empty; image_size bounds the "out of frame" test. `gray` (CV_8UC1,
  // the current frame, may be null) enables the appearance check.
  void complete(std::vector<cv::Point3f>& points, const std::vector<float>& visibility,
                const std::vector<float>& presence, const FlowField* flow, cv::Size image_size,
                std::vector<std::uint8_t>& inferred, std::vector<float>& confidence,
                const cv::Mat* gray = nullptr);

  // The person was not found on this frame: every joint carried on by flow and its own
  // damped velocity. Returns false (and leaves the outputs empty) when there is no previous
  // pose or it has been carried for more than max_inferred_frames.
  bool propagate_all(const FlowField* flow, cv::Size image_size, std::vector<cv::Point3f>& points,
                     std::vector<std::uint8_t>& inferred, std::vector<float>& confidence);

  bool has_state() const { return !prev_.empty(); }
  void reset();

 private:
  cv::Point2f flow_displacement(cv::Point2f q, const FlowField* flow, bool* ok) const;
  float person_size() const;
  void remember(const std::vector<cv::Point3f>& points, const std::vector<std::uint8_t>& observed);
  // Appearance check: clears observed[j] for joints whose patch left their template, and
  // updates the templates of the ones still observed.
  void check_appearance(const std::vector<cv::Point3f>& points, const cv::Mat& gray,
                        std::vector<std::uint8_t>& observed);

  OcclusionOptions options_;
  std::vector<cv::Point3f> prev_;          // last output positions
  std::vector<cv::Point2f> velocity_;      // px / frame
  std::vector<int> age_;                   // frames since last observed (0 = observed)
  std::vector<float> last_conf_;           // visibility when last observed
  std::vector<float> bone_len_;            // per pose_bones() entry, 0 = unknown
  std::vector<cv::Mat> templates_;         // per joint, CV_32F (2r+1)², empty = none yet
  int whole_lost_ = 0;
};

}  // namespace oad2d::vision
