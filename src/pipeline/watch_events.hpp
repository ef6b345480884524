#pragma once
// WatchEvents: when `watch` opens, raises and closes an abnormal event, from the stream of
// judgements of the people of one camera. Pure logic (no clock, no I/O), so every rule is
// tested on hand-made judgement sequences.
//
// Rules (times are the camera's stream seconds):
//   - a person with no open event judged abnormal `confirmations` times in a row → the event
//     opens, and is raised (once); a fall the motion itself shows (the pelvis drops to the
//     floor: Judgement::seen_in_motion) opens it at once;
//   - further abnormal judgements keep it open; so does a person lying (body far from upright:
//     someone still on the floor after a fall never closes their event by lying quietly);
//   - a person judged normal and not lying for close_normal_s since the last abnormal or lying
//     judgement → closed, "normal again";
//   - the person's track closed (left the view, or lost for the tracker's close-after time)
//     → closed, "person lost". Where no event was open, the verdict on the whole track counts
//     as one more judgement in a row; a track that was never judged in view (shorter than the
//     gate's minimum until it closed: a 2-s clip) has nothing to confirm its verdict with, and
//     an abnormal one opens and closes an event at once (late, but not lost);
//   - the stream ended / the process stops → every open event closed with that reason.
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace oad2d::pipeline {

struct EventParams {
  // Normal (and upright) this long after the last abnormal judgement closes the event. 10 s:
  // ten judgement strides of 1 s, so that one normal window between abnormal ones (a person
  // turning while coughing, say) does not close and re-raise the event. A care-home default,
  // not tuned on any clip.
  double close_normal_s = 10.0;
  // Abnormal judgements in a row that open an event whose only ground is the words (the
  // describer's sentence for a window). The in-view windows overlap by all but a second, so a
  // sentence that is right repeats, and a one-off misreading does not. 2: chosen on the tuning
  // split of benchmarks/real-v1 (docs/watch.md, "Choosing --confirm"): against 1, false alerts
  // 94.5 → 55.6 per hour, falls alerted 41 → 38 of 46, +0.6 s of motion needed after a fall;
  // 3 saves 5.6 more per hour for a further second of delay.
  int confirmations = 2;
};

struct Judgement {
  int person = -1;
  double time_s = 0;         // end of the judged window (the newest frame in it)
  bool abnormal = false;
  bool lying = false;        // the newest second of motion is far from upright (person_is_lying)
  bool seen_in_motion = false;  // a fall the motion shows by itself (Verdict::raised_by_motion)
  std::string condition;     // when abnormal
  double confidence = 0;
  double event_start_s = 0, event_end_s = 0;  // the abnormal span (fall moment when there is one)
  std::string explanation;
};

struct EventAction {
  enum class Kind { Open, Close } kind = Kind::Open;
  int event_no = 0;          // 1, 2, ... per camera
  int person = -1;
  Judgement judgement;       // Open: the one that opened it; Close: the last abnormal one
  std::string reason;        // Close: "normal again" | "person lost" | the stream's reason
};

class WatchEvents {
 public:
  explicit WatchEvents(EventParams params = {}) : params_(params) {}

  std::vector<EventAction> judged(const Judgement& j);
  // The person's track closed; `final_judgement` is their verdict on the whole track (none when
  // the track was too short to judge). `reason`: "person lost", or the stream's end.
  std::vector<EventAction> person_closed(int person, const std::optional<Judgement>& final_judgement,
                                         const std::string& reason = "person lost");
  std::vector<EventAction> close_all(const std::string& reason);

  int open_events() const { return static_cast<int>(open_.size()); }
  // The open event's start (stream time) for this person, if any: the judging window reaches
  // back to it, so that the evidence stays in view while the event lasts.
  std::optional<double> open_since(int person) const;

 private:
  struct OpenEvent {
    int event_no = 0;
    Judgement opened, last_abnormal;
    double last_bad_s = 0;   // last abnormal or lying judgement
  };
  EventAction open(const Judgement& j);
  EventAction close(int person, const std::string& reason);

  EventParams params_;
  std::map<int, OpenEvent> open_;  // person → their open event
  std::map<int, int> streak_;      // person → abnormal judgements in a row, no event open
  std::map<int, bool> judged_in_view_;  // person → had an in-view judgement (until their track closes)
  int next_event_no_ = 1;
};

}  // namespace oad2d::pipeline
