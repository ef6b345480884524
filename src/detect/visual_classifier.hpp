#pragma once
// The paper's "purely visual" baseline: a small temporal CNN over windows of HumanML3D
// features, no language in between. Torch-free header; the network is in visual_classifier.cpp.
//
// Network: features normalised by the training corpus's Mean/Std → 1-D convolutions over time
// (263 → width, then layers−1 residual blocks of width channels, kernel `kernel`, dilations
// 1, 2, 4, …, ReLU) → mean and max over the valid rows (padding masked) → dropout → linear to
// the classes. Softmax with a temperature fitted on the validation windows (as the text
// classifier).
// Training: each epoch draws one random window from every training clip, of a random length
// in [min_window_rows, window_rows] (the whole clip when shorter), so that short real clips are
// in distribution; its label is window_class() of the clip's per-row classes. Augmentation,
// aimed at the gap between synthetic and real capture: the window's speed is changed by
// resampling to ×[1 − time_stretch, 1 + time_stretch] (velocity features scaled to match), a
// per-window constant offset (pose_jitter × std) is added to the pose features (a different
// body and habitual posture), and Gaussian noise (noise × std) to every value. rot_data (the
// IK joint rotations, whose statistics differ most between the synthetic bodies and real mocap)
// is zeroed unless use_rotations. AdamW, cross-entropy, cosine learning rate.
// Deterministic for a seed and thread count.
//
// Model file: MODEL_DIR/visual_model.pt (nn/checkpoint.hpp module file; info JSON {"format":
// "oad2d-visual-classifier", "version": 1, "config", "classes", "temperature"}), mean/std are
// buffers of the module.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "oad2d/motion/humanml3d_features.hpp"

namespace oad2d::detect {

struct VisualClassifierConfig {
  int width = 96;
  int layers = 3;
  int kernel = 5;
  double dropout = 0.2;
  int epochs = 40;
  int batch = 32;
  double lr = 2e-3;
  double weight_decay = 1e-4;
  double noise = 0.15;
  double time_stretch = 0.2;
  double pose_jitter = 0.5;     // per-window constant offset of the pose features (× std)
  bool use_rotations = false;   // feed rot_data (67:193) to the network
  int min_window_rows = 20;     // training windows are min..window_rows long
  int window_rows = 80;
  std::uint64_t seed = 1;
  nlohmann::json to_json() const;
  static VisualClassifierConfig from_json(const nlohmann::json& j);
};

// A clip with the class index of every feature row.
struct LabelledClip {
  std::string id;
  motion::Features features;
  std::vector<int> row_class;  // features.frames entries, indices into the class list
};

// The label of rows [begin, end) of a clip: a condition class that covers at least
// min(20 rows, half the window) of it wins (a short fall inside a long walk is what matters);
// otherwise the class with the most rows (the lower index on a tie).
int window_class(const std::vector<int>& row_class, std::int64_t begin, std::int64_t end,
                 const std::vector<bool>& abnormal);

// Where VisualClassifier::train keeps its resumable checkpoint (nn/checkpoint.hpp).
struct VisualTrainCheckpoint {
  std::string path;               // "" = no checkpoint (the run starts over if stopped)
  bool resume = false;            // continue from `path` when it holds this run's checkpoint
  double every_seconds = 60;      // also between epochs' ends (0: at epoch ends only)
  std::int64_t kill_after_step = -1;  // testing aid: SIGKILL itself after this step
};

class VisualClassifier {
 public:
  VisualClassifier();
  ~VisualClassifier();
  VisualClassifier(VisualClassifier&&) noexcept;
  VisualClassifier& operator=(VisualClassifier&&) noexcept;

  // Defined in the train layer (train/visual_classifier_train.cpp: link oad2d::train).
  // mean/std: 263 each (the corpus's Mean.npy/Std.npy). abnormal: parallel to classes.
  static VisualClassifier train(const std::vector<LabelledClip>& train_clips,
                                const std::vector<LabelledClip>& val_clips,
                                const std::vector<std::string>& classes, const std::vector<bool>& abnormal,
                                const std::vector<float>& mean, const std::vector<float>& std,
                                const VisualClassifierConfig& config, bool progress,
                                nlohmann::json* log = nullptr, const VisualTrainCheckpoint& checkpoint = {});

  const std::vector<std::string>& classes() const;
  const VisualClassifierConfig& config() const;
  double temperature() const;
  std::int64_t parameter_count() const;

  // Raw features, one window each (≥ 1 row); probabilities parallel to classes().
  std::vector<std::vector<double>> predict_proba(const std::vector<motion::Features>& windows) const;

  void save(const std::string& path, const nlohmann::json& extra = {}) const;  // atomic
  static VisualClassifier load(const std::string& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace oad2d::detect
