#pragma once
// Real services on loopback for the tests that need them: free ports, child processes
// (mosquitto, ffmpeg, oad2d itself), a mosquitto broker, a libmosquitto subscriber that
// records what it gets, and bounded polling. Header-only: it needs libmosquitto and
// cpp-httplib, which only the suites that link oad2d_alerts have.
#include <arpa/inet.h>
#include <fcntl.h>
#include <mosquitto.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <iterator>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace oad2d::test {

constexpr const char* kMosquitto = "/usr/sbin/mosquitto";

// Polls pred every 10 ms for at most `seconds`; returns its last value.
template <class Pred>
bool wait_for(Pred pred, double seconds = 5.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

inline sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

// A port nobody listens on now: bind port 0 and read back what the kernel chose.
inline int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a = loopback(0);
  socklen_t len = sizeof a;
  int port = -1;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

inline bool port_accepts(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const sockaddr_in a = loopback(port);
  const bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

// The whole file ("" when it cannot be read).
inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// One mosquitto process on 127.0.0.1:port, its config, log and (optionally) database in dir.
class Broker {
 public:
  Broker(const std::string& dir, int port, bool persistent) : dir_(dir), port_(port) {
    const passwd* pw = ::getpwuid(::geteuid());
    std::ofstream conf(dir_ + "/mosquitto.conf");
    conf << "listener " << port << " 127.0.0.1\nallow_anonymous true\n"
         << "persistence " << (persistent ? "true" : "false") << "\npersistence_location " << dir_ << "/\n"
         << "log_dest file " << dir_ << "/mosquitto.log\n"
         // Run as root, mosquitto would switch to user "mosquitto", who cannot write to dir.
         << "user " << (pw != nullptr ? pw->pw_name : "root") << "\n";
  }
  ~Broker() { stop(SIGKILL); }

  bool start() {
    const std::string conf = dir_ + "/mosquitto.conf", out = dir_ + "/mosquitto.out";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<char*> argv{const_cast<char*>(kMosquitto), const_cast<char*>("-c"), const_cast<char*>(conf.c_str()),
                            nullptr};
    const int rc = posix_spawn(&pid_, kMosquitto, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) return false;
    return wait_for([&] { return port_accepts(port_) || exited(); }) && !exited();
  }

  void stop(int sig) {
    if (pid_ <= 0) return;
    ::kill(pid_, sig);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  // What the broker said (for failure messages); "" where it wrote nothing.
  std::string log() const { return slurp(dir_ + "/mosquitto.out") + slurp(dir_ + "/mosquitto.log"); }

 private:
  bool exited() {
    int status = 0;
    if (pid_ > 0 && ::waitpid(pid_, &status, WNOHANG) == pid_) pid_ = -1;
    return pid_ <= 0;
  }

  std::string dir_;
  int port_;
  pid_t pid_ = -1;
};

struct Received {
  std::string topic, payload;
  bool retain = false;
};

// A libmosquitto client subscribed to "#" (qos 1) that records every message it gets.
class Subscriber {
 public:
  explicit Subscriber(int port, const std::string& id = "", bool clean = true) {
    static std::once_flag once;
    std::call_once(once, [] { mosquitto_lib_init(); });
    mosq_ = mosquitto_new(id.empty() ? nullptr : id.c_str(), clean, this);
    mosquitto_connect_callback_set(mosq_, [](mosquitto* m, void*, int rc) {
      if (rc == 0) mosquitto_subscribe(m, nullptr, "#", 1);
    });
    mosquitto_subscribe_callback_set(mosq_, [](mosquitto*, void* self, int, int, const int*) {
      static_cast<Subscriber*>(self)->subscribed_ = true;
    });
    mosquitto_message_callback_set(mosq_, [](mosquitto*, void* self, const mosquitto_message* m) {
      static_cast<Subscriber*>(self)->add(*m);
    });
    connected_ = mosquitto_connect(mosq_, "127.0.0.1", port, 10) == MOSQ_ERR_SUCCESS;
    mosquitto_loop_start(mosq_);
  }
  ~Subscriber() {
    mosquitto_disconnect(mosq_);
    mosquitto_loop_stop(mosq_, false);
    mosquitto_destroy(mosq_);
  }

  bool wait_ready() {
    return connected_ && wait_for([&] { return subscribed_.load(); });
  }
  std::vector<Received> on(const std::string& topic) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Received> out;
    for (const auto& r : got_)
      if (r.topic == topic) out.push_back(r);
    return out;
  }
  bool wait_count(const std::string& topic, std::size_t n) {
    return wait_for([&] { return on(topic).size() >= n; });
  }
  // The retained copy a subscriber gets at subscription time.
  bool wait_retained(const std::string& topic, const std::string& payload) {
    return wait_for([&] {
      for (const auto& r : on(topic))
        if (r.retain && r.payload == payload) return true;
      return false;
    });
  }
  Received last(const std::string& topic) const {
    const auto all = on(topic);
    return all.empty() ? Received{} : all.back();
  }

 private:
  void add(const mosquitto_message& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    got_.push_back({m.topic, std::string(static_cast<const char*>(m.payload), static_cast<std::size_t>(m.payloadlen)),
                    m.retain});
  }

  mosquitto* mosq_ = nullptr;
  bool connected_ = false;
  std::atomic<bool> subscribed_{false};
  mutable std::mutex mutex_;
  std::vector<Received> got_;
};


// A child process (argv[0] a path, or found on PATH), stdout and stderr to `log`; killed by
// the destructor if still running.
class ChildProcess {
 public:
  ChildProcess() = default;
  ChildProcess(const std::vector<std::string>& argv, const std::string& log) { start(argv, log); }
  ~ChildProcess() { stop(SIGKILL); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool start(const std::vector<std::string>& argv, const std::string& log) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const int rc = posix_spawnp(&pid_, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) pid_ = -1;
    return rc == 0;
  }
  void signal(int sig) const {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  // Sends `sig` and waits; returns the exit code (128 + signal when killed), −1 if none ran.
  int stop(int sig) {
    if (pid_ <= 0) return exit_code_;
    ::kill(pid_, sig);
    return wait();
  }
  int wait() {
    if (pid_ <= 0) return exit_code_;
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return exit_code_;
  }
  // Waits at most `seconds` for the exit; false when still running.
  bool wait_exit(double seconds) {
    return wait_for([&] {
      if (pid_ <= 0) return true;
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) != pid_) return false;
      pid_ = -1;
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return true;
    }, seconds);
  }
  bool running() const { return pid_ > 0; }
  int exit_code() const { return exit_code_; }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int exit_code_ = -1;
};

// An httplib::Server on 127.0.0.1, any free port, listening on its own thread from start()
// until the destructor. Register the handlers on server() before start().
class LoopbackHttp {
 public:
  LoopbackHttp() = default;
  ~LoopbackHttp() {
    server_.stop();
    if (thread_.joinable()) thread_.join();
  }
  LoopbackHttp(const LoopbackHttp&) = delete;
  LoopbackHttp& operator=(const LoopbackHttp&) = delete;
  httplib::Server& server() { return server_; }
  void start() {
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    wait_for([&] { return server_.is_running(); });
  }
  int port() const { return port_; }
  std::string base() const { return "http://127.0.0.1:" + std::to_string(port_); }

 private:
  httplib::Server server_;
  int port_ = -1;
  std::thread thread_;
};

}  // namespace oad2d::test
