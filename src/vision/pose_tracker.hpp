#pragma once
// Multi-person BlazePose tracking: MediaPipe's tracking loop (reuse the ROI derived from the
// previous frame's auxiliary landmarks; run the detector when there is no ROI or the pose flag
// drops) extended to several people with stable identities.
//
// Per frame (PoseTracker::process):
//   1. every live track runs the landmark model on its ROI from the previous frame;
//      a pose flag < 0.5 loses the track for this frame;
//   2. the detector runs on the full frame (and on the person proposals' crops, for small
//      people) on the frame a track is lost, every `lost_detect_interval` frames while it
//      stays lost (default: every frame), when there are none, and every `detect_interval`
//      frames otherwise — on a copy of the frame where the people already found are painted
//      over (the detector reports one person of a group), in up to `detection_rounds`
//      rounds while new people turn up; a detection whose hip centre lies within `known_distance` × ROI side
//      of a pose found in step 1 is that pose (ROIs of people standing side by side overlap
//      a lot, their hips do not); the others run the landmark model on their own ROI;
//   3. two poses whose major joints (shoulders, elbows, wrists, hips, knees, ankles) lie on
//      average within `duplicate_distance` × body height of each other are one person: the
//      higher pose flag wins (two tracks that latch onto the same person when people cross);
//   4. IdentityTracker assigns every surviving pose to a track: Hungarian matching on the
//      distance to each track's constant-velocity prediction (plus 1 − IoU), with a bonus for
//      the track whose ROI produced the pose; an unmatched pose reopens a recently lost track
//      it is close to, or starts a new id;
//   5. matched tracks are smoothed (one-euro, MediaPipe's parameters) and completed where
//      joints are occluded (occlusion.hpp, with the backward optical flow); tracks lost for
//      ≤ `propagate_lost_frames` frames are carried on by the flow alone (all joints
//      inferred) unless that carried pose lies on a person tracked under another id (then it
//      is that person's stale duplicate and is closed); tracks lost for more than
//      `max_lost_frames` are closed.
//
// IdentityTracker is the part that needs no model, tested on its own (crossing tracks).
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "oad2d/vision/blazepose_detector.hpp"
#include "oad2d/vision/blazepose_landmarks.hpp"
#include "oad2d/vision/frame.hpp"
#include "oad2d/vision/occlusion.hpp"
#include "oad2d/vision/one_euro.hpp"
#include "oad2d/vision/optical_flow.hpp"
#include "oad2d/vision/person_proposals.hpp"

namespace oad2d::vision {

// ---- assignment ----------------------------------------------------------------------------

// Minimum-cost assignment of rows to columns (Hungarian / Kuhn–Munkres, O(n³)) on a rows ×
// cols cost matrix (row-major). Entries ≥ `infeasible` are never assigned. Returns, for each
// row, its column or −1.
std::vector<int> hungarian_assign(const std::vector<double>& cost, int rows, int cols,
                                  double infeasible = 1e9);

// ---- identities ----------------------------------------------------------------------------

struct IdentityTrackerOptions {
  double max_center_distance = 1.0;  // gate: centre distance / mean box side (after prediction)
  double lost_gate_growth = 0.25;    // the gate grows by this fraction per lost frame (≤ 4)
  double hint_bonus = 0.5;           // cost taken off for the track that produced the pose
  int max_lost_frames = 30;          // a track unseen for longer is closed
  double velocity_smoothing = 0.5;   // EMA weight of the newest velocity measurement
};

struct IdentityObservation {
  cv::Rect2f box;   // pixels
  int hint = -1;    // id of the track that produced this observation, or −1
};

class IdentityTracker {
 public:
  explicit IdentityTracker(const IdentityTrackerOptions& options = {});
  // Assigns an id to each observation of the frame at `time_s` (increasing). New people get
  // fresh ids (0, 1, 2, ... in order of appearance).
  std::vector<int> update(const std::vector<IdentityObservation>& observations, double time_s);
  // Where track `id` is expected at `time_s` (constant velocity), if it is still open.
  std::optional<cv::Rect2f> predict(int id, double time_s) const;
  // Ids of open tracks not observed in the last update.
  std::vector<int> lost_ids() const;
  int lost_frames(int id) const;  // −1 when closed or unknown
  int next_id() const { return next_id_; }

 private:
  struct Track {
    int id;
    cv::Rect2f box;
    cv::Point2f velocity{0, 0};  // px / s
    double time = 0;
    int lost = 0;
    int seen = 0;
  };
  double cost(const Track& t, const IdentityObservation& o, double time_s) const;

  IdentityTrackerOptions options_;
  std::vector<Track> tracks_;
  int next_id_ = 0;
};

// ---- the pose tracker ----------------------------------------------------------------------

struct PoseTrackerOptions {
  int max_people = 10;
  int detect_interval = 5;            // frames between detector runs while all tracks hold
  int lost_detect_interval = 1;       // ... while a track stays lost (1: every frame)
  float known_distance = 0.15f;       // hip distance / ROI side below which a detection is known
  float duplicate_distance = 0.2f;    // mean joint distance / body height: the same person
  int max_lost_frames = 30;
  int propagate_lost_frames = 10;     // carry a lost person on by flow for this many frames
  float min_roi_side_px = 24.f;       // smaller ROIs are not worth a landmark run
  bool mask_tracked = true;           // paint tracked people over before detecting
  int detection_rounds = 2;           // re-detect after painting over the newly found
  float mask_margin = 0.05f;          // of the landmark box, per side
  bool smooth = true;
  bool complete_occlusions = true;
  bool use_proposals = false;         // look for small people in motion crops too
  IdentityTrackerOptions identity;
  OcclusionOptions occlusion;
};

struct TrackedPerson {
  int id = -1;
  PoseLandmarks pose;               // smoothed and completed
  std::vector<std::uint8_t> inferred;  // 33 flags: position propagated, not observed
  std::vector<float> confidence;    // 33 per-joint confidence in [0,1]
  bool observed = true;             // false: the whole pose was propagated (person hidden)
  bool from_detection = false;      // the ROI came from the detector on this frame
  cv::Rect2f box;                   // landmark bounding box, pixels
};

struct PoseTrackerStats {
  std::int64_t frames = 0, detector_runs = 0, landmark_runs = 0, proposals = 0;
  std::int64_t landmark_batches = 0;  // calls of the landmark network (a batch is one call)
};

class PoseTracker {
 public:
  // The models must outlive the tracker.
  PoseTracker(const PoseDetector& detector, const PoseLandmarkModel& landmarks,
              const PoseTrackerOptions& options = {});
  ~PoseTracker();

  // One frame (increasing timestamps). `backward_flow` (current → previous, may be null or
  // empty) feeds the occlusion completion and the proposals.
  std::vector<TrackedPerson> process(const Frame& frame, const FlowField* backward_flow);
  const PoseTrackerStats& stats() const { return stats_; }
  // Proposal boxes of the last frame (for the overlay).
  const std::vector<cv::Rect>& last_proposals() const { return last_proposals_; }

 private:
  struct Track;
  struct Candidate;
  std::vector<Candidate> track_existing(const Frame& frame);
  std::vector<Candidate> detect_new(const Frame& frame, const FlowField* flow,
                                    const std::vector<Candidate>& tracked);
  void finish_observed(Track& t, Candidate& c, const Frame& frame, const FlowField* flow,
                       std::vector<TrackedPerson>& out);
  // false: the track duplicates an observed person and is to be closed.
  bool finish_lost(Track& t, const Frame& frame, const FlowField* flow,
                   std::vector<TrackedPerson>& out);
  Track& track_for(int id);

  const PoseDetector& detector_;
  const PoseLandmarkModel& landmarks_;
  PoseTrackerOptions options_;
  IdentityTracker identities_;
  std::unique_ptr<PersonProposer> proposer_;
  std::vector<std::unique_ptr<Track>> tracks_;
  std::vector<cv::Rect> last_proposals_;
  std::int64_t last_detect_frame_ = -1;
  cv::Mat gray_;  // the current frame in grey, for the occlusion appearance check
  PoseTrackerStats stats_;
};

// Mean distance of the major joints (11–16, 23–28) of two poses over the taller one's
// landmark-box height; infinity when either has no height.
float pose_distance(const std::vector<cv::Point3f>& a, const cv::Rect2f& box_a,
                    const std::vector<cv::Point3f>& b, const cv::Rect2f& box_b);

// Bounding box (pixels) of the finite points with visibility ≥ min_visibility (all finite
// points when fewer than 3 qualify).
cv::Rect2f landmark_box(const std::vector<cv::Point3f>& points, const std::vector<float>& visibility,
                        float min_visibility = 0.3f);

}  // namespace oad2d::vision
