#pragma once
// `oad2d analyze VIDEO --out DIR`: the main job, end to end.
//
//   frames ─decode thread─► flow + people + landmarks (vision::PoseStream, occlusion-completed)
//          ─► PersonBuffer per track ─(track closed)─► back-end worker:
//             lift (BlazePose world → HumanML3D-22, 20 fps, Y up) → global trajectory (CVAE +
//             image cues) → features → tokens → descriptions → verdict (detect::Detector)
//          ─► DIR/result.json, DIR/motion_<id>.npz, DIR/report.html
//
// Concurrency: decoding runs in its own thread (a queue of a few frames); the front end (flow,
// pose) runs on the calling thread; a person whose track has been lost for `close_after_s`
// seconds is handed to a back-end thread, so the motion back end of one person overlaps the
// front end of the rest of the video. Memory: frames are not kept (only the queue), a person
// costs ~1 KB per tracked frame until it is judged, then only its 20 fps joints and its
// result.
//
// Results (docs/analyze.md; the JSON schema is docs/result.schema.json, checked by the tests):
//   result.json   {"format": "oad2d-analyze", "version": 1, "oad2d_version", "video": {...},
//                  "person_found", "message", "verdict": {...}, "people": [...],
//                  "backends": {...}, "models": {...}, "timing": {...}, "options": {...}}
//   motion_<id>.npz  per judged person: "time_s" (T,) video time of each 20 fps row,
//                  "joints" (T,22,3) global HumanML3D-22, "root" (T,3), "confidence" (T,),
//                  "features" (T−1,263) per segment concatenated, "segment" (T,) int32 index,
//                  "tokens" (N,) int32 and "token_window" (N,) int32 (window of each token run)
//   report.html   report_html.hpp
// A video in which nobody is found, or nobody long enough to judge, still gets result.json and
// report.html with "person_found" / the people and a message saying what was found; that is
// not an error (exit 0). An unreadable file → InputError (exit 3), nothing written.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/detect/detector.hpp"
#include "oad2d/pipeline/person_buffer.hpp"
#include "oad2d/trajectory/trajectory.hpp"
#include "oad2d/vision/pose_video.hpp"

namespace oad2d::pipeline {

struct AnalyzeOptions {
  std::string input;               // video file or image folder
  std::string out_dir;             // required
  vision::PoseVideoOptions pose;   // model, flow, tracker, proposals, threads, reader
  detect::DetectorOptions detector;
  std::string trajectory_model_dir;   // "" = default models/trajectory
  bool image_cues = true;             // fuse bounding-box cues into the trajectory
  ThumbnailOptions thumbnails;
  std::int64_t max_frames = -1;       // −1: whole video
  double close_after_s = 2.0;         // a track unseen this long is judged (and a re-entry is a new person)
  // Tracks seen for less than this are listed, not judged (0 = the detector's min window). 2 s
  // is HumanML3D's shortest motion (min_motion_len 40 frames at 20 fps, as in T2M-GPT / TM2T):
  // the describer never learnt to put words to less, and on real video the tracks that short
  // are passers-by and flickering false detections (docs/analyze.md).
  double min_person_s = 2.0;
  bool report = true;
  bool progress = true;
  std::string command_line;
};

struct AnalyzeSummary {
  nlohmann::ordered_json result;   // what result.json holds
  std::int64_t frames = 0;
  int people = 0, judged = 0;
  double seconds = 0, fps = 0;
};

AnalyzeSummary run_analyze(const AnalyzeOptions& options);

// The network threads `oad2d analyze` uses when --threads is not given: all cores but one,
// which is left to the decoding thread and its optical flow (at least 1). Measured on 2 cores
// (docs/analyze.md, "Speed and memory"): 1 network thread + the flow ahead runs 1.1–1.6×
// faster than 2 threads, which contend with the flow and with the back end's M2T.
int default_analyze_threads();

// ---- the back end on its own (tests, other front ends) -------------------------------------

struct PersonMotionResult {
  nlohmann::ordered_json json;        // one entry of result["people"]
  ReportPersonMedia media;            // joints + thumbnails for the report
  std::vector<float> root_confidence; // per 20 fps row
  std::vector<float> joint_confidence;  // per 20 fps row × 22 joints (the lifting's)
  std::vector<float> features;        // (rows, 263) concatenated over segments
  std::vector<std::int32_t> segment_of_row;  // per 20 fps row of media.joints
  std::vector<std::int32_t> tokens, token_window;
  bool judged = false;
  bool abnormal = false;
  double p_abnormal = 0;
};

struct BackEnd {
  const trajectory::TrajectoryModel* trajectory = nullptr;  // null: root kept at the lifted hips
  const detect::Detector* detector = nullptr;               // required
  bool image_cues = true;
  double min_person_s = 1.0;
  // Zero-phase smoothing of the lifted landmarks (LiftOptions::smooth_sigma_s). Real BlazePose
  // world landmarks of people 50–300 px tall jitter by centimetres from frame to frame, which the
  // describer reads as jumps and gestures; see docs/analyze.md for the measurement.
  double lift_smooth_sigma_s = 0.08;
  double root_smooth_sigma_s = 0.2;   // the same for the predicted pelvis path (analyze_person.cpp)
  // Track quality gates (analyze_person): below any of them a track is listed, not judged.
  double min_extent_fraction = 0.08;   // median body extent / frame height
  double min_observed_fraction = 0.5;  // frames the landmark model saw the person (not flow-carried)
  double min_visibility = 0.55;        // mean visibility of shoulders, elbows, wrists, hips, knees, ankles
};

// One tracked person's observations (any frame rate, time stamps in video seconds) → motion,
// trajectory and verdict. `image_size` is the video's (for the cues).
PersonMotionResult analyze_person(const PersonBuffer& person, cv::Size image_size, const BackEnd& backend);

// The clip-level verdict over people (the most abnormal judged person, else normal when any
// was judged, else label "unknown" with the reason).
nlohmann::ordered_json overall_verdict(const std::vector<PersonMotionResult>& people, const std::string& why_none);

// motion_<id>.npz of a judged person (atomic).
void write_person_motion(const std::string& path, const PersonMotionResult& person);

}  // namespace oad2d::pipeline
