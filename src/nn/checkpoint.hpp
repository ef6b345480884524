#pragma once
// Model files and resumable training checkpoints for every LibTorch trainer (VQ-VAE, M2T, ...).
// The header is torch-free: torch types are only forward-declared, so torch-free code can name
// the functions; callers that pass modules include <torch/torch.h> in their own .cpp.
//
// ── Model file (MODEL_DIR/model.pt) ───────────────────────────────────────────────────────
// A plain LibTorch archive (torch::serialize::OutputArchive, the zip format of torch::save):
// the module's parameters and buffers under their nested names (as Module::save writes them)
// plus one string entry "oad2d_info" holding JSON the trainer chooses (config, ...).
//
//   oad2d::nn::ModelFileInfo w = oad2d::nn::save_module_file("m/model.pt", *net, info_json);
//   nlohmann::json info = oad2d::nn::load_module_file("m/model.pt", *net);
//
// save_module_file writes atomically (temp file + rename) and returns the size and CRC-32 of
// the bytes written; record them in meta.json and pass them back to load_module_file as
// `expect` to detect a replaced / damaged file. load_module_file reads every parameter and
// buffer of `module` (recursively), checks that each exists in the file with the same shape
// and dtype, and copies it in bit-for-bit; entries in the file that the module does not have
// are an error too. Any failure throws oad2d::InputError naming the file and the entry.
//
// ── Training checkpoint (e.g. MODEL_DIR/checkpoint.pt) ────────────────────────────────────
// One file holding everything a trainer needs to continue as if never interrupted:
//   - the named modules' parameters and buffers, the named optimizers' state (Adam moments,
//     step counts, param-group options such as the current lr)
//   - the default CPU torch generator's state (weight init, randperm, dropout, ...)
//   - TrainingState: epoch / step / position inside the epoch, the std::mt19937_64 that the
//     trainer draws its data order from, the current epoch's data order, the running sums of
//     the epoch's metrics, the JSON metrics log so far, the trainer's config and free "extra"
//     JSON.
// File layout (little-endian):
//   [0,8)   magic "OAD2DCKP"
//   [8,12)  u32 format version (1)
//   [12,16) u32 reserved (0)
//   [16,24) u64 payload size in bytes
//   [24,28) u32 CRC-32 (zlib) of the payload
//   [28,32) u32 reserved (0)
//   [32,..) payload: a LibTorch archive with entries "state" (JSON string of TrainingState),
//           "torch_rng" (uint8 tensor), "modules/<name>" and "optimizers/<name>" (nested
//           archives)
// It is written to PATH.tmp-XXXXXX, fsync'd, then renamed over PATH, so a kill -9 at any
// moment leaves either the previous checkpoint or the new one. Loading checks the magic, the
// version, the size (truncation) and the CRC before torch parses anything, then that every
// module/optimizer the caller names is present; any problem → oad2d::InputError
// "PATH: corrupt checkpoint: ...". Optimizers must be constructed over the same parameters in
// the same order as when saved (their state is matched by position, as LibTorch does).
//
//   // in the trainer's .cpp, after building `net`, `opt` exactly as for a fresh run:
//   oad2d::nn::CheckpointParts parts{{{"net", net.get()}}, {{"opt", &opt}}};
//   oad2d::nn::TrainingState st;
//   if (resume && oad2d::nn::checkpoint_exists(path)) {
//     if (oad2d::nn::peek_checkpoint(path).config != config_json) throw UsageError(...);
//     st = oad2d::nn::load_checkpoint(path, parts);   // restores net, opt, torch RNG
//   } else {
//     torch::manual_seed(seed); st.rng.seed(seed); st.config = config_json;
//   }
//   ... train, calling oad2d::nn::save_checkpoint(path, parts, st) whenever st is consistent
//   (i.e. between optimizer steps, with st.step / st.batch_in_epoch already advanced) ...
//
// Resuming gives bit-identical results only if the trainer draws all randomness from the
// torch default generator and st.rng, keeps its data order in st.data_order, and uses the same
// thread count (float reductions are split by thread).
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace torch {
namespace nn {
class Module;
}
namespace optim {
class Optimizer;
}
}  // namespace torch

namespace oad2d::nn {

// ---- model files ---------------------------------------------------------------------------

struct ModelFileInfo {
  std::uint64_t bytes = 0;
  std::uint32_t crc32 = 0;
};

ModelFileInfo save_module_file(const std::string& path, const torch::nn::Module& module,
                               const nlohmann::json& info);
// `expect` (optional): the size/CRC recorded at save time; a mismatch is an InputError.
nlohmann::json load_module_file(const std::string& path, torch::nn::Module& module,
                                const ModelFileInfo* expect = nullptr);
// Size and CRC-32 of a file's bytes (InputError when it cannot be read).
ModelFileInfo file_info(const std::string& path);

// ---- training checkpoints -------------------------------------------------------------------

struct TrainingState {
  std::int64_t epoch = 0;             // epochs fully done (the running epoch's index)
  std::int64_t step = 0;              // optimizer steps done in total
  std::int64_t batch_in_epoch = 0;    // batches of the running epoch done
  std::int64_t batches_in_epoch = 0;  // batches the running epoch has (0 = not planned yet)
  std::mt19937_64 rng;                // the trainer's data-order generator
  std::vector<std::int64_t> data_order;      // running epoch's plan (trainer-defined layout)
  std::map<std::string, double> epoch_sums;  // running sums of per-batch metrics
  nlohmann::json log = nlohmann::json::array();  // one record per finished epoch
  nlohmann::json config;                     // the trainer's config, for resume checks
  nlohmann::json extra;                      // anything else the trainer wants back
  bool finished = false;                     // the last epoch is done
};

// Serialised form of TrainingState (the rng as its textual state); exposed for tests.
nlohmann::json training_state_to_json(const TrainingState& s);
TrainingState training_state_from_json(const nlohmann::json& j, const std::string& name);

struct CheckpointParts {
  std::vector<std::pair<std::string, torch::nn::Module*>> modules;
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> optimizers;
};

void save_checkpoint(const std::string& path, const CheckpointParts& parts,
                     const TrainingState& state);
// Restores the parts and the torch default CPU generator; returns the state.
TrainingState load_checkpoint(const std::string& path, const CheckpointParts& parts);
// Reads and validates the file, returning only its TrainingState (touches no module and not
// the torch generator) — to compare configs before resuming.
TrainingState peek_checkpoint(const std::string& path);
bool checkpoint_exists(const std::string& path);

// The default CPU generator's state as bytes, and back (used by the checkpoint; tests).
std::vector<std::uint8_t> torch_rng_state();
void set_torch_rng_state(const std::vector<std::uint8_t>& bytes);

}  // namespace oad2d::nn
