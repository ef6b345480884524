#include "oad2d/pipeline/track_book.hpp"

#include <algorithm>

namespace oad2d::pipeline {

TrackBook::TrackBook(double close_after_s, ThumbnailOptions thumbnails)
    : close_after_s_(close_after_s), thumbnails_(thumbnails) {}

std::vector<std::unique_ptr<PersonBuffer>> TrackBook::add(const vision::PoseFrameResult& r, const vision::Frame& frame) {
  for (const auto& person : r.people) {
    auto it = open_.find(person.id);
    if (it == open_.end()) it = open_.emplace(person.id, std::make_unique<PersonBuffer>(next_result_id_++, thumbnails_)).first;
    it->second->push(person, frame, r.flow, r.frame_index, r.time_s);
    if (person.observed || !last_seen_.count(person.id)) last_seen_[person.id] = r.time_s;
  }
  std::vector<int> lost;
  for (const auto& [id, t] : last_seen_)
    if (r.time_s - t > close_after_s_) lost.push_back(id);
  std::vector<std::unique_ptr<PersonBuffer>> closed;
  for (int id : lost) closed.push_back(close(id));
  return closed;
}

std::vector<std::unique_ptr<PersonBuffer>> TrackBook::close_all() {
  std::vector<int> remaining;
  for (const auto& [id, buffer] : open_) remaining.push_back(id);
  std::vector<std::unique_ptr<PersonBuffer>> closed;
  for (int id : remaining) closed.push_back(close(id));
  std::sort(closed.begin(), closed.end(), [](const auto& a, const auto& b) { return a->id() < b->id(); });
  return closed;
}

std::vector<PersonBuffer*> TrackBook::open() const {
  std::vector<PersonBuffer*> out;
  for (const auto& [id, buffer] : open_) out.push_back(buffer.get());
  std::sort(out.begin(), out.end(), [](const PersonBuffer* a, const PersonBuffer* b) { return a->id() < b->id(); });
  return out;
}

double TrackBook::last_observed_s(int result_id) const {
  for (const auto& [tracker_id, buffer] : open_)
    if (buffer->id() == result_id) {
      auto it = last_seen_.find(tracker_id);
      return it == last_seen_.end() ? -1.0 : it->second;
    }
  return -1.0;
}

std::unique_ptr<PersonBuffer> TrackBook::close(int tracker_id) {
  auto it = open_.find(tracker_id);
  std::unique_ptr<PersonBuffer> out = std::move(it->second);
  open_.erase(it);
  last_seen_.erase(tracker_id);
  return out;
}

}  // namespace oad2d::pipeline
