#pragma once
// `oad2d train-detector`: the two embedded classifiers from a synthetic corpus.
//
// Windows: every clip of the train / val splits is cut as the detector cuts motion
// (plan_windows with window_s / stride_s / min_window_s); a window's class is window_class()
// of the clip's per-row classes (labels.jsonl segments).
// Text classifier: trained on one description per window —
//   "generated": the default M2T model's greedy description of the window (what the detector
//                will see at run time; the same describer for train and test),
//   "reference": the corpus captions of the window (the whole-clip captions, or for chained
//                clips the captions of the segment covering most of the window), every caption
//                one training document,
//   "mixed":     both.
//   Calibrated (temperature) on the val windows' generated descriptions when an M2T model is
//   present, else on their reference captions.
// Visual classifier: visual_classifier.hpp on the train clips, validated/calibrated on val.
// "stand" windows: the corpus has no clip of a person just standing, which real capture is
// full of (between actions, at the start and end of a take), so idle_clips clips (idle_clips/16
// more for val) are synthesised: the first pose of a random standing training clip of a normal
// class, held for 2–5 s while the body above the feet shifts its weight sideways (1.5–5 cm at
// 0.15–0.6 Hz) and a little back and forth, the arms drifting by 1–3 cm; through the HumanML3D
// processing to features; class "stand". They join the train / val splits of both classifiers
// (described by the M2T model like every other window).
// Threshold: the clip-level decision threshold on p_abnormal (max over windows) that maximises
// the binary macro F1 on the val clips (grid 0.20 … 0.80, step 0.05; ties → nearer 0.5).
//
// Output folders (each written only when its path is non-empty; files atomic):
//   TEXT_DIR/text_model.json  TextClassifier file
//   TEXT_DIR/examples.json    few-shot pool for the LLM prompt: up to 40 training windows per
//                             class [{"descriptions": [{"start_s","end_s","text"}], "label",
//                             "condition"}] (seeded choice)
//   TEXT_DIR/meta.json        {"format": "oad2d-detector-text", "version": 1, "config",
//                              "description_source", "window": {...}, "threshold", "seed",
//                              "data": {...}, "m2t", "vqvae", "metrics": {"val": ...},
//                              "command_line", "seconds"}
//   VISUAL_DIR/visual_model.pt, VISUAL_DIR/meta.json (same shape, "oad2d-detector-visual",
//                              plus "train_log")
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "oad2d/detect/text_classifier.hpp"
#include "oad2d/detect/visual_classifier.hpp"

namespace oad2d::detect {

struct TrainDetectorTask {
  std::string data_dir;
  std::string text_out, visual_out;  // "" = do not train that one
  std::string m2t_dir, vqvae_dir;    // "" = model_dir("m2t") / ("vqvae"), core/model_dir.hpp
  std::string descriptions = "generated";  // generated | reference | mixed
  double window_s = 4.0, stride_s = 2.0, min_window_s = 1.0;
  TextClassifierConfig text;
  VisualClassifierConfig visual;
  std::uint64_t seed = 1;
  std::int64_t max_clips = 0;  // 0 = all (tests use a few)
  int idle_clips = 80;         // synthesised "stand" clips for training (0 = none)
  bool progress = false;
  std::string command_line;
  // The visual classifier's checkpoint (VISUAL_OUT/checkpoint.pt, written every minute and at
  // each epoch's end): continue from it, keep it at the end, testing aid.
  bool resume = false;
  bool keep_checkpoint = false;
  std::int64_t kill_after_step = -1;
};

// Returns {"text": meta, "visual": meta} for what was trained.
nlohmann::json train_detector(const TrainDetectorTask& task);

}  // namespace oad2d::detect
