#pragma once
// The `oad2d pose VIDEO --out DIR` pipeline: frames → backward optical flow → BlazePose
// tracking (several people, occlusion completion) → landmark records and overlays.
//
// Outputs in DIR (each file written atomically; see pose_output.hpp for the landmark files):
//   landmarks.npz, landmarks.json   every processed frame, every person
//   overlay.avi                     (unless overlay_video is off) every frame: skeletons (dots
//                                   coloured by confidence, inferred joints as magenta rings),
//                                   ids, ROIs | the flow's colour picture; scaled to at most
//                                   overlay_max_width px wide
//   overlay/frame_NNNNNN.png        every `png_every` frames (0 = none)
// A video in which nobody is found still gets all of these, with zero records and
// "person_found": false; that is not an error.
// Errors: an unreadable or undecodable input → InputError naming it (exit 3); a truncated file
// ends the stream with a warning (video_io.hpp).
// The per-frame work (flow, tracking, completion) is PoseStream's (pose_stream.hpp), which
// callers that stream a video themselves use directly; run_pose_video adds the reader, the
// files and the summary.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "oad2d/vision/blazepose_landmarks.hpp"
#include "oad2d/vision/frame.hpp"
#include "oad2d/vision/optical_flow.hpp"
#include "oad2d/vision/pose_output.hpp"
#include "oad2d/vision/pose_tracker.hpp"
#include "oad2d/vision/video_io.hpp"

namespace oad2d::vision {

enum class ProposalMode { Auto, On, Off };
ProposalMode parse_proposal_mode(const std::string& s);  // auto|on|off, UsageError otherwise

struct PoseVideoOptions {
  std::string input;                 // video file or image folder
  std::string out_dir;               // "" → no files (records_out only)
  PoseModelComplexity model = PoseModelComplexity::Full;
  std::string detector_model, landmark_model;  // explicit paths ("" → packaged models)
  float detector_min_score = 0.5f;   // the package's min_score_thresh; the pose flag filters again
  bool flow_enabled = true;
  FlowParams flow;
  PoseTrackerOptions tracker;
  // Auto: proposals on when the frame's longer side is > 720 px (surveillance-sized views,
  // where people are small); On/Off force it.
  ProposalMode proposals = ProposalMode::Auto;
  VideoReaderOptions reader;
  std::int64_t max_frames = -1;      // stop after this many processed frames (−1: all)
  bool overlay_video = true;
  int png_every = 30;                // 0: no PNGs
  int overlay_max_width = 1280;
  bool progress = true;              // draw a progress bar (when progress_enabled())
  int threads = 0;                   // workers sharing a frame's crops (0: nn::policy_threads())
  // Called on every frame before it is processed (the occlusion benchmark pastes occluders
  // here); the overlay shows the modified frame.
  std::function<void(Frame&)> frame_hook;
  std::vector<PoseRecord>* records_out = nullptr;  // also hand the records to the caller
};

struct PoseVideoSummary {
  std::int64_t frames = 0, records = 0, inferred_joints = 0, propagated_poses = 0;
  int people = 0;                    // distinct track ids
  double seconds = 0, fps = 0;       // wall time of the whole run, frames per second
  double model_seconds = 0, flow_seconds = 0;  // time in the tracker (models) and in the flow
  bool truncated = false;
  bool proposals = false;
  int threads = 0;                   // crop workers in effect
  PoseTrackerStats tracker;
  std::string detector_model, landmark_model;
};

PoseVideoSummary run_pose_video(const PoseVideoOptions& options);

// Draws one frame's people (skeleton, id, ROI) into `image`.
void draw_pose_people(cv::Mat& image, const std::vector<TrackedPerson>& people);

}  // namespace oad2d::vision
