// The motion back end of `analyze` for one tracked person: landmarks → lifted motion →
// global trajectory → verdict, and the result.json entry that describes it.
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"
#include "oad2d/core/npy.hpp"
#include "oad2d/detect/classes.hpp"
#include "oad2d/motion/humanml3d_features.hpp"
#include "oad2d/motion/humanml3d_kinematics.hpp"
#include "oad2d/pipeline/analyze.hpp"
#include "oad2d/pipeline/lift_landmarks.hpp"

namespace oad2d::pipeline {
namespace {

constexpr int kHmlJoints = 22;

// Rounded for the JSON (times to ms, probabilities to 1e-4): stable, readable files.
double r3(double v) { return std::isfinite(v) ? std::round(v * 1000.0) / 1000.0 : v; }
double r4(double v) { return std::isfinite(v) ? std::round(v * 10000.0) / 10000.0 : v; }

nlohmann::ordered_json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(r4(v)) : nlohmann::ordered_json(nullptr);
}

double median_frame_period(const std::vector<PersonObservation>& obs) {
  std::vector<double> d;
  for (std::size_t i = 1; i < obs.size(); ++i) {
    const double dt = obs[i].time_s - obs[i - 1].time_s;
    if (dt > 0) d.push_back(dt);
  }
  if (d.empty()) return 1.0 / 30;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

LandmarkTrack to_track(const PersonBuffer& person, cv::Size image_size) {
  LandmarkTrack track;
  track.person_id = person.id();
  track.fps = 1.0 / median_frame_period(person.observations());
  track.image_width = image_size.width;
  track.image_height = image_size.height;
  track.frames.reserve(person.observations().size());
  for (const auto& o : person.observations()) {
    if (o.world.size() != 33 || o.confidence.size() != 33) continue;
    LandmarkFrame f;
    f.time_s = o.time_s;
    f.frame_index = o.frame_index;
    for (int j = 0; j < 33; ++j) {
      f.world[3 * j] = o.world[j].x;
      f.world[3 * j + 1] = o.world[j].y;
      f.world[3 * j + 2] = o.world[j].z;
      // A pose carried by the flow while the person was lost is a guess: it bridges, at the
      // confidence the completer gave it, but counts as inferred everywhere.
      f.confidence[j] = o.confidence[j];
      f.inferred[j] = (!o.observed || (j < static_cast<int>(o.inferred.size()) && o.inferred[j])) ? 1 : 0;
    }
    if (o.image.size() == 33) {
      f.has_image = true;
      for (int j = 0; j < 33; ++j) {
        f.image[3 * j] = o.image[j].x;
        f.image[3 * j + 1] = o.image[j].y;
        f.image[3 * j + 2] = o.image[j].z;
      }
    }
    track.frames.push_back(f);
  }
  return track;
}

// Without a trajectory model the body stays where the lifting put it (pelvis at the origin);
// only the floor is set, so the height-based cues of a fall remain visible in the features.
Motion place_on_floor(const Motion& root_relative) {
  Motion m = root_relative;
  float lowest = std::numeric_limits<float>::infinity();
  for (std::int64_t t = 0; t < m.frames(); ++t)
    for (int j = 0; j < m.num_joints; ++j) lowest = std::min(lowest, m.joint(t, j)[1]);
  for (std::int64_t t = 0; t < m.frames(); ++t)
    for (int j = 0; j < m.num_joints; ++j) m.joint(t, j)[1] -= lowest;
  return m;
}

nlohmann::ordered_json window_json(const detect::WindowVerdict& w, double offset_s) {
  nlohmann::ordered_json j;
  j["start_s"] = r3(w.start_s + offset_s);
  j["end_s"] = r3(w.end_s + offset_s);
  j["description"] = w.description;
  j["label"] = w.verdict.label.empty() ? "unknown" : w.verdict.label;
  j["condition"] = w.verdict.condition.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(w.verdict.condition);
  j["activity"] = w.verdict.activity.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(w.verdict.activity);
  j["confidence"] = number_or_null(w.verdict.confidence);
  j["p_abnormal"] = number_or_null(w.verdict.p_abnormal);
  j["explanation"] = w.verdict.explanation;
  if (!w.verdict.evidence.empty()) j["evidence"] = w.verdict.evidence;
  if (!w.verdict.overruled_condition.empty()) j["overruled_condition"] = w.verdict.overruled_condition;
  if (w.verdict.raised_by_motion) j["raised_by_motion"] = true;
  j["backend"] = w.backend;
  if (!w.error.empty()) j["error"] = w.error;
  return j;
}

// The person-level explanation, in video time, from the judged windows.
std::string person_explanation(int id, const std::vector<std::pair<const detect::WindowVerdict*, double>>& windows,
                               bool abnormal) {
  char buf[512];
  std::string out;
  if (abnormal) {
    // Merge consecutive abnormal windows into spans and cite each with its description.
    struct Span {
      double a, b, p;
      std::string condition, description, evidence;
      bool raised_by_motion;
    };
    std::vector<Span> spans;
    for (const auto& [w, off] : windows) {
      if (w->verdict.label != "abnormal") continue;
      const double a = w->start_s + off, b = w->end_s + off;
      if (!spans.empty() && a <= spans.back().b + 1e-6 && spans.back().condition == w->verdict.condition) {
        spans.back().b = std::max(spans.back().b, b);
        // The words are cited from a window whose words name the condition, when the span has
        // one; a span the motion alone raised cites what the motion shows.
        auto& s = spans.back();
        const bool better = s.raised_by_motion != w->verdict.raised_by_motion ? !w->verdict.raised_by_motion
                                                                              : w->verdict.p_abnormal > s.p;
        if (better) {
          s.p = w->verdict.p_abnormal;
          s.description = w->description;
          s.evidence = w->verdict.evidence;
          s.raised_by_motion = w->verdict.raised_by_motion;
        }
      } else {
        spans.push_back({a, b, w->verdict.p_abnormal, w->verdict.condition, w->description, w->verdict.evidence,
                         w->verdict.raised_by_motion});
      }
    }
    std::snprintf(buf, sizeof buf, "Person #%d shows signs of abnormal behaviour: ", id);
    out = buf;
    for (std::size_t i = 0; i < spans.size(); ++i) {
      const auto& s = spans[i];
      if (i) out += "; ";
      out += detect::readable_class(s.condition.empty() ? "an abnormal motion" : s.condition) + " from " +
             clock_time(s.a) + " to " + clock_time(s.b);
      if (s.raised_by_motion)
        out += " (seen in the motion itself: " + s.evidence +
               (s.description.empty() ? std::string(")") : "; the words read \"" + s.description + "\")");
      else if (!s.description.empty())
        out += " (the motion reads as \"" + s.description + "\")";
      if (std::isfinite(s.p)) {
        std::snprintf(buf, sizeof buf, ", probability %.2f", s.p);
        out += buf;
      }
    }
    out += ".";
    // What the condition looks like, and what it can be mistaken for: a reader checking the
    // footage should know which ordinary activity to rule out.
    if (!spans.empty()) {
      if (const detect::ClassInfo* info = detect::find_class(spans.front().condition)) {
        if (info->definition && *info->definition) {
          std::string d = info->definition;
          d[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(d[0])));
          out += " " + d + ".";
        }
        if (info->lookalike && *info->lookalike)
          out += " It can be confused with the ordinary " + detect::readable_class(info->lookalike) +
                 "; review the footage.";
      }
    }
    return out;
  }
  // Normal: what the person did, without repeating a description twice in a row.
  std::vector<std::string> seen;
  double worst = -1, worst_at = 0;
  for (const auto& [w, off] : windows) {
    if (!w->description.empty() && (seen.empty() || seen.back() != w->description)) seen.push_back(w->description);
    if (std::isfinite(w->verdict.p_abnormal) && w->verdict.p_abnormal > worst) {
      worst = w->verdict.p_abnormal;
      worst_at = w->start_s + off;
    }
  }
  std::snprintf(buf, sizeof buf, "Person #%d: normal daily behaviour", id);
  out = buf;
  if (!seen.empty()) {
    out += "; the motion reads as ";
    const std::size_t shown = std::min<std::size_t>(seen.size(), 4);
    for (std::size_t i = 0; i < shown; ++i) out += (i ? ", then \"" : "\"") + seen[i] + "\"";
    if (seen.size() > shown) out += ", ...";
  }
  if (worst >= 0) {
    std::snprintf(buf, sizeof buf, ". Highest abnormal probability %.2f (window at %s).", worst,
                  clock_time(worst_at).c_str());
    out += buf;
  } else {
    out += ".";
  }
  return out;
}

struct TrackQuality {
  double median_extent_px = 0;  // longer side of the landmarks' extent, median over observed frames
  double visibility = 0;        // mean visibility of shoulders..ankles over observed frames
};

TrackQuality track_quality(const PersonBuffer& person) {
  static const int kMajor[] = {11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28};
  std::vector<double> extents;
  double vis = 0;
  std::int64_t n = 0;
  for (const auto& o : person.observations()) {
    if (!o.observed || o.image.size() != 33) continue;
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (const auto& p : o.image) x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
    extents.push_back(std::max(x1 - x0, y1 - y0));
    if (o.visibility.size() == 33) {
      for (int k : kMajor) vis += o.visibility[k];
      n += 12;
    }
  }
  TrackQuality q;
  if (!extents.empty()) {
    std::nth_element(extents.begin(), extents.begin() + extents.size() / 2, extents.end());
    q.median_extent_px = extents[extents.size() / 2];
  }
  q.visibility = n ? vis / n : 1.0;
  return q;
}

// Zero-phase Gaussian smoothing of the pelvis path (σ in seconds), the body carried along: on
// real video the trajectory inherits the landmarks' frame-to-frame jitter, which reads as
// bouncing; a fall (≈ 0.5–1 s) survives σ = 0.2 s with its drop intact.
void smooth_root(Motion& m, double sigma_s) {
  const std::int64_t T = m.frames();
  if (sigma_s <= 0 || T < 3) return;
  std::vector<double> root(T * 3);
  for (std::int64_t t = 0; t < T; ++t)
    for (int c = 0; c < 3; ++c) root[t * 3 + c] = m.joint(t, 0)[c];
  // Renormalised at the ends: no pull towards the edge values.
  const std::vector<double> smoothed = motion::hml3d::gaussian_filter1d_renormalized(root, T, 3, sigma_s * m.fps);
  for (std::int64_t t = 0; t < T; ++t)
    for (int j = 0; j < m.num_joints; ++j)
      for (int c = 0; c < 3; ++c) m.joint(t, j)[c] += static_cast<float>(smoothed[t * 3 + c] - root[t * 3 + c]);
}

struct PelvisDrop {
  bool found = false;
  double start_s = 0, end_s = 0, drop_m = 0;
};

// The largest fall of the pelvis inside [a, b] (video time) of the person's 20 fps joints: from
// the highest point before the lowest one, the drop runs from where the height last leaves the
// top 10 % of the fall to where it first enters the bottom 10 %. Only drops of ≥ 0.3 m count
// (sitting down lowers the pelvis ~0.4 m too, but a sit-down is not judged a fall to begin with).
PelvisDrop find_pelvis_drop(const ReportPersonMedia& media, double a, double b) {
  PelvisDrop out;
  const RootSeries s = root_series(media);
  std::int64_t lo = -1, hi = -1;
  for (std::size_t t = 0; t < s.time_s.size(); ++t) {
    if (s.time_s[t] < a - 1e-6 || s.time_s[t] > b + 1e-6) continue;
    if (lo < 0 || s.height_m[t] < s.height_m[lo]) lo = static_cast<std::int64_t>(t);
  }
  if (lo < 0) return out;
  for (std::int64_t t = lo; t >= 0 && s.time_s[t] >= a - 1e-6; --t)
    if (hi < 0 || s.height_m[t] > s.height_m[hi]) hi = t;
  if (hi < 0 || hi >= lo) return out;
  const double top = s.height_m[hi], bottom = s.height_m[lo], drop = top - bottom;
  if (drop < 0.3) return out;
  std::int64_t start = hi, end = lo;
  for (std::int64_t t = hi; t <= lo; ++t)
    if (s.height_m[t] >= top - 0.1 * drop) start = t;
  for (std::int64_t t = start; t <= lo; ++t)
    if (s.height_m[t] <= bottom + 0.1 * drop) {
      end = t;
      break;
    }
  out.found = true;
  out.start_s = s.time_s[start];
  out.end_s = s.time_s[end];
  out.drop_m = drop;
  return out;
}

}  // namespace

PersonMotionResult analyze_person(const PersonBuffer& person, cv::Size image_size, const BackEnd& backend) {
  if (!backend.detector) throw Error("analyze_person: no detector");
  PersonMotionResult out;
  out.media.id = person.id();
  out.media.fps = 20;
  out.media.thumbnails = person.thumbnails();
  nlohmann::ordered_json& j = out.json;
  j["id"] = person.id();
  j["first_s"] = r3(person.first_s());
  j["last_s"] = r3(person.last_s());
  j["frames_seen"] = person.frames_seen();
  std::int64_t observed = 0;
  for (const auto& o : person.observations()) observed += o.observed ? 1 : 0;
  j["observed_fraction"] = r4(person.frames_seen() ? static_cast<double>(observed) / person.frames_seen() : 0.0);
  j["inferred_joint_fraction"] = r4(person.inferred_joint_fraction());

  const double duration = person.last_s() - person.first_s();
  auto not_judged = [&](const std::string& why) {
    j["status"] = "not_judged";
    j["message"] = why;
    j["verdict"] = {{"label", "unknown"}, {"condition", nullptr}, {"confidence", nullptr}, {"explanation", why}};
    if (!j.contains("segments")) j["segments"] = nlohmann::ordered_json::array();
    if (!j.contains("windows")) j["windows"] = nlohmann::ordered_json::array();
    return out;
  };
  if (duration < backend.min_person_s) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "seen for %.1f s only, shorter than the %.1f s a judgement needs", duration,
                  backend.min_person_s);
    return not_judged(buf);
  }

  // Track quality: a false detection (a chair, a reflection) or a person seen too small or too
  // hidden to read their body gives motion the describer will still put words to. Such tracks
  // are listed, not judged (thresholds: docs/analyze.md, measured on real clips).
  const TrackQuality q = track_quality(person);
  j["quality"] = {{"median_extent_px", r3(q.median_extent_px)}, {"major_joint_visibility", r4(q.visibility)}};
  if (image_size.height > 0 && q.median_extent_px < backend.min_extent_fraction * image_size.height) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "seen too small to judge reliably (body %.0f px tall in a %d px frame)",
                  q.median_extent_px, image_size.height);
    return not_judged(buf);
  }
  if (person.frames_seen() > 0 &&
      static_cast<double>(observed) / person.frames_seen() < backend.min_observed_fraction)
    return not_judged("mostly carried by optical flow rather than seen (likely a false detection or a hidden person)");
  if (q.visibility < backend.min_visibility) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "body mostly hidden (mean visibility of the limbs %.2f)", q.visibility);
    return not_judged(buf);
  }

  LiftOptions lift_options;
  lift_options.min_segment_s = backend.min_person_s;
  lift_options.smooth_sigma_s = backend.lift_smooth_sigma_s;
  const LiftResult lifted = lift_landmarks(to_track(person, image_size), lift_options);
  j["camera"] = {{"pitch_deg", r3(lifted.camera.pitch_deg)},
                 {"roll_deg", r3(lifted.camera.roll_deg)},
                 {"up_method", lifted.camera.method}};

  nlohmann::ordered_json segments = nlohmann::ordered_json::array();
  nlohmann::ordered_json windows = nlohmann::ordered_json::array();
  std::vector<std::pair<const detect::WindowVerdict*, double>> judged_windows;
  std::vector<detect::ClipVerdict> verdicts;
  std::vector<double> offsets;
  verdicts.reserve(lifted.segments.size());
  std::string errors;
  for (std::size_t s = 0; s < lifted.segments.size(); ++s) {
    const LiftedSegment& seg = lifted.segments[s];
    const std::int64_t T = seg.motion.motion.frames();
    nlohmann::ordered_json sj;
    sj["start_s"] = r3(seg.start_time_s);
    sj["end_s"] = r3(seg.start_time_s + (T > 0 ? (T - 1) / 20.0 : 0.0));
    sj["frames_20fps"] = T;
    sj["bridged_frames"] = static_cast<std::int64_t>(std::count(seg.bridged.begin(), seg.bridged.end(), 1));
    if (seg.flipped_frames > 0) sj["upside_down_frames"] = seg.flipped_frames;
    if (static_cast<double>(T - 1) / 20.0 < backend.min_person_s || T < 2) {
      sj["status"] = "too_short";
      segments.push_back(sj);
      continue;
    }
    Motion global;
    bool used_cues = false;
    if (backend.trajectory) {
      const bool cues = backend.image_cues && !seg.cues.frames.empty();
      const trajectory::GlobalMotion g = backend.trajectory->predict(seg.motion, cues ? &seg.cues : nullptr);
      global = g.motion;
      // The lifting's per-joint confidence travels with the joints: the detector's kinematic
      // check must know which joints were seen (feet below the frame's edge are guesses).
      if (global.frames() == seg.motion.motion.frames()) global.confidence = seg.motion.motion.confidence;
      used_cues = g.used_cues;
      smooth_root(global, backend.root_smooth_sigma_s);
    } else {
      global = place_on_floor(seg.motion.motion);
    }
    sj["trajectory"] = backend.trajectory ? (used_cues ? "cvae+image_cues" : "cvae") : "none";

    detect::ClipVerdict v;
    try {
      v = backend.detector->judge(global);
    } catch (const InputError& e) {
      sj["status"] = "not_judged";
      sj["error"] = e.what();
      errors += std::string(errors.empty() ? "" : "; ") + e.what();
      segments.push_back(sj);
      continue;
    }
    sj["status"] = v.error.empty() ? "judged" : "not_judged";
    sj["label"] = v.verdict.label.empty() ? "unknown" : v.verdict.label;
    sj["backend"] = v.backend;
    if (!v.error.empty()) {
      sj["error"] = v.error;
      errors += std::string(errors.empty() ? "" : "; ") + v.error;
    }
    segments.push_back(sj);

    // Media and arrays: the 20 fps joints of every judged segment, in order.
    const std::int32_t seg_index = static_cast<std::int32_t>(s);
    if (out.media.joints.empty()) out.media.start_s = seg.start_time_s;
    out.media.joints.insert(out.media.joints.end(), global.positions.begin(), global.positions.end());
    for (std::int64_t t = 0; t < T; ++t) {
      out.media.time_s.push_back(seg.start_time_s + t / 20.0);
      out.segment_of_row.push_back(seg_index);
      out.root_confidence.push_back(seg.motion.frame_confidence.empty() ? 1.0f : seg.motion.frame_confidence[t]);
      for (int j = 0; j < kHmlJoints; ++j)
        out.joint_confidence.push_back(static_cast<std::int64_t>(global.confidence.size()) == T * kHmlJoints
                                           ? global.confidence[t * kHmlJoints + j]
                                           : 1.0f);
    }
    const motion::Features f = motion::compute_features(global);
    out.features.insert(out.features.end(), f.data.begin(), f.data.end());
    for (std::size_t w = 0; w < v.windows.size(); ++w)
      for (int code : v.windows[w].tokens) {
        out.tokens.push_back(code);
        out.token_window.push_back(static_cast<std::int32_t>(windows.size() + w));
      }
    for (const auto& w : v.windows) windows.push_back(window_json(w, seg.start_time_s));
    offsets.push_back(seg.start_time_s);
    verdicts.push_back(std::move(v));
  }
  for (std::size_t s = 0; s < verdicts.size(); ++s)
    for (const auto& w : verdicts[s].windows)
      if (!w.verdict.label.empty()) judged_windows.push_back({&w, offsets[s]});

  j["segments"] = segments;
  j["windows"] = windows;
  if (!lifted.dropped.empty()) {
    nlohmann::ordered_json d = nlohmann::ordered_json::array();
    for (const auto& [a, b] : lifted.dropped) d.push_back({r3(a), r3(b)});
    j["dropped_spans"] = d;
  }
  if (judged_windows.empty()) {
    std::string why = errors.empty() ? "no stretch of the track was long and steady enough to judge"
                                     : "could not be judged: " + errors;
    return not_judged(why);
  }

  // The person's verdict: abnormal when any window is; its condition and time span are those of
  // the most abnormal window.
  const detect::WindowVerdict* worst = nullptr;
  double worst_offset = 0, p_max = -1;
  for (const auto& [w, off] : judged_windows) {
    const double p = std::isfinite(w->verdict.p_abnormal) ? w->verdict.p_abnormal : (w->verdict.label == "abnormal" ? 1.0 : 0.0);
    const bool better = !worst || (w->verdict.label == "abnormal" && worst->verdict.label != "abnormal") ||
                        ((w->verdict.label == "abnormal") == (worst->verdict.label == "abnormal") && p > p_max);
    if (better) worst = w, worst_offset = off, p_max = p;
  }
  out.judged = true;
  out.abnormal = worst->verdict.label == "abnormal";
  out.p_abnormal = p_max;
  nlohmann::ordered_json verdict;
  verdict["label"] = out.abnormal ? "abnormal" : "normal";
  verdict["condition"] = out.abnormal && !worst->verdict.condition.empty() ? nlohmann::ordered_json(worst->verdict.condition)
                                                                           : nlohmann::ordered_json(nullptr);
  verdict["confidence"] = number_or_null(out.abnormal ? worst->verdict.confidence
                                                      : (std::isfinite(worst->verdict.p_abnormal) ? 1 - p_max : NAN));
  verdict["p_abnormal"] = number_or_null(std::isfinite(worst->verdict.p_abnormal) ? p_max : NAN);
  if (out.abnormal) {
    // The span: the merged run of abnormal windows around the most abnormal one.
    double a = worst->start_s + worst_offset, b = worst->end_s + worst_offset;
    bool grew = true;
    while (grew) {
      grew = false;
      for (const auto& [w, off] : judged_windows) {
        if (w->verdict.label != "abnormal") continue;
        const double wa = w->start_s + off, wb = w->end_s + off;
        if (wb >= a - 1e-6 && wa <= b + 1e-6 && (wa < a - 1e-9 || wb > b + 1e-9)) {
          a = std::min(a, wa), b = std::max(b, wb);
          grew = true;
        }
      }
    }
    verdict["start_s"] = r3(a);
    verdict["end_s"] = r3(b);
  }
  std::string explanation = person_explanation(person.id(), judged_windows, out.abnormal);
  // A fall has a moment: the windows say roughly when (4 s each), the pelvis says exactly when
  // it went down. Refine the span to the drop inside it when there is a clear one.
  if (out.abnormal && verdict["condition"] == "falling_down") {
    const PelvisDrop drop = find_pelvis_drop(out.media, verdict["start_s"].get<double>(), verdict["end_s"].get<double>());
    if (drop.found) {
      verdict["event_start_s"] = r3(drop.start_s);
      verdict["event_end_s"] = r3(drop.end_s);
      char buf[200];
      std::snprintf(buf, sizeof buf, " The pelvis drops %.2f m between %s and %s.", drop.drop_m,
                    clock_time(drop.start_s).c_str(), clock_time(drop.end_s).c_str());
      explanation += buf;
    }
  }
  verdict["explanation"] = explanation;
  std::set<std::string> backends;
  for (const auto& v : verdicts)
    if (!v.backend.empty()) backends.insert(v.backend);
  verdict["backend"] = backends.size() == 1 ? *backends.begin() : (backends.empty() ? "" : "mixed");
  j["status"] = "judged";
  j["verdict"] = verdict;
  if (!errors.empty()) j["message"] = errors;
  if (!verdicts.empty()) j["models"] = verdicts.front().models;
  return out;
}

nlohmann::ordered_json overall_verdict(const std::vector<PersonMotionResult>& people, const std::string& why_none) {
  const PersonMotionResult* pick = nullptr;
  for (const auto& p : people) {
    if (!p.judged) continue;
    if (!pick || (p.abnormal && !pick->abnormal) || (p.abnormal == pick->abnormal && p.p_abnormal > pick->p_abnormal))
      pick = &p;
  }
  nlohmann::ordered_json v;
  if (!pick) {
    v["label"] = "unknown";
    v["condition"] = nullptr;
    v["confidence"] = nullptr;
    v["person_id"] = nullptr;
    v["explanation"] = why_none;
    return v;
  }
  const auto& pv = pick->json["verdict"];
  v["label"] = pv["label"];
  v["condition"] = pv["condition"];
  v["confidence"] = pv["confidence"];
  v["person_id"] = pick->json["id"];
  if (pv.contains("start_s")) {
    v["start_s"] = pv["start_s"];
    v["end_s"] = pv["end_s"];
  }
  std::string explanation = pv["explanation"].get<std::string>();
  int abnormal_people = 0, judged = 0;
  for (const auto& p : people) {
    judged += p.judged ? 1 : 0;
    abnormal_people += p.abnormal ? 1 : 0;
  }
  if (!pick->abnormal && judged > 1)
    explanation = "All " + std::to_string(judged) + " people judged behave normally. " + explanation;
  else if (abnormal_people > 1)
    explanation += " (" + std::to_string(abnormal_people - 1) + " more " + (abnormal_people == 2 ? "person" : "people") +
                   " flagged; see below.)";
  v["explanation"] = explanation;
  return v;
}

void write_person_motion(const std::string& path, const PersonMotionResult& p) {
  const std::int64_t T = static_cast<std::int64_t>(p.media.joints.size()) / (kHmlJoints * 3);
  std::vector<double> time = p.media.time_s;
  if (static_cast<std::int64_t>(time.size()) != T) {
    time.resize(T);
    for (std::int64_t t = 0; t < T; ++t) time[t] = p.media.start_s + t / p.media.fps;
  }
  std::vector<float> root(T * 3);
  for (std::int64_t t = 0; t < T; ++t)
    for (int c = 0; c < 3; ++c) root[t * 3 + c] = p.media.joints[t * kHmlJoints * 3 + c];
  const std::int64_t rows = static_cast<std::int64_t>(p.features.size()) / motion::kFeatureDim;
  npz::Members m;
  m.emplace_back("time_s", Array::from<double>({T}, time));
  m.emplace_back("joints", Array::from<float>({T, kHmlJoints, 3}, p.media.joints));
  m.emplace_back("root", Array::from<float>({T, 3}, root));
  m.emplace_back("confidence", Array::from<float>({T}, p.root_confidence));
  std::vector<float> jc = p.joint_confidence;
  jc.resize(T * kHmlJoints, 1.0f);
  m.emplace_back("joint_confidence", Array::from<float>({T, kHmlJoints}, jc));
  m.emplace_back("segment", Array::from<std::int32_t>({T}, p.segment_of_row));
  m.emplace_back("features", Array::from<float>({rows, motion::kFeatureDim}, p.features));
  m.emplace_back("tokens", Array::from<std::int32_t>({static_cast<std::int64_t>(p.tokens.size())}, p.tokens));
  m.emplace_back("token_window",
                 Array::from<std::int32_t>({static_cast<std::int64_t>(p.token_window.size())}, p.token_window));
  npz::save(path, m);
}

}  // namespace oad2d::pipeline
