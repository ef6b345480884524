#include "oad2d/core/thread_policy.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>
#include <cstdlib>

#include "oad2d/core/error.hpp"
#include "oad2d/core/runtime.hpp"

namespace oad2d {

namespace {

constexpr int kMaxThreads = 4096;

int parse_env_threads(const char* value) {
  const std::string s(value);
  char* end = nullptr;
  errno = 0;
  const long n = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || n < 0 || n > kMaxThreads)
    throw UsageError(std::string(kThreadsEnv) + "='" + s + "': expected a whole number of threads ≥ 0 (0 = every core)");
  return static_cast<int>(n);
}

int all_cores_if_zero(int n, int cores) { return n == 0 ? cores : n; }

}  // namespace

const char* workload_name(Workload w) { return w == Workload::Bulk ? "bulk" : "streaming"; }

ThreadPolicy resolve_thread_policy(std::optional<int> flag, const char* env, Workload workload, int cores,
                                   int idle_cores) {
  if (cores < 1) cores = 1;
  ThreadPolicy p;
  if (flag) {
    if (*flag < 0 || *flag > kMaxThreads)
      throw UsageError("--threads " + std::to_string(*flag) + ": expected a whole number of threads from 0 to " +
                       std::to_string(kMaxThreads) + " (0 = every core)");
    p = {all_cores_if_zero(*flag, cores), 1, "--threads"};
  } else if (env && *env) {
    p = {all_cores_if_zero(parse_env_threads(env), cores), 1, kThreadsEnv};
  } else if (workload == Workload::Bulk) {
    const int idle = std::clamp(idle_cores, 1, cores);
    p = {idle, 1, "default (" + std::to_string(idle) + " idle cores of " + std::to_string(cores) + ")"};
  } else {
    p = {cores, 1, "default"};
  }
  p.intra_op = workload == Workload::Bulk ? p.threads : 1;
  return p;
}

ThreadPolicy thread_policy(std::optional<int> flag, Workload workload) {
  const char* env = std::getenv(kThreadsEnv);
  const bool sample = workload == Workload::Bulk && !flag && !(env && *env);
  const int cores = hardware_threads();
  int idle = cores;
  if (sample) {
    const char* decided = std::getenv(kDecidedThreadsEnv);
    const int n = decided ? std::atoi(decided) : 0;
    idle = n > 0 ? n : idle_cores_now();
  }
  return resolve_thread_policy(flag, env, workload, cores, idle);
}

namespace {

struct CpuTimes {
  unsigned long long idle = 0, total = 0;
  bool ok = false;
};

CpuTimes read_cpu_times() {
  std::ifstream f("/proc/stat");
  std::string cpu;
  CpuTimes t;
  if (!(f >> cpu) || cpu != "cpu") return t;
  unsigned long long v[8] = {};
  for (auto& x : v)
    if (!(f >> x)) return t;
  // user nice system idle iowait irq softirq steal: idle + iowait is time nobody wanted
  t.idle = v[3] + v[4];
  for (auto x : v) t.total += x;
  t.ok = true;
  return t;
}

}  // namespace

int idle_cores_now(double sample_s) {
  const int cores = hardware_threads();
  const CpuTimes a = read_cpu_times();
  std::this_thread::sleep_for(std::chrono::duration<double>(sample_s));
  const CpuTimes b = read_cpu_times();
  if (!a.ok || !b.ok || b.total <= a.total) return cores;
  const double idle_fraction = double(b.idle - a.idle) / double(b.total - a.total);
  return std::clamp(static_cast<int>(std::lround(idle_fraction * cores)), 1, cores);
}

}  // namespace oad2d
