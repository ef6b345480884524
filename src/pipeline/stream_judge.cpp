#include "oad2d/pipeline/stream_judge.hpp"

#include <algorithm>
#include <cmath>

#include "oad2d/skeleton/joint_sets.hpp"

namespace oad2d::pipeline {

vision::PersonTrack track_since(const vision::PersonTrack& track, double t0) {
  vision::PersonTrack out;
  out.id = track.id;
  auto first = std::lower_bound(track.frames.begin(), track.frames.end(), t0,
                                [](const vision::TrackedFrame& f, double t) { return f.time_s < t; });
  out.frames.assign(first, track.frames.end());
  return out;
}

double judge_window_start(double newest_s, std::optional<double> open_since, const StreamJudgeParams& params) {
  double start = newest_s - params.window_s;
  if (open_since) start = std::min(start, *open_since - 1.0);
  return std::max(start, newest_s - params.max_window_s);
}

bool person_is_lying(const PersonResult& person, double last_s, double min_angle_deg) {
  constexpr int kJ = skeleton::kHumanML3DJoints;
  constexpr int kPelvis = 0, kNeck = 12;
  const auto& joints = person.media.joints;
  const std::size_t rows = joints.size() / (kJ * 3);
  if (rows == 0) return false;
  const std::size_t take = std::min<std::size_t>(rows, std::max<std::size_t>(1, std::lround(last_s * person.media.fps)));
  std::vector<double> angles;
  for (std::size_t r = rows - take; r < rows; ++r) {
    const float* row = joints.data() + r * kJ * 3;
    const double dx = row[kNeck * 3] - row[kPelvis * 3], dy = row[kNeck * 3 + 1] - row[kPelvis * 3 + 1],
                 dz = row[kNeck * 3 + 2] - row[kPelvis * 3 + 2];
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (len > 1e-6) angles.push_back(std::acos(std::clamp(dy / len, -1.0, 1.0)) * 180.0 / M_PI);
  }
  if (angles.empty()) return false;
  std::nth_element(angles.begin(), angles.begin() + angles.size() / 2, angles.end());
  return angles[angles.size() / 2] > min_angle_deg;
}

std::optional<Judgement> judgement_of(const PersonResult& person, double time_s) {
  if (!person.judged()) return std::nullopt;
  const detect::PersonVerdict& v = person.verdict;
  Judgement j;
  j.person = person.id;
  j.time_s = time_s;
  j.abnormal = v.verdict.label == "abnormal";
  j.lying = person_is_lying(person);
  j.seen_in_motion = v.verdict.raised_by_motion;
  j.condition = v.verdict.condition;
  j.confidence = v.verdict.confidence;
  j.explanation = v.verdict.explanation;
  if (v.event) {
    j.event_start_s = v.event->start_s;
    j.event_end_s = v.event->end_s;
  } else {
    j.event_start_s = std::isfinite(v.start_s) ? v.start_s : person.first_s;
    j.event_end_s = std::isfinite(v.end_s) ? v.end_s : person.last_s;
  }
  return j;
}

}  // namespace oad2d::pipeline
