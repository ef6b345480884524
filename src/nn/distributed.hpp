#pragma once
// Several processes, one job: PyTorch's c10d (TCPStore + ProcessGroupGloo), as torchrun sets
// it up. Torch-free header; the gradient side is nn/data_parallel_torch.hpp.
//
// The environment is torchrun's: MASTER_ADDR, MASTER_PORT, WORLD_SIZE, RANK (LOCAL_RANK is
// read and recorded; nothing depends on it on a CPU). WORLD_SIZE unset or 1 means one process
// and nothing here is used. Rank 0 serves the TCPStore on MASTER_PORT; every rank connects to
// it, then the Gloo process group is built over it (GLOO_SOCKET_IFNAME picks the network
// interface as in PyTorch; with MASTER_ADDR on loopback the ranks talk over 127.0.0.1).
//
// Bad set-ups end with a message, never a hang:
//   - MASTER_PORT in use on rank 0's host                    → at once
//   - MASTER_ADDR that does not answer, a rank that never comes → after the connect timeout
//     (OAD2D_DIST_CONNECT_TIMEOUT seconds, default 120), naming the missing ranks
//   - ranks started with different WORLD_SIZE, two processes with one RANK, or ranks running
//     different jobs / configurations                         → at once, once all have arrived
//   - a rank that dies mid-run                                → the others fail their next
//     collective at once (the socket closes); one that hangs  → after OAD2D_DIST_TIMEOUT
//     seconds (default 1800: one collective may wait that long for a slow peer, e.g. while
//     rank 0 evaluates).
// Every failure is an oad2d::Error naming this rank and what was being done.
// torchrun itself (python3 -m torch.distributed.run --no_python oad2d ...) sets the same
// variables and serves the store from its agent (DistEnv::agent_store).
//
//   auto group = oad2d::nn::join_run("train-vqvae", run_config);   // nullptr: one process
//   if (group) { ... group->rank() ... group->allreduce_sum(values) ... }
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace oad2d::nn {

struct DistEnv {
  int rank = 0;
  int world = 1;
  int local_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  double connect_timeout_s = 120;  // OAD2D_DIST_CONNECT_TIMEOUT
  double op_timeout_s = 1800;      // OAD2D_DIST_TIMEOUT
  double lost_after_s = 30;        // OAD2D_DIST_LOST_AFTER: eval-videos, a rank without heartbeat for this long
  // Under torchrun (TORCHELASTIC_USE_AGENT_STORE=True) its agent already serves the store on
  // MASTER_PORT: rank 0 connects to it like every other rank. TORCHELASTIC_RESTART_COUNT
  // keeps a restarted group's keys apart from those of the attempt before.
  bool agent_store = false;
  int restart = 0;
  bool distributed() const { return world > 1; }
};

// Reads the environment through `getenv` (the process's own when null). Values that are not
// whole numbers, a RANK outside [0, WORLD_SIZE), a port outside 1..65535 or WORLD_SIZE > 1
// without MASTER_ADDR / MASTER_PORT → UsageError naming the variable.
DistEnv dist_env_from(const std::function<const char*(const char*)>& getenv = nullptr);

// The contiguous part of items [begin, end) that `rank` of `world` takes: sizes differ by at
// most one, the first ranks take the extra items, rank order is item order (so the parts,
// concatenated, are the batch a single process would see).
struct Shard {
  std::int64_t begin = 0, end = 0;
  std::int64_t size() const { return end - begin; }
};
Shard shard_of(std::int64_t begin, std::int64_t end, int rank, int world);

class ProcessGroup {
 public:
  struct Impl;
  // Rendezvous of every rank of `env` for `job`, checking that all run the same job with the
  // same `run_key` (a JSON digest of the configuration and data) and the same WORLD_SIZE.
  static std::shared_ptr<ProcessGroup> connect(const DistEnv& env, const std::string& job,
                                               const nlohmann::json& run_key);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int rank() const;
  int world() const;
  const DistEnv& env() const;

  // Element-wise sums over ranks, in place (every rank passes as many values).
  void allreduce_sum(std::vector<double>& values, const std::string& what);
  // Every rank waits for all; `what` names the point in the messages.
  void barrier(const std::string& what);

  // The job's key-value store (on rank 0): counters and small values shared by the ranks.
  // Safe to call from several threads (one store connection, taken in turn).
  std::int64_t add(const std::string& key, std::int64_t delta);
  void set(const std::string& key, const std::string& value);
  std::optional<std::string> try_get(const std::string& key);  // nullopt when not set (yet)

  Impl& impl() { return *impl_; }

 private:
  explicit ProcessGroup(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The process group of this run: joined on the first call when WORLD_SIZE > 1 (later calls
// return the same group, and must name the same job), nullptr otherwise.
std::shared_ptr<ProcessGroup> join_run(const std::string& job, const nlohmann::json& run_key);

// The first line of a c10d / Gloo exception's text (they carry a C++ stack trace after it).
std::string first_line(const std::string& text);

}  // namespace oad2d::nn
