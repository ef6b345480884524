#pragma once
// `oad2d analyze VIDEO --out DIR`: the main job, end to end.
//
//   frames ─decode thread─► flow + people + landmarks (vision::PoseStream, occlusion-completed)
//          ─► PersonBuffer per track ─(track closed)─► back-end worker (back_end.hpp):
//             gate → lift (lift/lift.hpp: BlazePose world → HumanML3D-22, 20 fps, Y up) →
//             global trajectory (CVAE + image cues) → features → tokens → descriptions →
//             verdicts (detect::Detector) → the person's verdict (detect/verdict.hpp)
//          ─► the scene's verdict (detect::scene_verdict) ─► AnalyzeResult
//          ─► DIR/result.json (result_json.hpp), DIR/motion_<id>.npz, DIR/report.html
//
// Concurrency: decoding runs in its own thread (a queue of a few frames); the front end (flow,
// pose) runs on the calling thread; a person whose track has been lost for `close_after_s`
// seconds is handed to a back-end thread, so the motion back end of one person overlaps the
// front end of the rest of the video. Memory: frames are not kept (only the queue), a person
// costs ~1.2 KB per tracked frame until it is judged, then only its 20 fps joints and its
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
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/detect/detector.hpp"
#include "oad2d/detect/verdict.hpp"
#include "oad2d/pipeline/back_end.hpp"
#include "oad2d/pipeline/person_buffer.hpp"
#include "oad2d/vision/pose_video.hpp"

namespace oad2d::pipeline {

struct AnalyzeOptions {
  std::string out_dir;             // required (pose.out_dir stays empty: analyze writes its own files)
  // The front end: input (video file or image folder), model, flow, tracker, proposals,
  // threads, reader, max_frames (−1: whole video), progress.
  vision::PoseVideoOptions pose;
  detect::DetectorOptions detector;
  std::string trajectory_model_dir;   // "" = default models/trajectory
  BackEndParams back_end;             // gate, lifting, trajectory placement (image cues), fall moment
  ThumbnailOptions thumbnails;
  double close_after_s = 2.0;         // a track unseen this long is judged (and a re-entry is a new person)
  bool report = true;
  std::string command_line;
};

struct VideoInfo {
  std::string path;
  int width = 0, height = 0;
  double fps = 0;
  std::int64_t frames = 0;
  double duration_s = 0;
  bool truncated = false;
};

struct AnalyzeTiming {
  double seconds = 0, fps = 0, front_end_seconds = 0, model_seconds = 0, flow_seconds = 0;
  int threads = 0;
};

// Everything result.json says, as values (result_json.hpp writes it; report.html shows it).
struct AnalyzeResult {
  VideoInfo video;
  std::vector<PersonResult> people;      // in result id order
  detect::SceneVerdict verdict;
  std::string message;                   // what was found, in words
  std::string pose_detector_model, pose_landmark_model, trajectory_model;
  nlohmann::ordered_json detector_models;  // Detector::models()
  AnalyzeTiming timing;
  int judged() const;
  // Who answered the judged people: one backend's name, "mixed", or "none".
  std::string answered_backend() const;
  // Model name → what was loaded (file, crc32, ...), as result.json and the report list them.
  std::vector<std::pair<std::string, std::string>> models() const;
};

struct AnalyzeSummary {
  AnalyzeResult result;
  nlohmann::ordered_json json;   // what result.json holds
};

AnalyzeSummary run_analyze(const AnalyzeOptions& options);

// The scene's message: nobody found / nobody judged (and why) / how many judged.
std::string scene_message(const std::vector<PersonResult>& people, double min_person_s);

}  // namespace oad2d::pipeline
