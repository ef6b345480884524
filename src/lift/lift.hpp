#pragma once
// lift: one tracked person's BlazePose-33 world landmarks → HumanML3D-22 motion at 20 fps.
// The stage between the front end (vision::PoseStream) and the trajectory model. Torch-free.
// Docs: docs/trajectory.md ("Lifting").
//
// Input  vision::PersonTrack (vision/person_track.hpp), as the tracker reported it: frames in
//        time order with BlazePose world landmarks (metres, hip-centred, camera-aligned: x right,
//        y down, z away; docs/pose.md), per-joint confidence and inferred flags, time stamps in
//        seconds; frames where the person was not seen are simply absent (a time jump). A pose
//        the flow carried while the person was lost (`observed` false) counts as inferred in
//        every joint. The image landmarks (px) give the box cues when `image_size` is known.
//        The frame period for gap detection is the track's median time step.
// Output LiftResult: one or more segments (a long gap splits the track), each a root-relative
//        HumanML3D-22 motion at 20 fps, metres, Y up (motion frame: x right, y up, z towards the
//        camera — a right-handed, gravity-aligned frame that keeps the camera's yaw), with
//        per-joint and per-frame confidence, the frames that were bridged, and per-frame image
//        cues for trajectory::TrajectoryModel::predict.
//
// Steps (each a small function in lift.cpp; estimate_up, world_from_camera_for_up and
// fix_bone_lengths are exposed below and tested on their own, the rest through lift_person):
//   1. BlazePose-33 → HumanML3D-22 with the registry map (skeleton/joint_maps), confidences by
//      the weight-averaged rule.
//   2. Camera up direction (estimate_up): the camera may look down, so the landmarks' "up" is
//      not −y. In standing frames (both knees straight within 25°, ankles and shoulders
//      confident, body axis within 45° of −y) the mid-ankle → mid-shoulder axis is the gravity
//      direction; their confidence-weighted mean, re-averaged after dropping frames > 15° off, is
//      the up vector (pitch and roll of the camera). No standing frame → the mean hip → shoulder
//      axis of upright-looking frames; none either → a level camera (up = −y). The chosen method
//      is reported. The rotation to the motion frame keeps the camera's image x as nearly as
//      possible (no yaw is invented).
//   2b. Upside-down frames: BlazePose sometimes returns a body flipped head over heels (small
//      people seen from above, two people crossing). A frame whose pelvis → neck axis is more
//      than max_trunk_tilt_deg (120°) from up — the neck below the pelvis, which even a fall
//      onto the back does not give (≈ 90°) — is treated as missing; a segment more than half of
//      whose frames are flipped is dropped (the person is not readable).
//   3. Gaps: a frame is missing when the time stamp jumps by more than 1.5 frame periods; a joint
//      is missing where its confidence is below min_confidence. Missing stretches up to
//      max_gap_s are bridged per joint by confidence-weighted linear interpolation between the
//      confidence-weighted means of the `gap_context` frames on each side; longer whole-frame
//      gaps split the track. Bridged frames get confidence bridge_confidence and are reported.
//   4. Smoothing: a centred (zero-phase) Gaussian, σ = smooth_sigma_s, each sample weighted by
//      its confidence. BlazePose's one-euro filter (applied upstream) adapts its cutoff to speed
//      and lags behind fast motion; a centred kernel adds no lag (offline processing allows it),
//      and σ = 80 ms (the default, LiftOptions::smooth_sigma_s) removes the residual jitter
//      without blunting a fall (a 0.5 s event).
//   5. Resampling to 20 fps (motion/resample: linear at k / 20 s from the segment start).
//   6. Bone lengths: each HumanML3D bone gets its confidence-weighted median length over the
//      segment; every frame is rebuilt by forward kinematics from the pelvis along each bone's
//      own direction with that length (a consistent skeleton, as process_motion expects).
//   7. Root-relative: the pelvis is moved to the origin in every frame.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "oad2d/core/motion.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/trajectory/trajectory.hpp"
#include "oad2d/vision/blazepose_landmarks.hpp"
#include "oad2d/vision/person_track.hpp"

namespace oad2d::lift {

using vision::kPoseLandmarkCount;  // 33: BlazePose

struct LiftOptions {
  double target_fps = motion::kMotionFps;
  double min_confidence = 0.3;     // joints below are treated as missing
  double inferred_weight = 0.5;    // confidence factor of inferred joints
  double max_gap_s = 0.5;          // longer frame gaps split the track
  int gap_context = 3;             // frames each side used to anchor a bridge
  double bridge_confidence = 0.3;  // confidence of bridged samples
  // Zero-phase smoothing (step 4). 80 ms: real BlazePose world landmarks of people 50–300 px
  // tall jitter by centimetres from frame to frame, which the describer reads as jumps and
  // gestures (docs/analyze.md has the measurement); 40 ms was the first choice on synthetic
  // landmarks and left 5 of 7 vtest.avi walkers "jumping".
  double smooth_sigma_s = 0.08;    // 0 = no smoothing
  // Shorter segments are dropped (reported in `dropped`). `analyze` sets it to its minimum
  // person duration (pipeline::TrackGate::min_person_s).
  double min_segment_s = 0.5;
  bool fix_bone_lengths = true;
  double max_trunk_tilt_deg = 120; // frames tilted further are upside-down detections (step 2b)
  // Foot contacts from the image (step 3), off by default (0): a foot whose ankle and toe move
  // less than this many box diagonals per second over ±contact_half_window output frames, both
  // seen, is planted. 0.15 is the value to use: the trajectory's own simulated contacts use
  // 0.3 m/s (a 1.7-m person's box diagonal is ≈ 1.9 m: 0.16 diag/s); a still foot of a 330-px
  // NTU RGB+D performer moves 0.01–0.1 diag/s over 0.2 s. Off because on the real-video tuning
  // split it found one more fall but raised one more false alarm, and together with the
  // gravity-aligned cues three (docs/benchmark.md, issue #20).
  double contact_speed_diag_per_s = 0.0;
  int contact_half_window = 2;      // output frames each side (0.1 s at 20 fps)
  double contact_min_confidence = 0.5;
};

struct CameraUp {
  std::array<double, 3> up_camera{0, -1, 0};   // gravity "up" in camera coordinates (unit)
  double pitch_deg = 0;  // > 0: the camera looks down
  double roll_deg = 0;   // > 0: the camera's right side (image +x) dips below the horizon
  int frames_used = 0;
  std::string method = "level";  // "standing" | "trunk" | "level"
  // Camera → motion frame (row-major); pass to trajectory::ImageCues::world_from_camera.
  std::array<double, 9> world_from_camera{1, 0, 0, 0, -1, 0, 0, 0, -1};
};

struct LiftedSegment {
  trajectory::RootRelativeMotion motion;  // humanml3d22, 20 fps, root-relative, Y up
  std::vector<std::uint8_t> bridged;      // per output frame: 1 when it lies in a bridged gap
  std::vector<std::int64_t> bridged_source_frames;  // source frame indices that were filled in
  std::int64_t flipped_frames = 0;        // source frames dropped as upside-down (step 2b)
  double start_time_s = 0;                // time of output frame 0 (track time base)
  std::int64_t first_source = 0, last_source = 0;  // positions among the track's complete frames
  trajectory::ImageCues cues;             // per output frame (empty frames when no image data)
};

struct LiftResult {
  int person_id = 0;
  CameraUp camera;
  std::vector<LiftedSegment> segments;
  std::vector<std::pair<double, double>> dropped;  // (start, end) s of segments too short to keep
};

// InputError (naming the person and frame) for non-finite landmarks or time stamps that go back.
// Frames without a full set of 33 world landmarks and confidences are skipped. `image_size`
// empty (0×0): no image cues.
LiftResult lift_person(const vision::PersonTrack& track, cv::Size image_size, const LiftOptions& options = {});

// ---- the steps, exposed for tests --------------------------------------------------------------

// Camera up from BlazePose world landmarks (N frames × 33 × 3, camera axes) and confidences.
CameraUp estimate_up(const std::vector<std::array<float, 3 * kPoseLandmarkCount>>& world,
                     const std::vector<std::array<float, kPoseLandmarkCount>>& confidence);
// The rotation camera → motion frame for an up vector (camera coordinates).
std::array<double, 9> world_from_camera_for_up(const std::array<double, 3>& up_camera);

// Bone-length fixing on (T,22,3) HumanML3D joints: confidence-weighted median bone lengths,
// FK along each frame's bone directions. Returns the lengths used (22, [0] = 0).
std::vector<double> fix_bone_lengths(Motion& hml22);

}  // namespace oad2d::lift
