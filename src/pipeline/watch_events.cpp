#include "oad2d/pipeline/watch_events.hpp"

namespace oad2d::pipeline {

EventAction WatchEvents::open(const Judgement& j) {
  OpenEvent e;
  e.event_no = next_event_no_++;
  e.opened = e.last_abnormal = j;
  e.last_bad_s = j.time_s;
  open_[j.person] = e;
  EventAction a;
  a.kind = EventAction::Kind::Open;
  a.event_no = e.event_no;
  a.person = j.person;
  a.judgement = j;
  return a;
}

EventAction WatchEvents::close(int person, const std::string& reason) {
  const OpenEvent e = open_.at(person);
  open_.erase(person);
  EventAction a;
  a.kind = EventAction::Kind::Close;
  a.event_no = e.event_no;
  a.person = person;
  a.judgement = e.last_abnormal;
  a.reason = reason;
  return a;
}

std::vector<EventAction> WatchEvents::judged(const Judgement& j) {
  judged_in_view_[j.person] = true;
  auto it = open_.find(j.person);
  if (it == open_.end()) {
    int& streak = streak_[j.person];
    streak = j.abnormal ? streak + 1 : 0;
    if (j.abnormal && (j.seen_in_motion || streak >= params_.confirmations)) {
      streak_.erase(j.person);
      return {open(j)};
    }
    return {};
  }
  OpenEvent& e = it->second;
  if (j.abnormal) e.last_abnormal = j;
  if (j.abnormal || j.lying) {
    e.last_bad_s = j.time_s;
    return {};
  }
  if (j.time_s - e.last_bad_s >= params_.close_normal_s) return {close(j.person, "normal again")};
  return {};
}

std::vector<EventAction> WatchEvents::person_closed(int person, const std::optional<Judgement>& final_judgement,
                                                    const std::string& reason) {
  // The verdict on the whole track counts as one more judgement in a row: a fall seen only at
  // the end still opens (and at once closes) an event, a lone misreading still does not.
  std::vector<EventAction> out;
  const bool in_view = judged_in_view_.count(person) > 0;
  judged_in_view_.erase(person);
  if (!open_.count(person) && final_judgement) {
    if (in_view) {
      out = judged(*final_judgement);
      judged_in_view_.erase(person);
    } else if (final_judgement->abnormal) {
      out.push_back(open(*final_judgement));
    }
  }
  streak_.erase(person);
  if (open_.count(person)) out.push_back(close(person, reason));
  return out;
}

std::vector<EventAction> WatchEvents::close_all(const std::string& reason) {
  std::vector<int> people;
  for (const auto& [person, e] : open_) people.push_back(person);
  std::vector<EventAction> out;
  for (int p : people) out.push_back(close(p, reason));
  return out;
}

std::optional<double> WatchEvents::open_since(int person) const {
  auto it = open_.find(person);
  if (it == open_.end()) return std::nullopt;
  return it->second.opened.event_start_s;
}

}  // namespace oad2d::pipeline
