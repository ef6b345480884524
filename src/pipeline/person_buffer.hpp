#pragma once
// PersonBuffer: what `analyze` keeps of one tracked person while the video streams past —
// the landmarks of every frame the person was tracked in and a bounded set of thumbnails.
// Nothing else of the frames is kept, so memory grows by ~1.2 KB per tracked frame per person
// (a 10-minute 25 fps video with one person: ~18 MB) whatever the resolution.
//
// Input:  PoseFrameResult people (vision/pose_stream.hpp), one push per frame the person is in.
// Output: the person's vision::PersonTrack (what the lifting stage takes, lift/lift.hpp), and
//         JPEG thumbnails (the person's crop with the skeleton drawn | the optical flow of the
//         same crop).
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "oad2d/pipeline/person_media.hpp"
#include "oad2d/vision/frame.hpp"
#include "oad2d/vision/optical_flow.hpp"
#include "oad2d/vision/person_track.hpp"
#include "oad2d/vision/pose_tracker.hpp"

namespace oad2d::pipeline {

struct ThumbnailOptions {
  double every_s = 2.0;     // at most one thumbnail per person per this many seconds
  int max_count = 24;       // beyond it, every other thumbnail is dropped and every_s doubles
  int height = 120;         // px of the stored JPEG
  int jpeg_quality = 80;
};

class PersonBuffer {
 public:
  PersonBuffer(int id, ThumbnailOptions thumbnails);

  // One tracked frame; `frame`/`flow` are used only when a thumbnail is due.
  void push(const vision::TrackedPerson& person, const vision::Frame& frame, const vision::FlowField& flow,
            std::int64_t frame_index, double time_s);

  // Forgets the frames before time t (watch: a person in view for days keeps a bounded tail).
  void trim_before(double t);

  int id() const { return track_.id; }
  const vision::PersonTrack& track() const { return track_; }
  const std::vector<ReportThumbnail>& thumbnails() const { return thumbnails_; }

 private:
  void add_thumbnail(const vision::TrackedPerson& person, const vision::Frame& frame, const vision::FlowField& flow,
                     double time_s);

  ThumbnailOptions options_;
  double next_thumbnail_s_ = -1e300;
  vision::PersonTrack track_;
  std::vector<ReportThumbnail> thumbnails_;
};

// The person's crop with skeleton | the flow of that crop, `height` px tall, as JPEG bytes.
std::string person_thumbnail_jpeg(const vision::TrackedPerson& person, const vision::Frame& frame,
                                  const vision::FlowField& flow, int height, int jpeg_quality);

}  // namespace oad2d::pipeline
