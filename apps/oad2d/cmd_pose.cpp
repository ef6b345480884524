// oad2d pose VIDEO --out DIR [--model lite|full|heavy] [--flow METHOD|none] [--max-frames N] ...
//
// BlazePose on every frame of a video file or an image folder (name order): several people
// with stable ids, occluded joints completed with optical flow. Writes DIR/landmarks.npz,
// DIR/landmarks.json, DIR/overlay.avi and DIR/overlay/*.png (src/vision/pose_video.hpp,
// formats in src/vision/pose_output.hpp and docs/pose.md). A video with nobody in it gives
// valid, empty outputs and exit 0; an unreadable input exits 3 naming it.
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "oad2d/vision/pose_video.hpp"

namespace {

struct PoseArgs {
  std::string input, out, model = "full", flow = "dis", proposals = "auto";
  std::string detector_model, landmark_model;
  long long max_frames = -1;
  int stride = 1, png_every = 30, max_people = 10, detect_interval = 5, lost_detect_interval = 1;
  int overlay_max_width = 1280, max_side = 0;
  double fps = 30.0;
  float min_score = 0.5f;
  bool no_video = false, no_smooth = false, no_occlusion = false;
};

void run_pose(const PoseArgs& a) {
  namespace ov = oad2d::vision;
  ov::PoseVideoOptions o;
  o.input = a.input;
  o.out_dir = a.out;
  o.model = ov::parse_pose_model_complexity(a.model);
  o.detector_model = a.detector_model;
  o.detector_min_score = a.min_score;
  o.landmark_model = a.landmark_model;
  o.flow_enabled = a.flow != "none";
  if (o.flow_enabled) o.flow = ov::parse_flow_method(a.flow);
  o.proposals = ov::parse_proposal_mode(a.proposals);
  o.reader.stride = a.stride;
  o.reader.folder_fps = a.fps;
  o.reader.max_side = a.max_side;
  o.max_frames = a.max_frames;
  o.overlay_video = !a.no_video;
  o.png_every = a.png_every;
  o.overlay_max_width = a.overlay_max_width;
  o.tracker.max_people = a.max_people;
  o.tracker.detect_interval = a.detect_interval;
  o.tracker.lost_detect_interval = a.lost_detect_interval;
  o.tracker.smooth = !a.no_smooth;
  o.tracker.complete_occlusions = !a.no_occlusion;
  const ov::PoseVideoSummary s = ov::run_pose_video(o);
  if (s.records == 0)
    spdlog::warn("pose: no person found in {} ({} frames); outputs written empty", a.input, s.frames);
  spdlog::info("pose: {} frames, {} people, {} poses ({} carried by flow, {} inferred joints) in "
               "{:.1f} s ({:.1f} frames/s; models {:.1f} s, flow {:.1f} s; {} detector and {} "
               "landmark runs in {} calls, {} threads{}) → {}",
               s.frames, s.people, s.records, s.propagated_poses, s.inferred_joints, s.seconds,
               s.fps, s.model_seconds, s.flow_seconds, s.tracker.detector_runs,
               s.tracker.landmark_runs, s.tracker.landmark_batches, s.threads, s.proposals ? ", motion proposals on" : "",
               a.out);
}

void add_pose(CLI::App& app) {
  auto a = std::make_shared<PoseArgs>();
  auto* cmd = app.add_subcommand(
      "pose", "BlazePose landmarks of every person in a video (npz + JSON) and overlays");
  cmd->add_option("video", a->input, "Video file (mp4, avi, mkv, ...) or folder of images")
      ->required();
  cmd->add_option("--out", a->out, "Output folder")->required();
  cmd->add_option("--model", a->model, "Landmark model: lite, full or heavy")->capture_default_str();
  cmd->add_option("--detector-model", a->detector_model, "pose_detection.tflite (or the packed .data)");
  cmd->add_option("--landmark-model", a->landmark_model, "pose_landmark_*.tflite (overrides --model)");
  cmd->add_option("--flow", a->flow,
                  "Optical flow: dis, dis-ultrafast, dis-fast, dis-medium, farneback, tvl1 or none")
      ->capture_default_str();
  cmd->add_option("--proposals", a->proposals,
                  "Motion proposals for small people: auto (frames > 720 px), on, off")
      ->capture_default_str();
  cmd->add_option("--max-frames", a->max_frames, "Stop after N frames (-1: all)")->capture_default_str();
  cmd->add_option("--stride", a->stride, "Keep every k-th frame")->capture_default_str();
  cmd->add_option("--fps", a->fps, "Frame rate of an image folder")->capture_default_str();
  cmd->add_option("--max-side", a->max_side, "Downscale frames whose longer side exceeds this (0: no)");
  cmd->add_option("--png-every", a->png_every, "Overlay PNG every k frames (0: none)")
      ->capture_default_str();
  cmd->add_flag("--no-video", a->no_video, "Do not write overlay.avi");
  cmd->add_option("--overlay-max-width", a->overlay_max_width, "Scale overlays down to this width")
      ->capture_default_str();
  cmd->add_option("--min-detection-score", a->min_score,
                  "Detector score threshold (the landmark model's pose flag checks again)")
      ->capture_default_str();
  cmd->add_option("--max-people", a->max_people, "People tracked at once")->capture_default_str();
  cmd->add_option("--lost-detect-interval", a->lost_detect_interval,
                  "Frames between detector runs while a track stays lost (1: every frame)")
      ->capture_default_str();
  cmd->add_option("--detect-interval", a->detect_interval,
                  "Frames between detector runs while every person is tracked")
      ->capture_default_str();
  cmd->add_flag("--no-smooth", a->no_smooth, "No one-euro smoothing of the landmarks");
  cmd->add_flag("--no-occlusion", a->no_occlusion, "No optical-flow completion of occluded joints");
  cmd->callback([a] { run_pose(*a); });
}

}  // namespace

OAD2D_REGISTER_COMMAND(pose, add_pose)
