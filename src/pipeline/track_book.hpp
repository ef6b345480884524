#pragma once
// TrackBook: the open tracks of one video or camera — a PersonBuffer per tracker id, closed
// when the person has not been observed for `close_after_s` (then judged by the back end).
// `analyze` judges the closed tracks only; `watch` also judges the open ones while they are in
// view (stream_judge.hpp). The same book in both is what makes their person ids and final
// verdicts equal on the same file.
//
// A tracker id seen again after its track closed is a new person (they left and came back, or
// the tracker reused the id): a fresh buffer with a fresh result id (0, 1, 2, ... in order of
// first appearance).
#include <map>
#include <memory>
#include <vector>

#include "oad2d/pipeline/person_buffer.hpp"
#include "oad2d/vision/pose_stream.hpp"

namespace oad2d::pipeline {

class TrackBook {
 public:
  TrackBook(double close_after_s, ThumbnailOptions thumbnails);

  // One frame's people into their buffers; returns the tracks that closed with this frame.
  std::vector<std::unique_ptr<PersonBuffer>> add(const vision::PoseFrameResult& r, const vision::Frame& frame);
  // Every open track, closed now (end of the video or stream), in result id order.
  std::vector<std::unique_ptr<PersonBuffer>> close_all();

  // The open buffers, result id order.
  std::vector<PersonBuffer*> open() const;
  // Time the person was last observed (not flow-carried); -1 when not open.
  double last_observed_s(int result_id) const;
  std::size_t size() const { return open_.size(); }

 private:
  std::unique_ptr<PersonBuffer> close(int tracker_id);

  double close_after_s_;
  ThumbnailOptions thumbnails_;
  std::map<int, std::unique_ptr<PersonBuffer>> open_;  // tracker id → buffer
  std::map<int, double> last_seen_;                     // tracker id → time last observed
  int next_result_id_ = 0;
};

}  // namespace oad2d::pipeline
