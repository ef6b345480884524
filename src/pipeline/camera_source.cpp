#include "oad2d/pipeline/camera_source.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>

#include "oad2d/core/error.hpp"

namespace oad2d::pipeline {

struct CameraSource::Live {
  cv::VideoCapture capture;
};

bool is_file_source(const std::string& source) {
  std::error_code ec;  // a device node (/dev/video0) exists too, but is live
  return std::filesystem::is_regular_file(source, ec) || std::filesystem::is_directory(source, ec);
}

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

namespace {

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// Downscales like VideoReader's max_side, so that live and file frames reach the models alike.
void limit_side(cv::Mat& image, int max_side) {
  const int longer = std::max(image.cols, image.rows);
  if (max_side <= 0 || longer <= max_side) return;
  const double s = static_cast<double>(max_side) / longer;
  cv::Mat small;
  cv::resize(image, small, cv::Size(), s, s, cv::INTER_AREA);
  image = small;
}

}  // namespace

CameraSource::CameraSource(CameraConfig config, vision::VideoReaderOptions reader, ReconnectParams reconnect,
                           StateCallback on_state)
    : config_(std::move(config)),
      reader_options_(reader),
      reconnect_(reconnect),
      on_state_(std::move(on_state)),
      live_(!is_file_source(config_.source)) {
  if (config_.source.empty()) throw UsageError("watch: camera '" + config_.name + "' has no source");
  backoff_s_ = reconnect_.min_s;
}

CameraSource::~CameraSource() = default;

void CameraSource::set_state(const std::string& state, const std::string& error) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Each failed reconnection attempt is reported (the back-off bounds how often): the log,
    // the metrics and the reconnect count then agree.
    if (state == state_ && error == error_ && state != "reconnecting") return;
    state_ = state;
    if (!error.empty()) error_ = error;
  }
  if (on_state_) on_state_(state, error);
}

std::string CameraSource::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

std::string CameraSource::last_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

double CameraSource::fps() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return fps_;
}

void CameraSource::stop() {
  stopped_ = true;
  std::lock_guard<std::mutex> lock(mutex_);
  wake_.notify_all();
}

bool CameraSource::wait_for(double seconds) {
  std::unique_lock<std::mutex> lock(mutex_);
  wake_.wait_for(lock, std::chrono::duration<double>(std::max(seconds, 0.0)), [&] { return stopped_.load(); });
  return !stopped_;
}

bool CameraSource::next(SourceFrame& out) {
  if (stopped_) return false;
  return live_ ? next_live(out) : next_file(out);
}

bool CameraSource::next_file(SourceFrame& out) {
  try {
    if (!file_) {
      file_ = std::make_unique<vision::VideoReader>(config_.source, reader_options_);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        fps_ = file_->fps();
      }
      set_state("online", "");
    }
    if (!file_->next(out.frame)) {
      set_state("ended", "");
      return false;
    }
  } catch (const std::exception& e) {  // InputError for a bad file; anything OpenCV throws too
    set_state(file_ && file_->frames_decoded() > 0 ? "ended" : "failed", e.what());
    return false;
  }
  if (config_.realtime) {
    if (file_origin_wall_ < 0) {
      file_origin_wall_ = steady_seconds();
      file_origin_ts_ = out.frame.timestamp;
    }
    const double due = file_origin_wall_ + (out.frame.timestamp - file_origin_ts_);
    if (!wait_for(due - steady_seconds())) return false;
  }
  out.arrival_s = steady_seconds();
  return true;
}

bool CameraSource::open_live() {
  capture_ = std::make_unique<Live>();
  const std::vector<int> params = {cv::CAP_PROP_OPEN_TIMEOUT_MSEC, static_cast<int>(reconnect_.open_timeout_s * 1000),
                                   cv::CAP_PROP_READ_TIMEOUT_MSEC, static_cast<int>(reconnect_.read_timeout_s * 1000)};
  bool ok = false;
  try {
    if (all_digits(config_.source) && config_.source.size() < 6)  // a device number, not a huge one
      ok = capture_->capture.open(std::stoi(config_.source), cv::CAP_V4L2, params);
    else if (config_.source.rfind("/dev/video", 0) == 0)
      ok = capture_->capture.open(config_.source, cv::CAP_V4L2, params);
    else
      ok = capture_->capture.open(config_.source, cv::CAP_FFMPEG, params);
  } catch (const std::exception& e) {
    spdlog::debug("watch {}: {}", config_.name, e.what());
    ok = false;
  }
  if (!ok) {
    capture_.reset();
    return false;
  }
  const double fps = capture_->capture.get(cv::CAP_PROP_FPS);
  std::lock_guard<std::mutex> lock(mutex_);
  fps_ = fps > 0 && fps < 1000 ? fps : 0;
  return true;
}

bool CameraSource::next_live(SourceFrame& out) {
  while (!stopped_) {
    if (!capture_) {
      if (open_live()) {
        ++connection_;
        spdlog::info("watch {}: {} opened", config_.name, config_.source);
      } else {
        set_state("reconnecting", config_.source + ": cannot open the stream");
        ++reconnects_;
        if (!wait_for(backoff_s_)) return false;
        backoff_s_ = std::min(backoff_s_ * 2, reconnect_.max_s);
        continue;
      }
    }
    cv::Mat image;
    bool ok = false;
    try {
      ok = capture_->capture.read(image) && !image.empty();
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok) {
      capture_.reset();
      set_state("reconnecting", config_.source + ": the stream stopped (ended, timed out or undecodable)");
      ++reconnects_;
      if (!wait_for(backoff_s_)) return false;
      backoff_s_ = std::min(backoff_s_ * 2, reconnect_.max_s);
      continue;
    }
    backoff_s_ = reconnect_.min_s;
    const std::int64_t index = index_++;
    if (reader_options_.stride > 1 && index % reader_options_.stride != 0) continue;  // --stride, as for files
    if (image.type() != CV_8UC3) {
      cv::Mat bgr;
      if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
      else if (image.channels() == 4) cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
      else image.convertTo(bgr, CV_8UC3);
      image = bgr;
    }
    limit_side(image, reader_options_.max_side);
    out.arrival_s = steady_seconds();
    if (clock_origin_s_ < 0) clock_origin_s_ = out.arrival_s;
    out.frame.image = image.isContinuous() ? image : image.clone();
    out.frame.index = index;
    out.connection = connection_;
    out.frame.timestamp = out.arrival_s - clock_origin_s_;
    set_state("online", "");
    return true;
  }
  return false;
}

}  // namespace oad2d::pipeline
