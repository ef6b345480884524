#pragma once
// Image cues for the global trajectory: what a person's bounding box (and optional foot
// contacts) says about where the root is, and how that is blended with the CVAE's trajectory.
// Torch-free.
//
// ── Root from a box (cue_root_positions) ─────────────────────────────────────────────────────
// Pinhole camera, focal f (ImageCues::focal_px, or W / (2 tan(hfov/2))), principal point at the
// image centre. For frame t the root-relative pose J_t (joints minus pelvis, motion frame) is
// rotated into the camera frame (C = world_from_camera⁻¹) and its extent measured: vertical
// extent e_y = max − min of the joints' camera y, centre offsets o = (mid x, mid y) relative to
// the pelvis. The box's height in px is that extent seen at depth Z: Z = f e_y / bbox_h (the pose
// gives the metric size, so a person who lies down — a short box — does not seem to go away).
// The box centre's ray at depth Z gives the body centre; minus o gives the pelvis in camera
// coordinates, then → motion frame. These positions are camera-centred (the camera at the
// origin, its height unknown).
//
// ── Fusion (fuse_cues) ────────────────────────────────────────────────────────────────────────
// 1. Foot locking (PredictOptions::lock_planted_feet): where a cue says a foot is planted at
//    t−1 and t, the root's step (x, y, z) is minus that foot's motion relative to the root
//    (mean of ankle and toe; both feet planted: their mean); other frames keep the CVAE's step;
//    the steps are re-integrated. This fixes stride length and, as the pelvis drops over planted
//    feet, the start of a fall.
// 2. A complementary filter against the boxes: the trajectory p^c from step 1 (smooth, metric,
//    drifting) keeps the high frequencies, the image p^i (absolute, drift-free, noisy) the low
//    ones:
//    a. offset: the constant c minimising Σ w_t ‖p^c_t + c − p^i_t‖² (w_t: cue confidence;
//       camera height and the CVAE's arbitrary origin both sit in c);
//    b. residual r_t = p^i_t − (p^c_t + c) on valid frames, expressed along the camera's
//       lateral / vertical / depth axes, smoothed by weighted_gaussian_smooth (σ =
//       cue_smoothing_s; frames without a cue are filled by it);
//    c. p_t = p^c_t + c + W r̃_t with W = diag(cue_weight_lateral, cue_weight_height,
//       cue_weight_depth), back in the motion frame.
// The caller (TrajectoryModel::predict) then shifts the clip so the lowest joint touches y = 0
// and frame 0's ground position is the origin.
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "oad2d/core/motion.hpp"
#include "oad2d/trajectory/trajectory.hpp"

namespace oad2d::trajectory {

double cue_focal_px(const ImageCues& cues);

struct CueRoots {
  std::vector<std::array<double, 3>> root;  // motion frame, camera-centred
  std::vector<double> weight;               // 0 where no usable cue
};
// root_relative: (T,22,3) pelvis at the origin. InputError when cues.frames.size() != T.
CueRoots cue_root_positions(const Motion& root_relative, const ImageCues& cues);

// Blends `traj` (from the CVAE, on `local` pose = root-relative joints in the motion frame) with
// the cues; returns the corrected root positions (heading/orientation untouched).
std::vector<std::array<double, 3>> fuse_cues(const std::vector<std::array<double, 3>>& cvae_root,
                                             const Motion& root_relative, const ImageCues& cues,
                                             const PredictOptions& options, std::int64_t* used = nullptr);

// Centred (zero-phase) Gaussian smoothing of a weighted signal, σ in frames: at each frame a
// weighted local linear fit (Gaussian × w weights, radius 3σ), so a constant or a ramp passes
// unchanged also next to gaps and at the ends. Frames with weight 0 and samples on one side only
// (or none) within reach are filled linearly between the nearest smoothed frames (held beyond
// the ends).
std::vector<double> weighted_gaussian_smooth(const std::vector<double>& x,
                                             const std::vector<double>& w, double sigma_frames);

// ---- simulated cues (evaluation, tests) ------------------------------------------------------

struct VirtualCamera {
  std::array<double, 3> position{0, 1.5, 5};  // in the motion (world) frame
  double pitch_rad = 0.25;  // looking down by this much; yaw: the camera looks along −Z
  double focal_px = 0;      // 0 = from hfov
  double hfov_deg = 60;
  int width = 640, height = 480;
  // The ImageCues::world_from_camera of this camera (camera → world, rotation only).
  std::array<double, 9> world_from_camera() const;
};

// A camera that sees the whole clip: placed `distance` m in front (+Z) of the trajectory's
// centre, at `height`, pitched down at the centre, its focal length chosen so the clip fits.
VirtualCamera camera_for(const Motion& global, double distance, double height);

// Projects the global joints into the camera: per frame the joints' box (padded 5 %), with
// Gaussian noise (centre σ noise_px, height × (1 + N(0, scale_noise))), foot contacts from the
// joints' height and speed when with_contacts. Frames whose joints fall behind the camera get
// valid = false.
ImageCues simulate_cues(const Motion& global, const VirtualCamera& cam, double noise_px,
                        double scale_noise, std::mt19937_64& rng, bool with_contacts = true);

}  // namespace oad2d::trajectory
