#include "oad2d/core/thread_policy.hpp"

#include <cerrno>
#include <cstdlib>

#include "oad2d/core/error.hpp"
#include "oad2d/core/runtime.hpp"

namespace oad2d {

namespace {

int parse_env_threads(const char* value) {
  const std::string s(value);
  char* end = nullptr;
  errno = 0;
  const long n = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || n < 0 || n > 4096)
    throw UsageError(std::string(kThreadsEnv) + "='" + s + "': expected a whole number of threads ≥ 0 (0 = every core)");
  return static_cast<int>(n);
}

int all_cores_if_zero(int n, int cores) { return n == 0 ? cores : n; }

}  // namespace

const char* workload_name(Workload w) { return w == Workload::Bulk ? "bulk" : "streaming"; }

ThreadPolicy resolve_thread_policy(std::optional<int> flag, const char* env, Workload workload, int cores) {
  if (cores < 1) cores = 1;
  ThreadPolicy p;
  if (flag) {
    if (*flag < 0) throw UsageError("--threads " + std::to_string(*flag) + ": expected ≥ 0 (0 = every core)");
    p = {all_cores_if_zero(*flag, cores), 1, "--threads"};
  } else if (env && *env) {
    p = {all_cores_if_zero(parse_env_threads(env), cores), 1, kThreadsEnv};
  } else {
    p = {cores, 1, "default"};
  }
  p.intra_op = workload == Workload::Bulk ? p.threads : 1;
  return p;
}

ThreadPolicy thread_policy(std::optional<int> flag, Workload workload) {
  return resolve_thread_policy(flag, std::getenv(kThreadsEnv), workload, hardware_threads());
}

}  // namespace oad2d
