#pragma once
// EventMedia: the recent frames of one camera as they will appear in an alert — skeletons
// drawn, downscaled, JPEG-encoded — kept for keep_s seconds, so that an alert's snapshot and
// the clip around the event (seconds before the alert included) can be cut from them. With
// privacy Skeleton no camera pixel is ever kept: the skeletons are drawn on black.
//
// Memory: keep_s × fps JPEGs (20 s × 15 fps × ~25 KB at 640×480 ≈ 8 MB per camera).
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "oad2d/vision/frame.hpp"
#include "oad2d/vision/pose_tracker.hpp"

namespace oad2d::pipeline {

enum class Privacy { Full, Skeleton };
Privacy parse_privacy(const std::string& text);  // "full" | "skeleton"; UsageError otherwise
std::string privacy_name(Privacy p);

struct MediaParams {
  double keep_s = 40.0;      // ≥ the judging window + clip_before_s + clip_after_s, with margin
  int max_side = 640;        // stored frames are downscaled to this longer side
  int jpeg_quality = 75;
  double clip_before_s = 3.0, clip_after_s = 3.0;
};

class EventMedia {
 public:
  EventMedia(MediaParams params, Privacy privacy);

  // One processed frame with its people (image landmarks in the frame's pixels).
  void push(const vision::Frame& frame, const std::vector<vision::TrackedPerson>& people);

  // JPEG of the kept frame nearest time t ("" when none is kept).
  std::string snapshot(double t) const;
  std::string newest() const;               // the latest frame (status page)
  double newest_s() const;                  // −1 when empty
  // The clip of [t0, t1] to `path` (.avi, MJPEG, atomic), at the rate the frames came in.
  // Returns the frames written (0: none kept in that span, nothing written).
  int write_clip(const std::string& path, double t0, double t1) const;
  const MediaParams& params() const { return params_; }

 private:
  struct Kept {
    double time_s = 0;
    std::string jpeg;
  };
  MediaParams params_;
  Privacy privacy_;
  mutable std::mutex mutex_;
  std::deque<Kept> frames_;
};

}  // namespace oad2d::pipeline
