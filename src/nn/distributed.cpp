// c10d process groups for oad2d's ranks (contracts: distributed.hpp, data_parallel_torch.hpp).
// The only file that includes c10d's headers: they are large and need USE_C10D_GLOO.
#include "oad2d/nn/distributed.hpp"

#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <mutex>
#include <thread>

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"
#include "oad2d/core/runtime.hpp"
#include "oad2d/nn/data_parallel_torch.hpp"

namespace oad2d::nn {
namespace {

using Ms = std::chrono::milliseconds;

Ms to_ms(double seconds) { return Ms(static_cast<std::int64_t>(seconds * 1000.0)); }

long parse_whole(const char* name, const char* value, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(value, &end, 10);
  if (errno != 0 || end == value || *end != '\0' || v < lo || v > hi)
    throw UsageError(fmt::format("{}={}: expected a whole number in [{}, {}]", name, value, lo, hi));
  return v;
}

double parse_seconds(const char* name, const char* value) {
  char* end = nullptr;
  const double v = std::strtod(value, &end);
  if (end == value || *end != '\0' || !(v > 0) || v > 1e7)
    throw UsageError(fmt::format("{}={}: expected a number of seconds > 0", name, value));
  return v;
}

std::vector<std::uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }
std::string string_of(const std::vector<std::uint8_t>& b) { return {b.begin(), b.end()}; }

bool is_loopback(const std::string& host) {
  return host == "localhost" || host.rfind("127.", 0) == 0 || host == "::1";
}

}  // namespace

std::string first_line(const std::string& text) {
  const auto nl = text.find('\n');
  return nl == std::string::npos ? text : text.substr(0, nl);
}

DistEnv dist_env_from(const std::function<const char*(const char*)>& getenv_fn) {
  const auto get = [&](const char* name) -> const char* {
    const char* v = getenv_fn ? getenv_fn(name) : std::getenv(name);
    return v && *v ? v : nullptr;
  };
  DistEnv e;
  if (const char* w = get("WORLD_SIZE")) e.world = static_cast<int>(parse_whole("WORLD_SIZE", w, 1, 65536));
  if (const char* r = get("RANK")) e.rank = static_cast<int>(parse_whole("RANK", r, 0, 65535));
  if (const char* l = get("LOCAL_RANK")) e.local_rank = static_cast<int>(parse_whole("LOCAL_RANK", l, 0, 65535));
  if (const char* t = get("OAD2D_DIST_CONNECT_TIMEOUT")) e.connect_timeout_s = parse_seconds("OAD2D_DIST_CONNECT_TIMEOUT", t);
  if (const char* t = get("OAD2D_DIST_TIMEOUT")) e.op_timeout_s = parse_seconds("OAD2D_DIST_TIMEOUT", t);
  if (const char* t = get("OAD2D_DIST_LOST_AFTER")) e.lost_after_s = parse_seconds("OAD2D_DIST_LOST_AFTER", t);
  if (const char* a = get("TORCHELASTIC_USE_AGENT_STORE")) e.agent_store = std::string(a) == "True" || std::string(a) == "1";
  if (const char* c = get("TORCHELASTIC_RESTART_COUNT"))
    e.restart = static_cast<int>(parse_whole("TORCHELASTIC_RESTART_COUNT", c, 0, 1 << 30));
  if (e.rank >= e.world)
    throw UsageError(fmt::format("RANK={} is not below WORLD_SIZE={} (ranks are 0 .. WORLD_SIZE-1)", e.rank, e.world));
  if (!e.distributed()) return e;
  const char* addr = get("MASTER_ADDR");
  const char* port = get("MASTER_PORT");
  if (!addr || !port)
    throw UsageError(fmt::format("WORLD_SIZE={} asks for several processes, but {} is not set (torchrun's "
                                 "MASTER_ADDR and MASTER_PORT name rank 0's host and a free port; "
                                 "scripts/launch.sh sets them on one machine)",
                                 e.world, addr ? "MASTER_PORT" : "MASTER_ADDR"));
  e.master_addr = addr;
  e.master_port = static_cast<int>(parse_whole("MASTER_PORT", port, 1, 65535));
  return e;
}

Shard shard_of(std::int64_t begin, std::int64_t end, int rank, int world) {
  const std::int64_t n = std::max<std::int64_t>(0, end - begin);
  const std::int64_t base = n / world, extra = n % world;
  const std::int64_t r = rank;
  const std::int64_t first = begin + r * base + std::min(r, extra);
  return {first, first + base + (r < extra ? 1 : 0)};
}

// ---- the group ----------------------------------------------------------------------------------

struct ProcessGroup::Impl {
  DistEnv env;
  std::string job;
  c10::intrusive_ptr<c10d::Store> store;  // the job's keys live under "oad2d/"
  std::mutex store_mutex;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> gloo;

  std::string who() const { return fmt::format("rank {} of {}", env.rank, env.world); }

  // Runs a c10d call, turning its failure into an oad2d::Error that says what was going on.
  template <class F>
  auto guarded(const std::string& what, F&& f) -> decltype(f()) {
    try {
      return f();
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw Error(fmt::format("distributed {}: {} failed: {} — another rank has probably stopped (see its log) "
                              "or the network between the ranks failed",
                              who(), what, first_line(e.what())));
    }
  }

  void connect_store() {
    c10d::TCPStoreOptions o;
    o.port = static_cast<std::uint16_t>(env.master_port);
    o.isServer = env.rank == 0 && !env.agent_store;
    o.numWorkers = static_cast<std::size_t>(env.world);
    o.waitWorkers = false;  // rendezvous() waits, and names who is missing
    o.timeout = to_ms(env.connect_timeout_s);
    try {
      store = c10::make_intrusive<c10d::PrefixStore>(
          "oad2d/" + std::to_string(env.restart), c10::make_intrusive<c10d::TCPStore>(env.master_addr, o));
    } catch (const std::exception& e) {
      const std::string why = first_line(e.what());
      if (o.isServer)
        throw Error(fmt::format("distributed {}: cannot serve the rendezvous on port {} (MASTER_PORT): {} — "
                                "is the port in use? pick a free one",
                                who(), env.master_port, why));
      throw Error(fmt::format("distributed {}: cannot reach the rendezvous at {}:{} (MASTER_ADDR:MASTER_PORT) "
                              "within {} s: {} — is rank 0 running there, and the address right?",
                              who(), env.master_addr, env.master_port, env.connect_timeout_s, why));
    }
  }

  // Every rank announces itself; all wait for all and compare what they were started with.
  void rendezvous(const nlohmann::json& run_key) {
    const nlohmann::json me = {{"rank", env.rank}, {"world", env.world},  {"job", job},
                               {"key", run_key},   {"host", oad2d::host_name().empty() ? "?" : oad2d::host_name()}, {"pid", static_cast<long>(::getpid())}};
    if (store->add(fmt::format("claim/{}", env.rank), 1) > 1)
      throw UsageError(fmt::format("distributed {}: another process was started with RANK={} too", who(), env.rank));
    store->set(fmt::format("rank/{}", env.rank), bytes_of(me.dump()));
    std::vector<std::string> keys;
    for (int r = 0; r < env.world; ++r) keys.push_back(fmt::format("rank/{}", r));
    try {
      store->wait(keys, to_ms(env.connect_timeout_s));
    } catch (const std::exception& e) {
      std::string missing, hint;
      try {
        for (int r = 0; r < env.world; ++r)
          if (!store->check({keys[static_cast<std::size_t>(r)]})) missing += (missing.empty() ? "" : ", ") + std::to_string(r);
        if (store->check({"rank/0"})) {
          const auto r0 = nlohmann::json::parse(string_of(store->get("rank/0")));
          if (r0.value("world", 0) != env.world)
            hint = fmt::format("; rank 0 was started with WORLD_SIZE={}, this rank with {}", r0.value("world", 0), env.world);
        }
      } catch (const std::exception&) {
        throw Error(fmt::format("distributed {}: rank 0's rendezvous went away while this rank waited ({}); it "
                                "probably refused the run's set-up (WORLD_SIZE, configuration): see its log",
                                who(), first_line(e.what())));
      }
      throw Error(fmt::format("distributed {}: rank(s) {} did not arrive within {} s (OAD2D_DIST_CONNECT_TIMEOUT){}",
                              who(), missing.empty() ? "?" : missing, env.connect_timeout_s, hint));
    }
    std::string refused;  // what this rank found wrong, if anything
    for (int r = 0; r < env.world && refused.empty(); ++r) {
      const auto other = nlohmann::json::parse(string_of(store->get(keys[static_cast<std::size_t>(r)])));
      if (other.value("world", 0) != env.world)
        refused = fmt::format("rank {} was started with WORLD_SIZE={}, this rank with {}", r, other.value("world", 0),
                              env.world);
      else if (other.value("job", "") != job)
        refused = fmt::format("rank {} runs '{}', this rank '{}'", r, other.value("job", ""), job);
      else if (other["key"] != run_key)
        refused = fmt::format("rank {} ({} pid {}) runs '{}' with another configuration or other data; every rank "
                              "needs the same command and the same files",
                              r, other.value("host", "?"), other.value("pid", 0L), job);
    }
    // The store lives in rank 0: before it refuses (and the store goes), every rank gets to
    // read what it needs to name the problem itself (at most a few seconds).
    store->add("checked", 1);
    if (!refused.empty() && env.rank == 0) {
      const auto until = std::chrono::steady_clock::now() + to_ms(std::min(env.connect_timeout_s, 5.0));
      while (store->add("checked", 0) < env.world && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(Ms(20));
    }
    if (!refused.empty()) throw UsageError(fmt::format("distributed {}: {}", who(), refused));
  }

  void build_gloo() {
    auto opts = c10d::ProcessGroupGloo::Options::create(to_ms(env.op_timeout_s));
    const char* ifname = std::getenv("GLOO_SOCKET_IFNAME");
    if (ifname && *ifname)
      opts->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
    else if (is_loopback(env.master_addr))
      opts->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      opts->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    auto gloo_store = c10::make_intrusive<c10d::PrefixStore>("gloo", store);
    gloo = c10::make_intrusive<c10d::ProcessGroupGloo>(gloo_store, env.rank, env.world, opts);
  }

  // Launches one collective and waits for it; a failure names `what`.
  void collective(const std::string& what, const std::function<c10::intrusive_ptr<c10d::Work>()>& launch) {
    std::vector<c10::intrusive_ptr<c10d::Work>> works;
    guarded(what, [&] {
      works.push_back(launch());
      return 0;
    });
    wait_all(works, what);
  }

  void wait_all(std::vector<c10::intrusive_ptr<c10d::Work>>& works, const std::string& what) {
    guarded(what, [&] {
      for (auto& w : works) w->wait(to_ms(env.op_timeout_s));
      return 0;
    });
  }
};

ProcessGroup::ProcessGroup(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ProcessGroup::~ProcessGroup() = default;

std::shared_ptr<ProcessGroup> ProcessGroup::connect(const DistEnv& env, const std::string& job,
                                                    const nlohmann::json& run_key) {
  auto impl = std::make_unique<Impl>();
  impl->env = env;
  impl->job = job;
  const auto t0 = std::chrono::steady_clock::now();
  spdlog::info("{}: rank {} of {} joining at {}:{}", job, env.rank, env.world, env.master_addr, env.master_port);
  impl->connect_store();
  impl->guarded("the rendezvous", [&] {
    impl->rendezvous(run_key);
    return 0;
  });
  impl->guarded("building the Gloo process group", [&] {
    impl->build_gloo();
    return 0;
  });
  spdlog::info("{}: all {} ranks joined in {:.2f} s", job, env.world,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return std::shared_ptr<ProcessGroup>(new ProcessGroup(std::move(impl)));
}

int ProcessGroup::rank() const { return impl_->env.rank; }
int ProcessGroup::world() const { return impl_->env.world; }
const DistEnv& ProcessGroup::env() const { return impl_->env; }

void ProcessGroup::allreduce_sum(std::vector<double>& values, const std::string& what) {
  auto t = torch::tensor(values, torch::kFloat64);
  std::vector<at::Tensor> ts = {t};
  impl_->collective(what, [&] { return impl_->gloo->allreduce(ts); });
  const double* p = t.data_ptr<double>();
  std::copy(p, p + values.size(), values.begin());
}

void ProcessGroup::barrier(const std::string& what) {
  impl_->collective(what, [&] { return impl_->gloo->barrier(); });
}

std::int64_t ProcessGroup::add(const std::string& key, std::int64_t delta) {
  std::lock_guard<std::mutex> lock(impl_->store_mutex);
  return impl_->guarded("the store's " + key, [&] { return impl_->store->add("job/" + key, delta); });
}

void ProcessGroup::set(const std::string& key, const std::string& value) {
  std::lock_guard<std::mutex> lock(impl_->store_mutex);
  impl_->guarded("the store's " + key, [&] {
    impl_->store->set("job/" + key, bytes_of(value));
    return 0;
  });
}

std::optional<std::string> ProcessGroup::try_get(const std::string& key) {
  std::lock_guard<std::mutex> lock(impl_->store_mutex);
  return impl_->guarded("the store's " + key, [&]() -> std::optional<std::string> {
    if (!impl_->store->check({"job/" + key})) return std::nullopt;
    return string_of(impl_->store->get("job/" + key));
  });
}

std::shared_ptr<ProcessGroup> join_run(const std::string& job, const nlohmann::json& run_key) {
  static std::mutex m;
  static std::shared_ptr<ProcessGroup> group;
  static std::string joined_job;
  std::lock_guard<std::mutex> lock(m);
  if (group) {
    if (joined_job != job) throw Error("join_run: this process already joined '" + joined_job + "', not '" + job + "'");
    return group;
  }
  const DistEnv env = dist_env_from();
  if (!env.distributed()) return nullptr;
  group = ProcessGroup::connect(env, job, run_key);
  joined_job = job;
  return group;
}

// ---- data parallel (data_parallel_torch.hpp) -----------------------------------------------------

std::int64_t allreduce_gradients(ProcessGroup& group, const std::vector<torch::Tensor>& params, double weight) {
  auto& impl = group.impl();
  torch::NoGradGuard no_grad;
  if (params.empty()) return 0;
  // Every parameter travels (zeros where this rank has no gradient), and a flag per parameter
  // rides at the end of the last bucket: one round trip tells which gradients exist anywhere.
  const auto options = params.front().options().requires_grad(false);
  std::vector<torch::Tensor> grads;
  auto defined = torch::zeros({static_cast<std::int64_t>(params.size())}, options);
  for (std::size_t i = 0; i < params.size(); ++i) {
    const bool has = params[i].grad().defined();
    defined[static_cast<std::int64_t>(i)] = has ? 1.0 : 0.0;
    grads.push_back(has ? params[i].grad() : torch::zeros_like(params[i], options));
  }
  std::vector<std::vector<std::size_t>> buckets;
  std::int64_t bucket_bytes = kGradientBucketBytes, sent = 0;
  for (std::size_t i = 0; i < grads.size(); ++i) {
    const std::int64_t bytes = grads[i].numel() * static_cast<std::int64_t>(grads[i].element_size());
    if (buckets.empty() || bucket_bytes + bytes > kGradientBucketBytes) {
      buckets.emplace_back();
      bucket_bytes = 0;
    }
    buckets.back().push_back(i);
    bucket_bytes += bytes;
    sent += bytes;
  }
  std::vector<torch::Tensor> flats;
  std::vector<c10::intrusive_ptr<c10d::Work>> works;
  for (std::size_t k = 0; k < buckets.size(); ++k) {
    std::vector<torch::Tensor> parts;
    for (const std::size_t i : buckets[k]) parts.push_back(grads[i].reshape({-1}));
    auto flat = torch::cat(parts).mul_(weight);
    if (k + 1 == buckets.size()) flat = torch::cat({flat, defined});
    flats.push_back(flat);
    std::vector<at::Tensor> ts = {flats.back()};
    impl.guarded("the gradient allreduce", [&] {
      works.push_back(impl.gloo->allreduce(ts));
      return 0;
    });
  }
  impl.wait_all(works, "the gradient allreduce");
  const auto anywhere = flats.back().narrow(0, flats.back().numel() - defined.numel(), defined.numel());
  for (std::size_t k = 0; k < buckets.size(); ++k) {
    std::int64_t off = 0;
    for (const std::size_t i : buckets[k]) {
      const std::int64_t numel = grads[i].numel();
      if (anywhere[static_cast<std::int64_t>(i)].item<double>() > 0) {
        auto p = params[i];
        if (!p.grad().defined()) p.mutable_grad() = grads[i];
        p.grad().copy_(flats[k].narrow(0, off, numel).view_as(p));
      }
      off += numel;
    }
  }
  return sent + defined.numel() * static_cast<std::int64_t>(defined.element_size());
}

void allreduce_sum(ProcessGroup& group, torch::Tensor& t) {
  auto& impl = group.impl();
  torch::NoGradGuard no_grad;
  if (!t.is_contiguous()) t = t.contiguous();
  std::vector<at::Tensor> ts = {t};
  impl.collective("summing a tensor", [&] { return impl.gloo->allreduce(ts); });
}

void broadcast_module(ProcessGroup& group, torch::nn::Module& module, int root) {
  auto& impl = group.impl();
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> all = module.parameters();
  for (const auto& b : module.buffers()) all.push_back(b);
  std::vector<c10::intrusive_ptr<c10d::Work>> works;
  for (auto& t : all) {
    std::vector<at::Tensor> ts = {t};
    c10d::BroadcastOptions o;
    o.rootRank = root;
    impl.guarded("broadcasting the weights", [&] {
      works.push_back(impl.gloo->broadcast(ts, o));
      return 0;
    });
  }
  impl.wait_all(works, "broadcasting the weights");
}

std::map<std::string, double> reduce_metrics(ProcessGroup& group, const std::map<std::string, double>& local,
                                             double weight) {
  std::vector<double> v;
  for (const auto& [k, x] : local) v.push_back(x * weight);
  v.push_back(static_cast<double>(local.size()));  // a rank with other keys would mix numbers up
  group.allreduce_sum(v, "summing the step's metrics");
  if (v.back() != static_cast<double>(local.size() * static_cast<std::size_t>(group.world())))
    throw Error("distributed: ranks report different metrics for one step");
  std::map<std::string, double> out;
  std::size_t i = 0;
  for (const auto& [k, x] : local) out[k] = v[i++];
  return out;
}

}  // namespace oad2d::nn
