// `oad2d eval-videos`: analyse every clip of a manifest in child processes, resume, score
// (video_benchmark.hpp).
#include "oad2d/eval/video_benchmark.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>

#include <openssl/evp.h>
#include <spdlog/spdlog.h>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"
#include "oad2d/core/model_dir.hpp"
#include "oad2d/core/progress.hpp"
#include "oad2d/core/runtime.hpp"
#include "oad2d/core/task_pool.hpp"
#include "oad2d/core/version.hpp"

extern char** environ;

namespace oad2d::eval {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// OpenSSL's EVP digest: a well-kept SHA-256 (libssl-dev is installed for cpp-httplib already).
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new()) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_, EVP_sha256(), nullptr) != 1) throw Error("SHA-256: OpenSSL init failed");
  }
  ~Sha256() { EVP_MD_CTX_free(ctx_); }
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(const void* data, std::size_t n) { EVP_DigestUpdate(ctx_, data, n); }
  void update(const std::string& s) { update(s.data(), s.size()); }
  // Feeds a file's bytes; false when it cannot be read.
  bool update_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::vector<char> buffer(1 << 20);
    while (in.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) || in.gcount() > 0)
      update(buffer.data(), static_cast<std::size_t>(in.gcount()));
    return !in.bad();
  }
  std::string hex() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    EVP_DigestFinal_ex(ctx_, digest, &n);
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (unsigned int i = 0; i < n; ++i) {
      out += digits[digest[i] >> 4];
      out += digits[digest[i] & 15];
    }
    return out;
  }

 private:
  EVP_MD_CTX* ctx_;
};

Json read_json(const fs::path& path) { return Json::parse(read_file(path.string())); }

// This machine's name as part of a folder name.
std::string this_host() {
  std::string h = host_name();
  if (h.empty()) return "localhost";
  for (char& c : h)
    if (c == '/' || c == '@') c = '_';
  return h;
}

std::string self_program() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("eval-videos: cannot find this program's path (/proc/self/exe): " + ec.message());
  return p.string();
}

// What makes an analysis the same as an earlier one, except the clip itself.
std::string run_fingerprint(const VideoBenchmarkOptions& o, const std::string& program) {
  std::vector<std::string> model_folders;
  for (const char* name : {"vqvae", "m2t", "detector-text", "detector-visual", "trajectory", "mediapipe"})
    model_folders.push_back(model_dir(name));
  // A model folder given to analyze counts by its files too, not only by its name.
  const std::string flag = "--trajectory-model";
  for (std::size_t i = 0; i < o.analyze_args.size(); ++i) {
    const std::string& a = o.analyze_args[i];
    if (a == flag && i + 1 < o.analyze_args.size()) model_folders.push_back(o.analyze_args[i + 1]);
    if (a.rfind(flag + "=", 0) == 0) model_folders.push_back(a.substr(flag.size() + 1));
  }
  Sha256 h;
  h.update(std::string(OAD2D_VERSION) + "\n" + sha256_file(program) + "\n" + sha256_folders(model_folders) + "\n");
  h.update(o.reports ? "reports\n" : "no-reports\n");
  for (const auto& a : o.analyze_args) h.update(a + "\x1f");
  return h.hex();
}

// The last line of a log (at most max_chars of it); "" when there is no log.
std::string tail_of_file(const std::string& path, std::size_t max_chars = 600) {
  std::string s;
  try {
    s = read_file(path);
  } catch (const InputError&) {
    return "";
  }
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  if (s.size() > max_chars) s = "…" + s.substr(s.size() - max_chars);
  const std::size_t last_line = s.rfind('\n');
  return last_line == std::string::npos ? s : s.substr(last_line + 1);
}

// The analyze children running now, so that a SIGINT / SIGTERM of eval-videos ends them too
// (they would go on writing otherwise). Fixed slots of lock-free atomics: the handler may only
// read them.
constexpr int kMaxJobs = 64;
std::atomic<pid_t> g_children[kMaxJobs];

extern "C" void stop_children_and_die(int sig) {
  for (auto& c : g_children)
    if (const pid_t pid = c.load(); pid > 0) kill(pid, SIGTERM);
  signal(sig, SIG_DFL);
  raise(sig);
}

// Installs stop_children_and_die for SIGINT and SIGTERM while it lives.
class ChildReaper {
 public:
  ChildReaper() {
    struct sigaction sa {};
    sa.sa_handler = stop_children_and_die;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~ChildReaper() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  ChildReaper(const ChildReaper&) = delete;
  ChildReaper& operator=(const ChildReaper&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

// Holds a child's pid in a free slot while it runs.
class ChildSlot {
 public:
  explicit ChildSlot(pid_t pid) {
    for (auto& c : g_children) {
      pid_t empty = 0;
      if (c.compare_exchange_strong(empty, pid)) {
        slot_ = &c;
        return;
      }
    }
  }
  ~ChildSlot() {
    if (slot_) slot_->store(0);
  }
  ChildSlot(const ChildSlot&) = delete;
  ChildSlot& operator=(const ChildSlot&) = delete;

 private:
  std::atomic<pid_t>* slot_ = nullptr;
};

// How a child ended.
struct ChildExit {
  int code = 0;          // exit code, when it exited
  int signal = 0;        // the signal that killed it, else 0
  bool timed_out = false;
  std::string describe() const {
    if (timed_out) return "stopped after the --clip-timeout";
    if (signal) return std::string("killed by signal ") + std::to_string(signal) + " (" + strsignal(signal) + ")";
    return "exited with " + std::to_string(code);
  }
};

// Runs `executable` with argv (argv[0] is the name the child sees), stdout and stderr into
// log_path and no other descriptor of ours; kills it after timeout_s (> 0).
ChildExit run_child(const std::string& executable, const std::vector<std::string>& argv, const std::string& log_path,
                    double timeout_s) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  // Files the other worker threads have open at this moment stay with us, not the child.
  posix_spawn_file_actions_addclosefrom_np(&actions, 3);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, executable.c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw Error("eval-videos: cannot start " + executable + ": " + std::generic_category().message(rc));
  const ChildSlot slot(pid);
  ChildExit exit;
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  for (;;) {
    const pid_t r = waitpid(pid, &status, timeout_s > 0 ? WNOHANG : 0);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) throw Error("eval-videos: waitpid failed: " + std::generic_category().message(errno));
    if (r == 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      kill(pid, SIGKILL);
      exit.timed_out = true;
      timeout_s = 0;  // now wait for it to go
    } else if (r == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  if (WIFEXITED(status)) exit.code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) exit.signal = WTERMSIG(status);
  return exit;
}

class BenchmarkRunner {
 public:
  // program: what is executed; name: the argv[0] it is given (the path users know).
  BenchmarkRunner(const VideoBenchmarkOptions& o, std::string program, std::string name, std::string fingerprint)
      : o_(o), program_(std::move(program)), name_(std::move(name)), fingerprint_(std::move(fingerprint)) {}

  std::vector<ClipOutcome> run(const std::vector<const VideoClip*>& clips) {
    if (o_.queue) return run_shared(clips, *o_.queue);
    outcomes_.resize(clips.size());
    ProgressBar bar("eval-videos", static_cast<std::int64_t>(clips.size()), "clips");
    if (!o_.progress) bar.set_output(nullptr, false);
    TaskPool pool(std::max(1, o_.jobs));
    pool.run(clips.size(), [&](std::size_t i, int) {
      if (stop_) return;  // analyze rejected its options: the run ends
      outcomes_[i] = judge_safely(*clips[i]);
      bar.advance();
      log_clip(outcomes_[i], clips.size());
    });
    bar.finish();
    if (stop_) throw UsageError("eval-videos: analyze rejected its options: " + usage_error_);
    return std::move(outcomes_);
  }

  int analysed() const { return analysed_; }
  int resumed() const { return resumed_; }

 private:
  // Several ranks (video_benchmark.hpp, SharedClipQueue): this rank's workers claim clips until
  // none is left; rank 0 then gathers the others' results, analysing itself any clip whose
  // rank stopped. Ranks other than 0 return only their own clips' outcomes.
  std::vector<ClipOutcome> run_shared(const std::vector<const VideoClip*>& clips, SharedClipQueue& q) {
    const std::vector<std::size_t> order = longest_first(clips);
    outcomes_.resize(clips.size());
    std::vector<char> mine(clips.size(), 0);
    TaskPool pool(std::max(1, o_.jobs));
    pool.run(static_cast<std::size_t>(std::max(1, o_.jobs)), [&](std::size_t, int) {
      while (!stop_) {
        const auto p = q.claim(clips.size());
        if (!p) break;
        const std::size_t i = order[*p];
        outcomes_[i] = judge_safely(*clips[i]);
        mine[i] = 1;
        q.post(*p, posted_form(outcomes_[i]));
        log_clip(outcomes_[i], clips.size());
      }
    });
    if (stop_) throw UsageError("eval-videos: analyze rejected its options: " + usage_error_);
    if (q.rank() != 0) {
      std::vector<ClipOutcome> own;
      for (std::size_t i = 0; i < clips.size(); ++i)
        if (mine[i]) own.push_back(outcomes_[i]);
      return own;
    }
    for (std::size_t p = 0; p < clips.size(); ++p) {
      const std::size_t i = order[p];
      while (!mine[i]) {
        if (const auto s = q.posted(p)) {
          outcomes_[i] = from_posted(*clips[i], *s);
          break;
        }
        if (q.claimer_lost(p)) {
          spdlog::warn("eval-videos: the rank analysing {} stopped; rank 0 analyses it", clips[i]->id);
          outcomes_[i] = judge_safely(*clips[i]);
          q.post(p, posted_form(outcomes_[i]));
          log_clip(outcomes_[i], clips.size());
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
    return std::move(outcomes_);
  }

  // Claim order: the largest file first (its analysis takes longest), then manifest order.
  static std::vector<std::size_t> longest_first(const std::vector<const VideoClip*>& clips) {
    std::vector<std::uintmax_t> bytes;
    for (const auto* c : clips) {
      std::error_code ec;
      const auto n = fs::file_size(c->path, ec);
      bytes.push_back(ec ? 0 : n);
    }
    std::vector<std::size_t> order(clips.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return bytes[a] > bytes[b]; });
    return order;
  }

  // judge(), where one clip's trouble (I/O, a strange result) is that clip's.
  ClipOutcome judge_safely(const VideoClip& clip) {
    try {
      return judge(clip);
    } catch (const std::exception& e) {
      return failed_clip(clip, e.what());
    }
  }

  // What a rank posts for a clip: the result analyze wrote (rank 0 scores it as its own) or why
  // it failed; with the timing the table reports.
  std::string posted_form(const ClipOutcome& o) const {
    Json j = {{"resumed", o.resumed}, {"seconds", o.seconds}};
    const fs::path result = fs::path(o_.out_dir) / "clips" / o.clip.id / "result.json";
    if (o.status == ClipStatus::Failed) {
      j["failed"] = o.reason;
    } else {
      try {
        j["result"] = read_json(result);
      } catch (const std::exception& e) {
        j["failed"] = std::string("the result cannot be read back: ") + e.what();
      }
    }
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }

  static ClipOutcome from_posted(const VideoClip& clip, const std::string& text) {
    try {
      const Json j = Json::parse(text);
      ClipOutcome o = j.contains("failed") ? failed_clip(clip, j.at("failed").get<std::string>())
                                           : score_clip(clip, j.at("result"));
      o.resumed = j.value("resumed", false);
      o.seconds = j.value("seconds", 0.0);
      return o;
    } catch (const std::exception& e) {
      return failed_clip(clip, std::string("another rank's result is unreadable: ") + e.what());
    }
  }

  ClipOutcome judge(const VideoClip& clip) {
    const auto t0 = std::chrono::steady_clock::now();
    const fs::path dir = fs::path(o_.out_dir) / "clips" / clip.id;
    if (o_.rescore) {
      std::string why;
      if (auto resumed = resume(clip, dir, std::string(), &why)) return *resumed;
      return failed_clip(clip, "--rescore: " + why);
    }
    std::string clip_sha;
    try {
      clip_sha = sha256_file(clip.path);
    } catch (const Error& e) {
      return failed_clip(clip, e.what());
    }
    if (!clip.sha256.empty() && clip.sha256 != clip_sha)
      return failed_clip(clip, "the file's SHA-256 is " + clip_sha + ", the manifest says " + clip.sha256);
    const std::string key = sha256_string(fingerprint_ + "\n" + clip_sha);
    if (const auto resumed = resume(clip, dir, key)) return *resumed;
    ClipOutcome o = analyse(clip, dir, key);
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return o;
  }

  // The earlier result in `dir` when its key matches (any key when `key` is empty: rescore);
  // why not in `why`. A damaged earlier result is analysed again.
  std::optional<ClipOutcome> resume(const VideoClip& clip, const fs::path& dir, const std::string& key,
                                    std::string* why = nullptr) {
    if (!fs::exists(dir / "eval_key.json")) {
      if (why) *why = "no earlier result in " + dir.string();
      return std::nullopt;
    }
    try {
      if (!key.empty() && read_json(dir / "eval_key.json").value("key", "") != key) return std::nullopt;
      ClipOutcome o = score_clip(clip, read_json(dir / "result.json"));
      o.resumed = true;
      ++resumed_;
      return o;
    } catch (const std::exception& e) {
      if (why) *why = "the earlier result in " + dir.string() + " is unreadable: " + e.what();
      return std::nullopt;
    }
  }

  ClipOutcome analyse(const VideoClip& clip, const fs::path& dir, const std::string& key) {
    // A partial folder of this process only: one left by an interrupted run (whose analyze may
    // still be writing) is never reused.
    const fs::path partial = dir.string() + ".partial." + std::to_string(getpid()) + "@" + this_host();
    const std::string log = dir.string() + ".log";
    std::error_code ec;
    fs::remove_all(partial, ec);
    std::vector<std::string> argv = {name_, "-q", "--threads", std::to_string(std::max(1, o_.threads_per_job)),
                                     "analyze", clip.path, "--out", partial.string()};
    if (!o_.reports) argv.push_back("--no-report");
    argv.insert(argv.end(), o_.analyze_args.begin(), o_.analyze_args.end());
    const ChildExit exit = run_child(program_, argv, log, o_.clip_timeout_s);
    ++analysed_;
    if (exit.code == 2 && !exit.signal && !exit.timed_out) {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      usage_error_ = tail_of_file(log);
    }
    if (exit.code != 0 || exit.signal || exit.timed_out) {
      fs::remove_all(partial, ec);
      return failed_clip(clip, "analyze " + exit.describe() + ": " + tail_of_file(log) + " (log: " + log + ")");
    }
    Json result;
    try {
      result = read_json(partial / "result.json");
    } catch (const std::exception& e) {
      fs::remove_all(partial, ec);
      return failed_clip(clip, std::string("analyze wrote no readable result.json: ") + e.what() + " (log: " + log + ")");
    }
    fs::rename(log, partial / "analyze.log", ec);
    write_file_atomic((partial / "eval_key.json").string(),
                      nlohmann::ordered_json{{"key", key}, {"clip", clip.path}}.dump(2) + "\n");
    fs::remove_all(dir, ec);
    fs::rename(partial, dir);
    return score_clip(clip, result);
  }

  void log_clip(const ClipOutcome& o, std::size_t total) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++logged_;
    // The log is the progress where stderr is no terminal (CI, nohup): with an ETA from the
    // clips so far (resumed ones cost nothing, so it errs long when many are resumed).
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = elapsed / static_cast<double>(logged_) * static_cast<double>(total - logged_);
    spdlog::info("[{}/{}] {} ({}): {}{}{} — {}, ETA {}", logged_, total, o.clip.id,
                 o.clip.labelled() ? o.clip.label : "unlabelled", o.verdict_label,
                 o.verdict_condition.empty() ? "" : " " + o.verdict_condition,
                 o.resumed ? ", resumed" : fmt::format(", {:.1f} s", o.seconds),
                 !o.clip.labelled() ? "unlabelled" : o.correct() ? "right" : "WRONG",
                 ProgressBar::format_duration(eta));
  }

  const VideoBenchmarkOptions& o_;
  std::string program_, name_, fingerprint_;
  std::vector<ClipOutcome> outcomes_;
  std::atomic<int> analysed_{0}, resumed_{0};
  std::atomic<bool> stop_{false};
  std::string usage_error_;
  std::size_t logged_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::mutex mutex_;
};

// <id>.partial.<pid>@<host> folders of runs on this host whose process is gone (killed,
// crashed): half results. Another host's are left alone: its pids mean nothing here (ranks on
// several hosts may share the output folder).
void remove_stale_partials(const fs::path& clips) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(clips, ec)) {
    const std::string name = e.path().filename().string();
    const auto at = name.rfind(".partial.");
    if (at == std::string::npos) continue;
    std::string pid = name.substr(at + std::strlen(".partial."));
    const auto host_at = pid.find('@');
    if (host_at != std::string::npos) {
      if (pid.substr(host_at + 1) != this_host()) continue;
      pid.resize(host_at);
    }
    if (pid.empty() || !std::all_of(pid.begin(), pid.end(), ::isdigit)) continue;
    if (fs::exists("/proc/" + pid)) continue;  // its run may still be going
    spdlog::info("eval-videos: removing {}, left by an interrupted run", e.path().string());
    fs::remove_all(e.path(), ec);
  }
}

bool wanted(const VideoClip& c, const std::vector<std::string>& splits) {
  return splits.empty() || std::find(splits.begin(), splits.end(), c.split) != splits.end();
}

nlohmann::ordered_json options_json(const VideoBenchmarkOptions& o) {
  return {{"manifest", o.manifest},     {"clips_dir", o.clips_dir}, {"jobs", o.jobs},
          {"threads_per_job", o.threads_per_job}, {"analyze_args", o.analyze_args},
          {"splits", o.only_splits}, {"rescore", o.rescore}, {"clip_timeout_s", o.clip_timeout_s}};
}

}  // namespace

// "results", or "results-tune" / "results-tune+test" for a run of some splits, so that a run
// of one split never overwrites the table of another.
std::string results_stem(const VideoBenchmarkOptions& o) {
  std::string stem = "results";
  for (std::size_t i = 0; i < o.only_splits.size(); ++i) stem += (i ? "+" : "-") + o.only_splits[i];
  return stem;
}

std::string sha256_string(const std::string& bytes) {
  Sha256 h;
  h.update(bytes);
  return h.hex();
}

std::string sha256_file(const std::string& path) {
  Sha256 h;
  if (!h.update_file(path)) throw InputError(path, "cannot read the file");
  return h.hex();
}

std::string sha256_folders(const std::vector<std::string>& folders) {
  Sha256 h;
  for (const auto& folder : folders) {
    h.update("folder " + folder + "\n");
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) continue;
    std::vector<fs::path> files;
    for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
      if (it->is_regular_file()) files.push_back(it->path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      h.update(fs::relative(f, folder).string() + " " + std::to_string(fs::file_size(f)) + "\n");
      if (!h.update_file(f.string())) throw InputError(f.string(), "cannot read the model file");
    }
  }
  return h.hex();
}

VideoBenchmarkResult run_video_benchmark(const VideoBenchmarkOptions& o) {
  if (o.manifest.empty()) throw UsageError("eval-videos: --manifest is required");
  if (o.out_dir.empty()) throw UsageError("eval-videos: --out is required");
  if (o.jobs < 1 || o.jobs > kMaxJobs) throw UsageError("eval-videos: --jobs must be 1 to " + std::to_string(kMaxJobs));
  VideoBenchmarkResult r;
  r.manifest = read_video_manifest(o.manifest, o.clips_dir);
  for (const auto& p : r.manifest.problems) spdlog::warn("{}:{}: {}: {} (row skipped)", o.manifest, p.line, p.id, p.message);
  if (r.manifest.clips.empty()) throw InputError(o.manifest, "no usable row (every row was left out, above)");
  std::vector<const VideoClip*> clips;
  for (const auto& c : r.manifest.clips)
    if (wanted(c, o.only_splits)) clips.push_back(&c);
  if (clips.empty()) spdlog::warn("eval-videos: no clip of the splits asked for");
  // /proc/self/exe runs the image that is running even if the file is rebuilt meanwhile, so
  // the key (which hashes that image, read once here) always describes what ran.
  const std::string program = o.program.empty() ? self_program() : o.program;
  const std::string spawned = o.program.empty() ? std::string("/proc/self/exe") : o.program;
  fs::create_directories(fs::path(o.out_dir) / "clips");
  remove_stale_partials(fs::path(o.out_dir) / "clips");
  BenchmarkRunner runner(o, spawned, program, o.rescore ? std::string() : run_fingerprint(o, program));
  {
    const ChildReaper reaper;
    r.outcomes = runner.run(clips);
  }
  r.analysed = runner.analysed();
  r.resumed = runner.resumed();
  if (o.queue && o.queue->rank() != 0) return r;  // rank 0 writes the table
  r.groups = score_table(r.outcomes, r.manifest.tag_columns);
  r.json = {{"format", "oad2d-eval-videos"}, {"version", 1}, {"oad2d_version", OAD2D_VERSION}, {"options", options_json(o)}};
  r.json["groups"] = nlohmann::ordered_json::array();
  for (const auto& g : r.groups) r.json["groups"].push_back(group_json(g));
  r.json["clips"] = nlohmann::ordered_json::array();
  for (const auto& c : r.outcomes) r.json["clips"].push_back(outcome_json(c));
  r.json["paper_tables"] = paper_tables(r.outcomes, o.mc_half);
  r.json["problems"] = nlohmann::ordered_json::array();
  for (const auto& p : r.manifest.problems) r.json["problems"].push_back({{"line", p.line}, {"clip", p.id}, {"problem", p.message}});
  // Manifest cells and log tails may hold bytes that are not UTF-8: replaced, never fatal.
  const std::string stem = results_stem(o);
  write_file_atomic((fs::path(o.out_dir) / (stem + ".json")).string(),
                    r.json.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  write_file_atomic((fs::path(o.out_dir) / (stem + ".md")).string(),
                    benchmark_markdown(r.groups, r.outcomes, r.manifest.problems, "eval-videos: " + o.manifest) +
                        paper_tables_markdown(r.json["paper_tables"]));
  return r;
}

}  // namespace oad2d::eval
