#pragma once
// PoseStream: the `oad2d pose` front-end one frame at a time, for callers that stream a long
// video in bounded memory (the `analyze` pipeline). run_pose_video is built on it, so both
// see exactly the same people.
//
//   oad2d::vision::PoseVideoOptions opt;          // model, flow, tracker, proposals, threads
//   oad2d::vision::PoseStream stream(opt);        // loads the models (InputError if missing)
//   oad2d::vision::VideoReader reader(path);
//   oad2d::vision::Frame f;
//   while (reader.next(f)) {
//     oad2d::vision::PoseFrameResult r = stream.push(f);
//     for (const auto& p : r.people) { p.id, p.pose.image, p.pose.world, p.confidence, ... }
//     r.flow   // backward DIS flow of this frame (current → previous), empty on the first
//   }
//
// What push() keeps between calls: the previous frame (for the flow, shared, not copied), the
// tracks (a few hundred floats per person) and the models. Nothing grows with the length of
// the video; no file is written.
//
// Options used: model, detector_model, landmark_model, detector_min_score, flow_enabled,
// flow, tracker, proposals, threads. The others (input, out_dir, reader, max_frames, the
// overlay settings, progress, frame_hook, records_out) belong to run_pose_video and are
// ignored here: a caller that wants to modify frames does so before push().
//
// Frames must come in increasing time order and all have the first frame's size (InputError
// naming the frame otherwise). `--proposals auto` is decided on the first frame's size.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "oad2d/vision/frame.hpp"
#include "oad2d/vision/image_ops.hpp"
#include "oad2d/vision/optical_flow.hpp"
#include "oad2d/vision/pose_output.hpp"
#include "oad2d/vision/pose_tracker.hpp"
#include "oad2d/vision/pose_video.hpp"

namespace oad2d::vision {

struct PoseFrameResult {
  std::int64_t frame_index = -1;  // Frame::index
  double time_s = 0;              // Frame::timestamp
  cv::Size frame_size;
  // Tracked people, ids ascending. Per person (TrackedPerson, pose_tracker.hpp):
  //   id                stable track id (0, 1, ... in order of appearance)
  //   observed          false: the whole pose was carried by the flow (person hidden/lost)
  //   pose.score        pose flag of the landmark model
  //   pose.image        33 BlazePose landmarks, pixels (OpenCV pixel-centre origin), z in x's scale
  //   pose.world        33 world landmarks, metres, hip-centred, camera-aligned axes
  //   pose.visibility, pose.presence   33 each, model sigmoids
  //   confidence        33, per joint after occlusion completion, in [0, 1]
  //   inferred          33 flags: position propagated, not observed
  //   pose.roi          the rotated ROI the landmark model looked at (normalised; roi_pixels())
  //   box               landmark bounding box, pixels
  std::vector<TrackedPerson> people;
  // Backward optical flow of this frame (current → previous, CV_32FC2, full frame); empty on
  // the first frame and when flow is disabled. Shares nothing with later results.
  FlowField flow;
  std::vector<cv::Rect> proposals;  // motion-proposal boxes the detector looked at (may be empty)
  double model_seconds = 0, flow_seconds = 0;  // time spent on this frame

  // The people as landmark-file records (what run_pose_video writes to landmarks.npz/json).
  std::vector<PoseRecord> records() const;
};

// A person's ROI in pixels (centre in OpenCV's pixel-centre origin, side lengths, rotation in
// radians); size 0 when the person has no valid ROI.
RotatedRoi roi_pixels(const TrackedPerson& person, cv::Size frame_size);

class PoseStream {
 public:
  explicit PoseStream(const PoseVideoOptions& options);
  ~PoseStream();
  PoseStream(const PoseStream&) = delete;
  PoseStream& operator=(const PoseStream&) = delete;

  // Processes one frame: flow against the previous pushed frame, then tracking. The frame's
  // pixels are shared (not copied) until the next push.
  PoseFrameResult push(const Frame& frame);
  // The same with the backward flow (this frame → the previous pushed one) already computed by
  // the caller, e.g. on the decoding thread so that the flow of frame t+1 overlaps the
  // tracking of frame t (ComputeFlowAhead below). A field that is empty or of another size
  // where one is needed is computed here instead; with flow disabled it is ignored.
  PoseFrameResult push(const Frame& frame, FlowField backward_flow, double flow_seconds);

  std::int64_t frames() const;       // frames pushed so far
  const PoseTrackerStats& tracker_stats() const;
  bool proposals_enabled() const;    // decided by the first frame (Auto), false before it
  int threads() const;               // network threads in effect
  const std::string& detector_model() const;
  const std::string& landmark_model() const;
  double model_seconds() const;      // totals over all frames
  double flow_seconds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The backward flow of consecutive frames of one stream, for a producer thread ahead of
// PoseStream::push(frame, flow, seconds): the same estimator settings, the same previous
// frame. A frame whose size differs from the previous one gets an empty field (PoseStream
// then reports the size change, naming the frame).
class FlowAhead {
 public:
  explicit FlowAhead(const PoseVideoOptions& options);
  // Flow of `frame` against the frame given before it (empty for the first, or when flow is
  // disabled); `seconds` receives the time it took.
  FlowField next(const Frame& frame, double& seconds);

 private:
  bool enabled_;
  FlowEstimator estimator_;
  Frame prev_;
};

}  // namespace oad2d::vision
