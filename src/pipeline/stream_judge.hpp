#pragma once
// What `watch` judges while a person is still in view, and how a person's result becomes one
// judgement of the event rules (watch_events.hpp).
//
//   open PersonBuffer ─(every every_s of stream time)─► track_since(window start) ─► the same
//   back end as analyze (analyze_people) ─► PersonResult ─judgement_of─► Judgement
//
// The window is the last window_s seconds of the track, reaching back to the start of the
// person's open event (at most max_window_s) so that the evidence of a fall stays in the
// window while the person is still down. Torch-free.
#include <optional>

#include "oad2d/pipeline/back_end.hpp"
#include "oad2d/pipeline/watch_events.hpp"
#include "oad2d/vision/person_track.hpp"

namespace oad2d::pipeline {

struct StreamJudgeParams {
  // Judge each person in view this often. 1 s: with the detector's 4-s windows every 2 s this
  // keeps the alert within a few seconds of the motion (docs/watch.md: latency figures).
  double every_s = 1.0;
  // The judged stretch: 6 s holds two of the detector's 4-s windows (stride 2 s), the last of
  // which ends at the newest frame.
  double window_s = 6.0;
  double max_window_s = 30.0;
  // A person's buffer keeps the last keep_s seconds (memory stays flat for someone in view for
  // days); their verdict when the track closes is on that stretch. 10 min: longer than any
  // clip of the benchmark, so that on those files watch and analyze judge the same frames.
  double keep_s = 600.0;
};

// The frames of `track` from time t0 on (the whole track when t0 is before its start).
vision::PersonTrack track_since(const vision::PersonTrack& track, double t0);

// Where the judging window of a person starts: the newest `window_s`, or back to their open
// event's start (`open_since`, minus 1 s for the motion before it), at most `max_window_s`.
double judge_window_start(double newest_s, std::optional<double> open_since, const StreamJudgeParams& params);

// Is the person lying: the median angle between the torso (pelvis → neck) and the vertical
// over the last `last_s` seconds of their judged motion exceeds `min_angle_deg`. 60°: upright
// standing and sitting keep the torso within ~30° of vertical, lying is ~90°; midway between,
// not tuned on any clip. False when nothing was judged.
bool person_is_lying(const PersonResult& person, double last_s = 1.0, double min_angle_deg = 60.0);

// The person's result as a judgement at stream time `time_s`; nullopt when not judged.
std::optional<Judgement> judgement_of(const PersonResult& person, double time_s);

}  // namespace oad2d::pipeline
