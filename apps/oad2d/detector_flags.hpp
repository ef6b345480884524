#pragma once
// The detector's flags, shared by `oad2d detect` and `oad2d eval-detect` (one wording, one set
// of defaults): windows, threshold, the kinematic check, model folders, the LLM and its fallback.
#include <cstdint>

#include <CLI/CLI.hpp>

#include "oad2d/detect/detector.hpp"

namespace oad2d::cli {

inline void add_detector_flags(CLI::App* cmd, detect::DetectorOptions& d) {
  cmd->add_option("--fallback", d.fallback, "Embedded backend that answers when the LLM fails: text | visual");
  cmd->add_option("--window", d.window_s, "Window length, seconds")->capture_default_str();
  cmd->add_option("--stride", d.stride_s, "Window step, seconds")->capture_default_str();
  cmd->add_option("--min-window", d.min_window_s, "Shortest motion judged, seconds")->capture_default_str();
  cmd->add_flag("--no-kinematic-check", [&d](std::int64_t n) { d.kinematic_check = n == 0; },
                "Judge by the words / features alone (no check of each condition's physical signature)");
  cmd->add_option("--threshold", d.threshold, "Decision threshold on p_abnormal (default: the model's)");
  cmd->add_option("--text-model", d.text_model_dir, "Text classifier folder (default models/detector-text)");
  cmd->add_option("--visual-model", d.visual_model_dir, "Visual classifier folder (default models/detector-visual)");
  cmd->add_option("--m2t", d.m2t_dir, "M2T model folder (default models/m2t)");
  cmd->add_option("--vqvae", d.vqvae_dir, "VQ-VAE model folder (default models/vqvae)");
  cmd->add_option("--llm-url", d.llm.url, "OpenAI-compatible server base URL (or OAD2D_LLM_URL)");
  cmd->add_option("--llm-model", d.llm.model, "Model name (or OAD2D_LLM_MODEL)");
  cmd->add_option("--llm-key", d.llm.api_key, "API key (or OAD2D_LLM_API_KEY)");
  cmd->add_option("--llm-cache", d.llm.cache_dir, "Response cache folder");
  cmd->add_option("--llm-timeout", d.llm.read_timeout_s, "Read timeout, seconds")->capture_default_str();
  cmd->add_option("--llm-retries", d.llm.max_retries, "Retries after a failed request")->capture_default_str();
  cmd->add_option("--llm-concurrency", d.llm.max_concurrency, "Requests in flight")->capture_default_str();
  cmd->add_option("--few-shot", d.few_shot, "Examples in the LLM prompt")->capture_default_str();
  cmd->add_option("--few-shot-seed", d.few_shot_seed, "Seed of the example choice")->capture_default_str();
}

}  // namespace oad2d::cli
