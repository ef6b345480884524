#pragma once
// The flags of the analyze pipeline, shared by `oad2d analyze` (a file) and `oad2d watch`
// (live cameras): one wording, one set of defaults, one translation into AnalyzeOptions.
#include <string>

#include <CLI/CLI.hpp>

#include "oad2d/pipeline/analyze.hpp"

namespace oad2d::cli {

struct AnalyzeArgs {
  std::string model = "full", flow = "dis", proposals = "auto";
  std::string backend = "text", fallback, trajectory_model, llm_url, llm_model, llm_cache;
  int stride = 1, max_people = 10, max_side = 0;
  double fps = 30.0, window = 4.0, stride_s = 2.0, close_after = 2.0, threshold = -1;
  bool no_cues = false, no_occlusion = false, no_kinematic_check = false;
};

inline void add_analyze_flags(CLI::App* cmd, AnalyzeArgs& a) {
  cmd->add_option("--model", a.model, "Landmark model: lite, full or heavy")->capture_default_str();
  cmd->add_option("--flow", a.flow, "Optical flow: dis, dis-ultrafast, dis-fast, dis-medium, farneback, tvl1 or none")
      ->capture_default_str();
  cmd->add_option("--proposals", a.proposals, "Motion proposals for small people: auto (frames > 720 px), on, off")
      ->capture_default_str();
  cmd->add_option("--backend", a.backend, "Who judges the descriptions: text (embedded), visual (embedded) or llm")
      ->capture_default_str();
  cmd->add_option("--fallback", a.fallback, "Embedded backend to answer when the LLM fails (text or visual)");
  cmd->add_option("--llm-url", a.llm_url, "OpenAI-compatible server (default $OAD2D_LLM_URL)");
  cmd->add_option("--llm-model", a.llm_model, "Model name on that server (default $OAD2D_LLM_MODEL)");
  cmd->add_option("--llm-cache", a.llm_cache, "Folder caching LLM answers by prompt");
  cmd->add_option("--window", a.window, "Judged window length, seconds")->capture_default_str();
  cmd->add_option("--window-stride", a.stride_s, "Step between windows, seconds")->capture_default_str();
  cmd->add_option("--threshold", a.threshold, "Abnormal probability threshold (default: the model's tuned one)");
  cmd->add_option("--trajectory-model", a.trajectory_model, "Trajectory CVAE folder (default models/trajectory)");
  cmd->add_flag("--no-kinematic-check", a.no_kinematic_check,
                "Judge by the words alone (no check of each condition's physical signature in the motion)");
  cmd->add_flag("--no-image-cues", a.no_cues, "Trajectory from the CVAE alone (no bounding-box cues)");
  cmd->add_option("--close-after", a.close_after, "Seconds unseen after which a person's track is judged")
      ->capture_default_str();
  cmd->add_option("--stride", a.stride, "Keep every k-th frame")->capture_default_str();
  cmd->add_option("--fps", a.fps, "Frame rate of an image folder")->capture_default_str();
  cmd->add_option("--max-side", a.max_side, "Downscale frames whose longer side exceeds this (0: no)");
  cmd->add_option("--max-people", a.max_people, "People tracked at once")->capture_default_str();
  cmd->add_flag("--no-occlusion", a.no_occlusion, "No optical-flow completion of occluded joints");
}

inline pipeline::AnalyzeOptions analyze_options(const AnalyzeArgs& a) {
  namespace ov = oad2d::vision;
  pipeline::AnalyzeOptions o;
  o.pose.model = ov::parse_pose_model_complexity(a.model);
  o.pose.flow_enabled = a.flow != "none";
  if (o.pose.flow_enabled) o.pose.flow = ov::parse_flow_method(a.flow);
  o.pose.proposals = ov::parse_proposal_mode(a.proposals);
  o.pose.reader.stride = a.stride;
  o.pose.reader.folder_fps = a.fps;
  o.pose.reader.max_side = a.max_side;
  o.pose.tracker.max_people = a.max_people;
  o.pose.tracker.complete_occlusions = !a.no_occlusion;
  o.detector.backend = a.backend;
  o.detector.fallback = a.fallback;
  o.detector.window_s = a.window;
  o.detector.stride_s = a.stride_s;
  o.detector.threshold = a.threshold;
  o.detector.kinematic_check = !a.no_kinematic_check;
  o.detector.llm.url = a.llm_url;
  o.detector.llm.model = a.llm_model;
  o.detector.llm.cache_dir = a.llm_cache;
  o.trajectory_model_dir = a.trajectory_model;
  o.back_end.placement.image_cues = !a.no_cues;
  o.close_after_s = a.close_after;
  return o;
}

}  // namespace oad2d::cli
