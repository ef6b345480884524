#pragma once
// The back end of `analyze` for one tracked person, as stages with one type per arrow:
//
//   vision::PersonTrack ─gate─► (judge it or say why not)
//                       ─lift::lift_person─► lift::LiftResult (root-relative 20 fps segments)
//                       ─place_segment─► PlacedSegment (global motion; trajectory CVAE)
//                       ─Detector::judge─► detect::ClipVerdict per segment, and the segment's
//                          motion::Features (computed once, for the detector and the npz)
//                       ─detect::person_verdict─► detect::PersonVerdict
//                       ═► PersonResult (everything result.json, motion_<id>.npz and the report
//                          say of the person; serialised by result_json.hpp, nowhere else)
//
// Torch-free (the networks stay inside the trajectory model and the detector).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "oad2d/detect/detector.hpp"
#include "oad2d/detect/verdict.hpp"
#include "oad2d/lift/lift.hpp"
#include "oad2d/pipeline/person_buffer.hpp"
#include "oad2d/pipeline/person_media.hpp"
#include "oad2d/trajectory/trajectory.hpp"

namespace oad2d::pipeline {

// ---- gate: is the track worth judging? ---------------------------------------------------------
// A false detection (a chair, a reflection) or a person seen too small or too hidden to read
// their body gives motion the describer will still put words to. Such tracks are listed, not
// judged. Thresholds measured on real clips (docs/analyze.md, "Track quality").
struct TrackGate {
  // Tracks seen for less are listed, not judged; it is also the shortest segment the lifting
  // keeps. 1.6 s is the VQ-VAE's window (32 frames at 20 fps): the shortest motion the
  // tokenizer encodes whole. It was 2.0 s (HumanML3D's shortest motion, 40 frames), but a
  // whole 2-s action must be judged (issue #20): an NTU RGB+D clip of 60 frames gives a track
  // of 1.97 s, and the detector latches on a few frames late. Shorter tracks on real video
  // are passers-by and flickering false detections (docs/analyze.md); the person gate below
  // keeps the false detections that last longer out.
  double min_person_s = 1.6;        // ≤ 0 in analyze: the detector's min_window_s
  double min_extent_fraction = 0.08;   // median body extent / frame height
  double min_observed_fraction = 0.5;  // frames the landmark model saw the person (not flow-carried)
  double min_visibility = 0.55;        // mean visibility of shoulders, elbows, wrists, hips, knees, ankles
  // Does it look like a person? The landmark model puts a whole body in metres on anything it
  // is shown, but on a bag or a desk its image landmarks are no camera view of that body.
  // The inconsistency is the 10th percentile over observed frames of the residual of the best
  // affine camera from the world landmarks to the image landmarks, relative to the image
  // landmarks' spread (pose_inconsistency): the track at its best. Tuning split
  // (docs/benchmark.md): people 0.05–0.08 (walking, seated at a desk, falling on UP-Fall's high
  // view, whose median reaches 0.13 once the body lies: so not the median), NTU furniture
  // 0.13–0.15, and a body lying still for the whole clip 0.13 (no fall can be seen in it).
  double max_pose_inconsistency = 0.10;
};

struct TrackQuality {
  double median_extent_px = 0;  // longer side of the landmarks' extent, median over observed frames
  double visibility = 0;        // mean visibility of shoulders..ankles over observed frames
  double pose_inconsistency = 0;  // 10th percentile over observed frames: TrackGate::max_pose_inconsistency
};

// The relative residual of the best affine camera image ≈ A · world + t of one pose (0: the
// image landmarks are exactly a view of the world landmarks).
double pose_inconsistency(const vision::PoseLandmarks& pose);
TrackQuality track_quality(const vision::PersonTrack& track);

// Why the track is not judged, in words; nullopt when it passes. `quality` is set when the
// duration passed (the quality gates ran).
std::optional<std::string> gate_track(const vision::PersonTrack& track, cv::Size image_size, const TrackGate& gate,
                                      std::optional<TrackQuality>* quality);

// ---- place: root-relative segments → global motion ---------------------------------------------
struct Placement {
  const trajectory::TrajectoryModel* model = nullptr;  // null: root kept at the lifted hips, floor set
  bool image_cues = true;             // fuse bounding-box cues into the trajectory
  // Zero-phase Gaussian smoothing (σ, seconds) of the predicted pelvis path, the body carried
  // along: on real video the trajectory inherits the landmarks' frame-to-frame jitter, which
  // reads as bouncing; a fall (≈ 0.5–1 s) survives σ = 0.2 s with its drop intact.
  double root_smooth_sigma_s = 0.2;
};

struct PlacedSegment {
  Motion global;             // HumanML3D-22, 20 fps, global (trajectory) or on the floor
  std::string trajectory;    // "cvae+image_cues" | "cvae" | "none"
};
PlacedSegment place_segment(const lift::LiftedSegment& segment, const Placement& placement);

// ---- the whole back end ------------------------------------------------------------------------
struct BackEndParams {
  TrackGate gate;
  lift::LiftOptions lift;    // min_segment_s is taken from gate.min_person_s
  Placement placement;
  detect::FallMomentParams fall;
};

struct SegmentResult {
  double start_s = 0, end_s = 0;     // video time
  std::int64_t frames = 0;           // at 20 fps
  std::int64_t bridged_frames = 0, upside_down_frames = 0;
  std::string status;                // "too_short" | "judged" | "not_judged"
  std::string trajectory;            // PlacedSegment::trajectory ("" when too short)
  bool detector_answered = false;    // the detector returned a verdict (label, backend below)
  std::string label, backend, error; // the detector's; error also when it refused the motion
};

struct PersonResult {
  int id = -1;
  double first_s = 0, last_s = 0;
  std::int64_t frames_seen = 0;
  double observed_fraction = 0, inferred_joint_fraction = 0;
  std::optional<TrackQuality> quality;      // set when the duration gate passed
  std::optional<lift::CameraUp> camera;     // set when the track was lifted
  std::vector<SegmentResult> segments;
  std::vector<std::pair<double, double>> dropped;  // lifted segments too short to keep
  detect::PersonVerdict verdict;
  // What the judged segments were made of, row-aligned at 20 fps (motion_<id>.npz, the report).
  ReportPersonMedia media;
  std::vector<float> root_confidence;        // per row
  std::vector<float> joint_confidence;       // per row × 22
  std::vector<float> features;               // (rows − segments, 263), per segment concatenated
  std::vector<std::int32_t> segment_of_row;
  std::vector<std::int32_t> tokens, token_window;
  std::string motion_file;                   // set once written

  bool judged() const { return verdict.judged; }
  // Why the person was not judged, or the errors of segments that could not be: "" when none.
  const std::string& message() const { return judged() ? verdict.errors : verdict.verdict.explanation; }
};

// One tracked person → their result. `detector` is required.
PersonResult analyze_person(const vision::PersonTrack& track, const std::vector<ReportThumbnail>& thumbnails,
                            cv::Size image_size, const detect::Detector& detector, const BackEndParams& params);

// Several people at once, in order: the same stages per person, but the windows of all their
// segments are described in shared batches (Detector::judge_many), which is what the back end
// does when several tracks close together (at the end of a video, say). Each result equals
// analyze_person's for that person, to the float round-off of the shared batches.
struct PersonJob {
  const vision::PersonTrack* track = nullptr;
  const std::vector<ReportThumbnail>* thumbnails = nullptr;
};
std::vector<PersonResult> analyze_people(const std::vector<PersonJob>& people, cv::Size image_size,
                                         const detect::Detector& detector, const BackEndParams& params);

// motion_<id>.npz of a judged person (atomic): "time_s" (T,), "joints" (T,22,3), "root" (T,3),
// "confidence" (T,), "joint_confidence" (T,22), "segment" (T,) int32, "features" (N,263),
// "tokens" (K,) int32, "token_window" (K,) int32.
void write_person_motion(const std::string& path, const PersonResult& person);

}  // namespace oad2d::pipeline
