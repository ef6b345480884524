// The back end of `analyze` for one tracked person (back_end.hpp): the stage calls, in order.
#include <algorithm>
#include <optional>

#include <spdlog/spdlog.h>

#include "oad2d/skeleton/joint_sets.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/pipeline/back_end.hpp"

namespace oad2d::pipeline {
namespace {

constexpr int kJ = skeleton::kHumanML3DJoints;

// What the track itself says, before any judgement.
PersonResult describe_track(const vision::PersonTrack& track, const std::vector<ReportThumbnail>& thumbnails) {
  PersonResult out;
  out.id = track.id;
  out.first_s = track.first_s();
  out.last_s = track.last_s();
  out.frames_seen = track.frames_seen();
  out.observed_fraction = vision::observed_fraction(track);
  out.inferred_joint_fraction = vision::inferred_joint_fraction(track);
  out.media.fps = motion::kMotionFps;
  out.media.thumbnails = thumbnails;
  return out;
}

SegmentResult segment_summary(const lift::LiftedSegment& seg) {
  SegmentResult s;
  s.frames = seg.motion.motion.frames();
  s.start_s = seg.start_time_s;
  s.end_s = seg.start_time_s + (s.frames > 0 ? (s.frames - 1) / motion::kMotionFps : 0.0);
  s.bridged_frames = static_cast<std::int64_t>(std::count(seg.bridged.begin(), seg.bridged.end(), 1));
  s.upside_down_frames = seg.flipped_frames;
  return s;
}

// The 20 fps rows of a judged segment, appended to the person's media and arrays.
void append_rows(PersonResult& out, const lift::LiftedSegment& seg, const Motion& global, const motion::Features& f,
                 std::int32_t segment_index) {
  const std::int64_t T = global.frames();
  if (out.media.joints.empty()) out.media.start_s = seg.start_time_s;
  out.media.joints.insert(out.media.joints.end(), global.positions.begin(), global.positions.end());
  const bool has_joint_conf = static_cast<std::int64_t>(global.confidence.size()) == T * kJ;
  for (std::int64_t t = 0; t < T; ++t) {
    out.media.time_s.push_back(seg.start_time_s + t / motion::kMotionFps);
    out.segment_of_row.push_back(segment_index);
    out.root_confidence.push_back(seg.motion.frame_confidence.empty() ? 1.0f : seg.motion.frame_confidence[t]);
    for (int j = 0; j < kJ; ++j) out.joint_confidence.push_back(has_joint_conf ? global.confidence[t * kJ + j] : 1.0f);
  }
  out.features.insert(out.features.end(), f.data.begin(), f.data.end());
}

void append_tokens(PersonResult& out, const detect::ClipVerdict& v, std::size_t first_window) {
  for (std::size_t w = 0; w < v.windows.size(); ++w)
    for (int code : v.windows[w].tokens) {
      out.tokens.push_back(code);
      out.token_window.push_back(static_cast<std::int32_t>(first_window + w));
    }
}

detect::PelvisHeight pelvis_height(const ReportPersonMedia& media) {
  const RootSeries s = root_series(media);
  return {s.time_s, s.height_m};
}

// One person up to the judgement: what the track says, the gate, the lifting and each
// segment either placed (to be judged) or set aside (too short).
struct PreparedPerson {
  PersonResult out;
  bool gated = false;                          // not judged at all (out.verdict says why)
  std::vector<SegmentResult> summaries;        // per lifted segment
  std::vector<std::optional<PlacedSegment>> placed;  // per lifted segment; empty = too short
  lift::LiftResult lifted;
};

PreparedPerson prepare_person(const PersonJob& job, cv::Size image_size, const BackEndParams& params) {
  PreparedPerson p;
  p.out = describe_track(*job.track, *job.thumbnails);
  if (auto why = gate_track(*job.track, image_size, params.gate, &p.out.quality)) {
    p.out.verdict = detect::person_not_judged(job.track->id, *why);
    p.gated = true;
    return p;
  }
  lift::LiftOptions lift_options = params.lift;
  lift_options.min_segment_s = params.gate.min_person_s;
  p.lifted = lift::lift_person(*job.track, image_size, lift_options);
  p.out.camera = p.lifted.camera;
  p.out.dropped = p.lifted.dropped;
  for (const lift::LiftedSegment& seg : p.lifted.segments) {
    SegmentResult summary = segment_summary(seg);
    const bool too_short = (summary.frames - 1) / motion::kMotionFps < params.gate.min_person_s || summary.frames < 2;
    if (too_short) {
      summary.status = "too_short";
      p.placed.emplace_back();
    } else {
      p.placed.emplace_back(place_segment(seg, params.placement));
      summary.trajectory = p.placed.back()->trajectory;
    }
    p.summaries.push_back(summary);
  }
  return p;
}

// The person's result from the outcomes of their placed segments (in segment order).
PersonResult finish_person(PreparedPerson& p, const std::vector<const detect::Detector::JudgeOutcome*>& outcomes,
                           const std::vector<motion::Features>& features, int track_id, const BackEndParams& params) {
  PersonResult& out = p.out;
  std::vector<detect::JudgedSegment> judged;
  std::size_t windows = 0, next = 0;
  for (std::size_t s = 0; s < p.placed.size(); ++s) {
    SegmentResult summary = p.summaries[s];
    if (!p.placed[s]) {
      out.segments.push_back(summary);
      continue;
    }
    const lift::LiftedSegment& seg = p.lifted.segments[s];
    const detect::Detector::JudgeOutcome& o = *outcomes[next];
    const motion::Features& f = features[next++];
    if (!o.input_error.empty()) {
      summary.status = "not_judged";
      summary.error = o.input_error;
      judged.push_back({nullptr, seg.start_time_s, o.input_error});
      out.segments.push_back(summary);
      continue;
    }
    append_rows(out, seg, p.placed[s]->global, f, static_cast<std::int32_t>(s));
    const detect::ClipVerdict& v = o.verdict;
    summary.status = v.error.empty() ? "judged" : "not_judged";
    summary.detector_answered = true;
    summary.label = v.verdict.label;
    summary.backend = v.backend;
    summary.error = v.error;
    out.segments.push_back(summary);
    append_tokens(out, v, windows);
    windows += v.windows.size();
    judged.push_back({&v, seg.start_time_s, ""});
  }
  out.verdict = detect::person_verdict(track_id, judged, pelvis_height(out.media), params.fall);
  return std::move(out);
}

}  // namespace

std::vector<PersonResult> analyze_people(const std::vector<PersonJob>& people, cv::Size image_size,
                                         const detect::Detector& detector, const BackEndParams& params) {
  std::vector<PreparedPerson> prepared;
  prepared.reserve(people.size());
  for (const PersonJob& job : people) prepared.push_back(prepare_person(job, image_size, params));

  // Every placed segment of every person, judged together (one describer batch for all).
  std::vector<detect::Detector::JudgeRequest> requests;
  std::vector<std::size_t> owner;  // request → person
  for (std::size_t k = 0; k < prepared.size(); ++k)
    for (const auto& placed : prepared[k].placed)
      if (placed) {
        requests.push_back({&placed->global, nullptr});
        owner.push_back(k);
      }
  std::vector<motion::Features> features(requests.size());
  for (std::size_t r = 0; r < requests.size(); ++r) requests[r].features_out = &features[r];
  const auto outcomes = requests.empty() ? std::vector<detect::Detector::JudgeOutcome>{} : detector.judge_many(requests);

  std::vector<PersonResult> results;
  results.reserve(people.size());
  for (std::size_t k = 0, r = 0; k < prepared.size(); ++k) {
    if (prepared[k].gated) {
      results.push_back(std::move(prepared[k].out));
      continue;
    }
    std::vector<const detect::Detector::JudgeOutcome*> mine;
    std::vector<motion::Features> my_features;
    for (; r < owner.size() && owner[r] == k; ++r) {
      mine.push_back(&outcomes[r]);
      my_features.push_back(std::move(features[r]));
    }
    results.push_back(finish_person(prepared[k], mine, my_features, people[k].track->id, params));
  }
  return results;
}

PersonResult analyze_person(const vision::PersonTrack& track, const std::vector<ReportThumbnail>& thumbnails,
                            cv::Size image_size, const detect::Detector& detector, const BackEndParams& params) {
  return std::move(analyze_people({PersonJob{&track, &thumbnails}}, image_size, detector, params).front());
}

}  // namespace oad2d::pipeline
