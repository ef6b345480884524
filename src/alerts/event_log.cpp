#include "oad2d/alerts/event_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "oad2d/core/atomic_file.hpp"
#include "oad2d/core/error.hpp"

namespace oad2d::alerts {

EventLog::EventLog(const std::string& path, std::FILE* out) : path_(path), out_(out) {
  if (path_.empty()) return;
  std::error_code ec;
  const auto parent = std::filesystem::path(path_).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(path_ + ": cannot open the event log for appending: " + std::strerror(errno));
}

EventLog::~EventLog() {
  if (fd_ >= 0) ::close(fd_);
}

void EventLog::write_line(const std::string& json_line) {
  const std::string line = json_line + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  if (out_ != nullptr) {
    std::fwrite(line.data(), 1, line.size(), out_);
    std::fflush(out_);
  }
  if (fd_ < 0) return;
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ++stats_.failed;
      stats_.last_error = path_ + ": " + std::strerror(errno);
      return;
    }
    done += static_cast<std::size_t>(n);
  }
  ::fsync(fd_);
  ++stats_.sent;
}

void EventLog::publish(const AlertEvent& event) { write_line(json_text(alert_json(event, false))); }

SinkStats EventLog::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::vector<nlohmann::json> read_event_log(const std::string& path) {
  const std::string text = read_file(path);
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  const bool ends_complete = !text.empty() && text.back() == '\n';
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception&) {
      const bool last = in.peek() == EOF;
      if (last && !ends_complete) break;  // torn by a crash mid-write
      throw InputError(path + ":" + std::to_string(number) + ": not a JSON line");
    }
  }
  return out;
}

}  // namespace oad2d::alerts
