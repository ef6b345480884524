#pragma once
// CameraSource: the frames of one `watch` camera, from whatever FFmpeg reads through OpenCV.
//
//   file / image folder   vision::VideoReader (the same decoding and time stamps as analyze);
//                         realtime = true plays it at its own rate, else as fast as it decodes.
//                         Ends at its end.
//   rtsp:// http(s):// udp:// rtp:// ...   cv::VideoCapture with FFmpeg, open and read
//   /dev/videoN, or N     timeouts (a camera that goes dark stops delivering within
//                         read_timeout_s); V4L2 for devices. A failure (cannot open, the
//                         stream ends, a read times out, garbage the demuxer rejects) is
//                         reported and the stream reopened after an exponential back-off
//                         (min_s doubling up to max_s, reset by a frame), for as long as the
//                         process runs.
// Of the reader options, live sources take max_side and stride (target_fps is for files).
// Live frames are stamped with the camera's own clock: seconds since its first frame, on the
// steady clock, continuing across reconnects (stream time stamps restart with each connection).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "oad2d/vision/frame.hpp"
#include "oad2d/vision/video_io.hpp"

namespace oad2d::pipeline {

struct CameraConfig {
  std::string name;          // unique among the cameras of one watch
  std::string source;
  bool realtime = false;     // files only: play at the file's own rate
};

struct ReconnectParams {
  double min_s = 0.5, max_s = 30.0;  // back-off between attempts
  double open_timeout_s = 10.0;      // FFmpeg's open (probing) limit
  double read_timeout_s = 5.0;       // no frame for this long: the camera is dark, reopen
};

// A path that exists (file or folder) is a file source; anything else is live.
bool is_file_source(const std::string& source);

struct SourceFrame {
  vision::Frame frame;       // timestamp: file time, or the camera's clock (live)
  double arrival_s = 0;      // steady-clock seconds (steady_seconds()) when the frame was read
  int connection = 0;        // live: which connection delivered it (1, 2, ... : a reconnect changes it)
};

double steady_seconds();

class CameraSource {
 public:
  using StateCallback = std::function<void(const std::string& state, const std::string& error)>;
  // States: "starting" → "online" ⇄ "reconnecting"; files end in "ended", or "failed" when no
  // frame could be read. on_state is called from the reading thread on each change and on each
  // failed reconnection attempt. Nothing is opened before the first next().
  CameraSource(CameraConfig config, vision::VideoReaderOptions reader, ReconnectParams reconnect,
               StateCallback on_state = {});
  ~CameraSource();
  CameraSource(const CameraSource&) = delete;
  CameraSource& operator=(const CameraSource&) = delete;

  // The next frame; false when a file ended (or could not be opened: last_error() says why) or
  // stop() was called.
  bool next(SourceFrame& out);
  // From any thread: next() returns false soon (at once from a back-off wait, within the read
  // timeout from a blocked read).
  void stop();

  const CameraConfig& config() const { return config_; }
  bool live() const { return live_; }
  double fps() const;                       // nominal rate (0 when unknown)
  std::string state() const;
  std::string last_error() const;
  std::int64_t reconnects() const { return reconnects_.load(); }

 private:
  bool next_file(SourceFrame& out);
  bool next_live(SourceFrame& out);
  bool open_live();
  void set_state(const std::string& state, const std::string& error);
  bool wait_for(double seconds);            // false when stopped meanwhile

  CameraConfig config_;
  vision::VideoReaderOptions reader_options_;
  ReconnectParams reconnect_;
  StateCallback on_state_;
  bool live_ = false;
  std::unique_ptr<vision::VideoReader> file_;
  struct Live;
  std::unique_ptr<Live> capture_;
  double backoff_s_ = 0;
  double clock_origin_s_ = -1;              // steady time of the first live frame
  double file_origin_wall_ = -1, file_origin_ts_ = 0;  // realtime pacing of files
  std::int64_t index_ = 0;
  int connection_ = 0;
  std::atomic<bool> stopped_{false};
  std::atomic<std::int64_t> reconnects_{0};
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::string state_ = "starting", error_;
  double fps_ = 0;
};

}  // namespace oad2d::pipeline
