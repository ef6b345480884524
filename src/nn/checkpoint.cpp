// Model files and training checkpoints (contract and file layout: checkpoint.hpp).
#include "oad2d/nn/checkpoint.hpp"

#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>
#include <zlib.h>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"

namespace oad2d::nn {
namespace {

constexpr char kMagic[8] = {'O', 'A', 'D', '2', 'D', 'C', 'K', 'P'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderSize = 32;
const char* const kInfoKey = "oad2d_info";

std::uint32_t crc32_of(const char* data, std::size_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths; feed large buffers in pieces.
  while (n > 0) {
    const uInt chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = crc32(crc, reinterpret_cast<const Bytef*>(data), chunk);
    data += chunk;
    n -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

template <class T> void put_le(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
template <class T> T get_le(const std::string& in, std::size_t at) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i)
    v |= static_cast<T>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return v;
}

std::string archive_bytes(torch::serialize::OutputArchive& a) {
  std::ostringstream s(std::ios::binary);
  a.save_to(s);
  return s.str();
}

// ---- module state, validated on load ----------------------------------------------------------

// Entries a LibTorch archive level always has besides the module's own.
bool is_bookkeeping_key(const std::string& k) { return k == "training" || k == kInfoKey; }

void load_tensor_checked(torch::serialize::InputArchive& a, const std::string& key,
                         torch::Tensor& dst, bool is_buffer, const std::string& where) {
  torch::Tensor src;
  if (!a.try_read(key, src, is_buffer))
    throw InputError(where + key + ": missing from the file (a different model configuration?)");
  if (src.sizes() != dst.sizes() || src.scalar_type() != dst.scalar_type()) {
    std::ostringstream m;
    m << where << key << ": file has " << src.sizes() << " " << src.scalar_type()
      << ", model expects " << dst.sizes() << " " << dst.scalar_type();
    throw InputError(m.str());
  }
  torch::NoGradGuard no_grad;
  dst.copy_(src);
}

void load_module_checked(torch::serialize::InputArchive& a, torch::nn::Module& m,
                         const std::string& where) {
  std::set<std::string> expected;
  for (auto& p : m.named_parameters(/*recurse=*/false)) {
    load_tensor_checked(a, p.key(), p.value(), false, where);
    expected.insert(p.key());
  }
  for (auto& b : m.named_buffers(/*recurse=*/false)) {
    load_tensor_checked(a, b.key(), b.value(), true, where);
    expected.insert(b.key());
  }
  for (auto& c : m.named_children()) {
    torch::serialize::InputArchive child;
    if (!a.try_read(c.key(), child))
      throw InputError(where + c.key() + ": submodule missing from the file");
    load_module_checked(child, *c.value(), where + c.key() + ".");
    expected.insert(c.key());
  }
  for (const auto& k : a.keys())
    if (!expected.count(k) && !is_bookkeeping_key(k))
      throw InputError(where + k + ": in the file but not in the model (a different model configuration?)");
}

// Wraps torch's own exceptions (zip / pickle errors) into InputError naming the file.
template <class F> auto with_torch_errors(const std::string& path, const char* what, F&& f) {
  try {
    return f();
  } catch (const oad2d::Error& e) {
    throw InputError(path, std::string(what) + ": " + e.what());
  } catch (const c10::Error& e) {
    throw InputError(path, std::string(what) + ": " + e.what_without_backtrace());
  }
}

// ---- checkpoint container -----------------------------------------------------------------------

std::string wrap_payload(const std::string& payload) {
  std::string out(kMagic, sizeof kMagic);
  put_le<std::uint32_t>(out, kVersion);
  put_le<std::uint32_t>(out, 0);
  put_le<std::uint64_t>(out, payload.size());
  put_le<std::uint32_t>(out, crc32_of(payload.data(), payload.size()));
  put_le<std::uint32_t>(out, 0);
  out += payload;
  return out;
}

// Returns the payload after checking magic, version, size and CRC.
std::string unwrap_payload(const std::string& path) {
  const std::string bytes = read_file(path);
  const auto corrupt = [&](const std::string& why) {
    return InputError(path, "corrupt checkpoint: " + why);
  };
  if (bytes.size() < kHeaderSize || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw corrupt("not an oad2d checkpoint (bad magic)");
  const auto version = get_le<std::uint32_t>(bytes, 8);
  if (version != kVersion)
    throw corrupt("format version " + std::to_string(version) + ", this build reads " +
                  std::to_string(kVersion));
  const auto size = get_le<std::uint64_t>(bytes, 16);
  if (bytes.size() - kHeaderSize != size)
    throw corrupt("payload is " + std::to_string(bytes.size() - kHeaderSize) + " bytes, header says " +
                  std::to_string(size) + " (truncated?)");
  const auto crc = get_le<std::uint32_t>(bytes, 24);
  if (crc32_of(bytes.data() + kHeaderSize, size) != crc) throw corrupt("CRC-32 mismatch");
  return bytes.substr(kHeaderSize);
}

std::string rng_to_text(const std::mt19937_64& r) {
  std::ostringstream s;
  s << r;
  return s.str();
}

void rng_from_text(std::mt19937_64& r, const std::string& text, const std::string& name) {
  std::istringstream s(text);
  s >> r;
  if (s.fail()) throw InputError(name, "corrupt checkpoint: bad data-order RNG state");
}

struct ParsedCheckpoint {
  torch::serialize::InputArchive archive;
  TrainingState state;
};

void parse_checkpoint(const std::string& path, ParsedCheckpoint& out) {
  const std::string payload = unwrap_payload(path);
  with_torch_errors(path, "corrupt checkpoint", [&] {
    out.archive.load_from(payload.data(), payload.size());
    c10::IValue v;
    out.archive.read("state", v);
    if (!v.isString()) throw Error("'state' is not a string");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(v.toStringRef());
    } catch (const nlohmann::json::exception& e) {
      throw Error(std::string("'state' is not JSON: ") + e.what());
    }
    out.state = training_state_from_json(j, path);
    return 0;
  });
}

}  // namespace

// ---- model files --------------------------------------------------------------------------------

ModelFileInfo file_info(const std::string& path) {
  const std::string bytes = read_file(path);
  return {bytes.size(), crc32_of(bytes.data(), bytes.size())};
}

ModelFileInfo save_module_file(const std::string& path, const torch::nn::Module& module,
                               const nlohmann::json& info) {
  torch::serialize::OutputArchive a;
  module.save(a);
  a.write(kInfoKey, c10::IValue(info.dump()));
  const std::string bytes = archive_bytes(a);
  write_file_atomic(path, bytes);
  return {bytes.size(), crc32_of(bytes.data(), bytes.size())};
}

nlohmann::json load_module_file(const std::string& path, torch::nn::Module& module,
                                const ModelFileInfo* expect) {
  const std::string bytes = read_file(path);
  if (expect && (bytes.size() != expect->bytes || crc32_of(bytes.data(), bytes.size()) != expect->crc32))
    throw InputError(path, "size/CRC-32 differ from those recorded in meta.json (damaged or replaced file)");
  return with_torch_errors(path, "not a valid model file", [&] {
    torch::serialize::InputArchive a;
    a.load_from(bytes.data(), bytes.size());
    load_module_checked(a, module, "");
    c10::IValue v;
    if (!a.try_read(kInfoKey, v) || !v.isString()) return nlohmann::json::object();
    return nlohmann::json::parse(v.toStringRef(), nullptr, /*allow_exceptions=*/false);
  });
}

// ---- training state -----------------------------------------------------------------------------

nlohmann::json training_state_to_json(const TrainingState& s) {
  return {{"epoch", s.epoch},
          {"step", s.step},
          {"batch_in_epoch", s.batch_in_epoch},
          {"batches_in_epoch", s.batches_in_epoch},
          {"rng", rng_to_text(s.rng)},
          {"data_order", s.data_order},
          {"epoch_sums", s.epoch_sums},
          {"log", s.log},
          {"config", s.config},
          {"extra", s.extra},
          {"finished", s.finished}};
}

TrainingState training_state_from_json(const nlohmann::json& j, const std::string& name) {
  TrainingState s;
  try {
    s.epoch = j.at("epoch").get<std::int64_t>();
    s.step = j.at("step").get<std::int64_t>();
    s.batch_in_epoch = j.at("batch_in_epoch").get<std::int64_t>();
    s.batches_in_epoch = j.at("batches_in_epoch").get<std::int64_t>();
    rng_from_text(s.rng, j.at("rng").get<std::string>(), name);
    s.data_order = j.at("data_order").get<std::vector<std::int64_t>>();
    s.epoch_sums = j.at("epoch_sums").get<std::map<std::string, double>>();
    s.log = j.at("log");
    s.config = j.at("config");
    s.extra = j.at("extra");
    s.finished = j.at("finished").get<bool>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(name, std::string("corrupt checkpoint: training state: ") + e.what());
  }
  if (s.epoch < 0 || s.step < 0 || s.batch_in_epoch < 0 || s.batch_in_epoch > s.batches_in_epoch)
    throw InputError(name, "corrupt checkpoint: inconsistent epoch/step counters");
  return s;
}

std::vector<std::uint8_t> torch_rng_state() {
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  const torch::Tensor t = gen.get_state().contiguous();
  const auto* p = t.data_ptr<std::uint8_t>();
  return std::vector<std::uint8_t>(p, p + t.numel());
}

void set_torch_rng_state(const std::vector<std::uint8_t>& bytes) {
  auto t = torch::empty({static_cast<std::int64_t>(bytes.size())}, torch::kUInt8);
  std::memcpy(t.data_ptr<std::uint8_t>(), bytes.data(), bytes.size());
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(t);
}

// ---- checkpoints --------------------------------------------------------------------------------

bool checkpoint_exists(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return f.good();
}

void save_checkpoint(const std::string& path, const CheckpointParts& parts,
                     const TrainingState& state) {
  torch::serialize::OutputArchive a;
  a.write("state", c10::IValue(training_state_to_json(state).dump()));
  {
    auto gen = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(gen.mutex());
    a.write("torch_rng", gen.get_state());
  }
  for (const auto& [name, m] : parts.modules) {
    torch::serialize::OutputArchive sub(a.compilation_unit());
    m->save(sub);
    a.write("modules/" + name, sub);
  }
  for (const auto& [name, o] : parts.optimizers) {
    torch::serialize::OutputArchive sub(a.compilation_unit());
    o->save(sub);
    a.write("optimizers/" + name, sub);
  }
  write_file_atomic(path, wrap_payload(archive_bytes(a)));
}

TrainingState peek_checkpoint(const std::string& path) {
  ParsedCheckpoint p;
  parse_checkpoint(path, p);
  return p.state;
}

TrainingState load_checkpoint(const std::string& path, const CheckpointParts& parts) {
  ParsedCheckpoint p;
  parse_checkpoint(path, p);
  with_torch_errors(path, "corrupt checkpoint", [&] {
    for (const auto& [name, m] : parts.modules) {
      torch::serialize::InputArchive sub;
      if (!p.archive.try_read("modules/" + name, sub)) throw Error("no module '" + name + "'");
      load_module_checked(sub, *m, name + ".");
    }
    for (const auto& [name, o] : parts.optimizers) {
      torch::serialize::InputArchive sub;
      if (!p.archive.try_read("optimizers/" + name, sub)) throw Error("no optimizer '" + name + "'");
      o->load(sub);
    }
    torch::Tensor rng;
    if (!p.archive.try_read("torch_rng", rng)) throw Error("no torch RNG state");
    auto gen = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(gen.mutex());
    gen.set_state(rng);
    return 0;
  });
  return p.state;
}

}  // namespace oad2d::nn
